#pragma once
// Communication-free coordination for Ours' conflict protocol
// (docs/algorithms.md, "The conflict resolution protocol"):
//   - roles: in a conflict, every agent ranks itself and the neighbours it
//     observes by a hash of their names and the epoch (the step count
//     divided by a fixed length). Names are part of what an agent observes of
//     its neighbours and the step count is its own clock, so the agents of a
//     conflict agree on who goes first without a message, the order never
//     fades as a conflict drags on, and it changes only from epoch to epoch,
//     so that no geometry can leave the same agent first forever;
//   - a best response: the agent plans its next few steps (stay included)
//     against a model in which the higher-ranked neighbours keep moving
//     whenever their own shield lets them, along their last observed heading
//     (or, with ResponseSettings::infer_intent, towards where their observed
//     trail says they are going), and the others stand still. Every move the plan considers for the agent is
//     one the deployed shield (Shield::is_safe) allows in the modelled
//     configuration; a step in which a higher-ranked neighbour's move is
//     refused only because of where this agent stands costs a penalty. The
//     yielding agent therefore steps off the other's path (or waits, or backs
//     off to let it through) rather than only retreating.
// The plan proposes; the simulator still applies only Shield::filter of it.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "pshield/runtime/predictive.hpp"

namespace pshield {

// The rank of an agent in an epoch: higher goes first. A 64-bit mix of the
// name's bytes and the epoch (FNV-1a, then splitmix64); equal names cannot
// occur in a scenario.
[[nodiscard]] std::uint64_t priority_rank(std::string_view name, std::uint64_t epoch) noexcept;

// Passages (OursSettings::passage_first): narrow ways into open space.
// A free cell's width is the shorter of its two free runs, the cells of its
// row and of its column reached without crossing a wall. A cell is open when
// its width is at least open_width, and a passage when its width is at most
// `width` and the square window of `radius` cells around it (Chebyshev)
// holds at least open_cells open cells: the room the crowd at its mouth
// needs to make way into. A narrow corridor between small rooms (the arms
// of a cross whose centre is 3 x 3) is no passage.
struct PassageSettings {
  int width = 3;
  int open_width = 8;
  int radius = 5;
  int open_cells = 16;
};
// By cell: 1 where the cell is a passage, else 0 (walls 0). Linear in the
// map's cells. Throws std::invalid_argument on a negative setting.
[[nodiscard]] std::vector<std::uint8_t> passage_cells(const Grid& grid, const PassageSettings& settings);

// A neighbour the agent expects to keep moving: o.neighbours[neighbour],
// displacing by `heading` per step ((0, 0): it stands still).
//
// `drift` is its recent displacement, discounted (each observed move adds to
// it, older ones fade by kDriftDecay per move): where it has been going. With
// ResponseSettings::drift_targets the model sends it around walls towards
// the cell furthest along its drift within a window of the map, by shortest
// path, rather than straight on along its last move (a neighbour that just
// turned at a door would otherwise be predicted to go on past it). With no
// drift, its heading is the direction.
struct Mover {
  std::size_t neighbour = 0;
  Coord heading;
  double drift_x = 0;
  double drift_y = 0;
  int held = 0;  // observations in a row in which it stood on the same cell
  // The cells it was seen on in consecutive observations, oldest first, its
  // standing cell last (stays collapsed): what ResponseSettings::infer_intent
  // reads its destination from. One cell: never seen moving.
  std::vector<Cell> trail;
  // Observations in a row, this one included, in which it stood where it
  // stood before (0: it moved, or was not seen, at the last step).
  int standing = 0;
};

// The direction to the right of direction h: clockwise on the map, whose y
// grows downwards. Keep right and stepping aside to the right both use it.
[[nodiscard]] constexpr Delta right_of(Delta h) noexcept {
  return {-h.dy, h.dx};
}

inline constexpr std::size_t kTrailLength = 8;  // cells of a neighbour's trail kept

inline constexpr double kDriftDecay = 0.7;

struct ResponseSettings {
  int horizon = 4;             // steps planned
  bool drift_targets = false;  // movers head for their drift's far cell (default: straight on, then at the agent)
  bool wait_on_ties = false;   // among plans of equal value, the first step whose cell is worth most (Ours: rule paper)
  int wait_patience = 6;       // decisions held on one cell after which ties no longer favour waiting
  bool blocked_by_any = false;  // a mover is held up by the agent when the agent alone would hold it
  // Movers go where their trail says they are going: the cells of a window
  // around a mover that a shortest path through its whole observed trail
  // (the longest suffix of it that is one) could be heading for are its
  // possible destinations, and at each step it takes the move that stays on
  // a shortest path to most of them (the next such move when its shield
  // refuses that one and it serves at least intent_share as many). A mover
  // seen standing although its shield would have let it take a move drops
  // the destinations that move serves (it is not going there). A mover never
  // seen moving, or with no destination left, keeps the heading model.
  // Off by default: better in two-agent meetings (exp1 13 steps against 16),
  // worse in crowds on MovingAI maps (docs/benchmarks.md).
  bool infer_intent = false;
  double intent_share = 0.8;
  bool intent_from_standing = true;  // the standing rule above (off: a mover's trail alone)
  // The same for a mover seen held on its cell at least this many steps in
  // a row (0: never): in a jam several agents hold a mover at once, and none
  // of them alone frees it, so without this none makes way.
  int blocked_by_any_after = 1;
  double block_penalty = 5.0;     // per step a mover is refused because of the agent
  double reversal_penalty = 2.0;  // for stepping straight back to the cell just left
  double penalty_decay = 0.7;     // block_penalty x decay^t at plan step t (later predictions are less sure)
  double gamma = 0.99;
  // Among first steps of near-equal terminal value (within the plans' tie),
  // the one to the right of the best-valued move is tried before the one to
  // its left, so that among equal plans the agent steps aside to its right.
  // Two agents that meet head-on in the open then step aside to opposite
  // sides. Otherwise both took the same side (the moves' fixed order), met
  // again, and could repeat it for good. Only the two moves at right angles
  // to the best move are ordered, so under 8-connected motion the forward
  // diagonals keep the moves' order. A caller of best_response gets it on
  // every plan; Ours applies it only on the agent's side of a standoff
  // (OursSettings::standoff_patience decisions on one cell, so never with a
  // standoff_patience of 0; docs/benchmarks.md, "Stepping aside to the
  // right").
  bool sidestep_right = true;
};

// The first action (stay or one of the agent's moves) of the best plan over
// `settings.horizon` steps, as described above. Values: the frame's rewards
// (frame.step) while planning and max_a terminal after the last step, like
// the dynamic game; stepping straight back to `previous` (the cell the agent
// left last step; a value that is no cell, such as the largest Cell,
// charges nothing) costs reversal_penalty, so that a plan is not undone
// by the next. Stay is always a candidate, so the result is allowed by
// the shield in the current observation.
// o.neighbours[0 .. observed) are the neighbours seen now (the shield's
// observation); any after them are remembered ones, modelled but not
// counted by the shield check of the first step.
[[nodiscard]] Action best_response(const Shield& shield, const Observation& o, std::size_t observed,
                                   const StaticFrameProblem& frame, const StaticValues& terminal,
                                   std::span<const Mover> movers, Cell previous, const ResponseSettings& settings);

// Whether mover m, stepping along its heading from where it stands, would be
// refused by its shield now because of agent o.agent alone.
[[nodiscard]] bool blocks_mover(const Shield& shield, const Observation& o, const Mover& m,
                                const ResponseSettings& settings = {});

}  // namespace pshield
