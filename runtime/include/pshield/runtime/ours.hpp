#pragma once
// The paper's method ("Ours", sections 4 to 6 and the flowchart), one agent
// at a time and with nothing shared between agents but the map:
//   1. trigger checks: does the greedy policy of Q^tr meet a static
//      constraint within k_stat moves, or (of Q^st) a worst-case shield
//      intervention within k_dyna + 1 moves?
//   2. on a static trigger, the static predictive shield: Q^st on the local
//      frame R_{i,k_stat} (static_shield.hpp), else Q^st = Q^tr;
//   3. on a dynamic trigger, MB-FH-IQL (Algorithm 1, predictive.hpp): Q^0;
//   4. the conflict resolution protocol (Algorithm 2) when argmax Q^st is
//      verified unsafe by the shield now: with probability epsilon(c_i) two
//      nominal steps, otherwise two conservative steps chosen by a_bs with
//      the exclusion sets (the nominal action, then the moves back).
// Every proposal is then filtered by the deployed shield in run_episode.
// `exact` solves steps 2 and 3 by exact dynamic programming on the
// deterministic model instead of sampled Q-learning.

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <tuple>
#include <unordered_map>
#include <vector>
#include "pshield/models/rng.hpp"

#include "pshield/runtime/baselines.hpp"
#include "pshield/runtime/coordination.hpp"
#include "pshield/runtime/predictive.hpp"

namespace pshield {

// epsilon(c) = max(floor, initial / (1 + rate ln(1 + c))): the probability of
// the nominal branch after c coordination situations, decaying
// logarithmically (Algorithm 2).
struct SwitchSchedule {
  double initial = 0.5;
  double rate = 1.0;
  double floor = 0.05;
  [[nodiscard]] double operator()(std::uint64_t c) const;
};

// a_bs(o, Q, A^ex) (eq. best_safe_action): the move of highest value among
// those the shield allows and that are not excluded; stay when none is.
// `values` holds Q(s, a) for the agent's moves, in `moves` order.
[[nodiscard]] Action best_safe_action(const Shield& shield, const Observation& o, std::span<const Action> moves,
                                      std::span<const float> values, std::span<const Action> excluded);

// How Algorithm 2 breaks the symmetry of a conflict (docs/algorithms.md):
// priority (the default): roles from priority_rank, the first goes on with
// argmax Q^0, the others play best_response; paper: the two-step branches
// drawn with probability epsilon(c_i), as the paper writes it.
enum class ProtocolKind : std::uint8_t { priority, paper };

struct OursSettings {
  StaticShieldSettings stat;  // horizon = k_stat
  DynamicGameSettings dyna;   // horizon = k_dyna
  SwitchSchedule schedule;
  bool exact = false;    // exact dynamic programming for Q^st and Q^0
  bool protocol = true;  // Algorithm 2 (off: the predictive shield alone)
  ProtocolKind protocol_kind = ProtocolKind::priority;
  ResponseSettings response;
  int epoch_steps = 16;  // priority: the ranks change every this many steps
  // priority: a neighbour seen standing still this many steps in a row no
  // longer keeps its last heading in the movers' model; it is expected to
  // come towards the agent, as one never seen moving (0: headings never go
  // stale). Its old heading is where it went, not where it is held from.
  int stale_heading_steps = 2;
  // priority: a neighbour seen at the last step that has moved since is
  // modelled by that move (its heading, its drift; not held), as
  // seen_heading reads it. Off: by its record of the last step, a step
  // behind (the behaviour before 2026-12-22: a neighbour that had stood and
  // just moved kept its stale heading, expected to come towards the agent).
  bool latest_heading = true;
  // priority: a standoff with a lower-ranked neighbour (the agent has stood
  // on its cell, and seen the neighbour stand on its own, this many
  // decisions in a row) makes that neighbour a mover of the agent's model
  // too, so that the agent makes way when the lower-ranked one cannot (a
  // neighbour boxed in by walls and parked agents otherwise holds the first
  // in rank until an epoch swaps their ranks). Both counts are the agent's
  // own observations; nothing is communicated (0: never).
  int standoff_patience = 3;
  // priority: the standoff above also when the agent, standing or not, has
  // made no progress for this many decisions (max Q^tr where it stands has
  // not risen above the best it has stood at): an agent oscillating at the
  // edge of a jam never stands still long enough to see a standoff, and the
  // neighbours it holds stand for good. Its own observations again (0: only
  // standing counts, the behaviour before 2026-12-21; docs/benchmarks.md,
  // "Jams").
  int stall_patience = 12;
  // priority: the agent does not step into a cell (other than its goal) in
  // which the shield, with the neighbours it sees where they stand now,
  // would allow it no move, while it is free to move where it stands: it
  // stays instead, for up to this many decisions on one cell (0: never).
  // Crowds under the paper's rule otherwise pack into lattices in which no
  // agent may move at all, and stay so for good (docs/benchmarks.md,
  // "Jams"; the cost: fleets that all arrive anyway can get slower).
  int freeze_patience = 4;
  // priority: the first in rank among the neighbours it sees goes on along
  // argmax Q^st (its shield makes it wait where it must) instead of planning
  // a best response around the others where they stand; held on one cell
  // standoff_patience decisions with its move refused, it plans after all.
  // Off: it always plans, the behaviour before 2026-12-21
  // (docs/benchmarks.md, "The first in rank goes on").
  bool leader_goes_on = true;
  // priority: an agent that plans around movers, whose best response is to
  // wait, and that has stood on its cell this many decisions goes on along
  // argmax Q^st instead (its shield holds it where it must wait). In a
  // standoff each side makes the other a mover (standoff_patience), so when
  // both best responses were to wait, both waited for good. The patience
  // leaves the waits that end by themselves as they were (0: never, the
  // behaviour before 2026-12-25; docs/benchmarks.md, "A wait that never
  // ends").
  int planned_wait_patience = 12;
  // Parked agents seen once stay obstacles of the agent's static frame after
  // they go out of sight (they never move again; the agent's own memory, no
  // message). Off: only the parked agents in view count, and an agent can
  // oscillate at the edge of its sensing range beside one.
  bool remember_parked = true;
  // A parked agent seen on a shortest path to the agent's goal takes its
  // cell out of the agent's map: Q^tr is replaced by the exact values of the
  // map without the parked agents it knows of, so that a detour longer than
  // the static frame is found (an agent whose pretrained way is shut by an
  // agent parked in a doorway otherwise oscillates before it for good). For
  // goal tasks whose tables were trained with the walls; the agent's own
  // observations, no message. Off: Q^tr throughout.
  bool replan_around_parked = true;
  // priority: stepping straight back to the cell just left costs
  // ResponseSettings::reversal_penalty only when the step that left it was
  // taken in a conflict (a plan is not undone by the next). An agent that
  // walked freely into a meeting backs off at once: at exp2's crossing the
  // penalty broke the tie between backing off and standing towards
  // standing, and held the one in the first in rank's way on its cell for a
  // step (docs/benchmarks.md, "Backing off at once"). Off: after any step,
  // the behaviour before 2026-12-22.
  bool reversal_in_conflict_only = true;
  // priority, under the precedence rule (4-connected agents): keep right.
  // Under the rule's direction ranks (right > down > left > up) two agents
  // meeting diagonally in neighbouring lanes pass without a wait when each
  // keeps to its own right on the east-west axis (eastbound in the
  // southern lane), and with one wait on the north-south axis (southbound
  // in the western lane), fewer than in the other lanes. Two conventions,
  // both from the agent's own observations (docs/algorithms.md, "Keep
  // right"):
  //  - head-on: a neighbour in the agent's lane, ahead along its only best
  //    move and coming the other way (or never seen moving), makes the one
  //    of the two whose right-hand cell is a wall (on the map) go first,
  //    and the other makes way; where both or neither can, the ranks
  //    decide;
  //  - among best moves of equal value, not sideways into the lane of a
  //    neighbour coming the other way that has not yet passed.
  // Off: the ranks alone, the behaviour before 2026-12-22.
  bool keep_right = true;
  // priority: never a move (other than onto its goal) after which the agent
  // and some of the neighbours at work it sees would all be held for good:
  // a part of them in which, with the agents of that part and the parked
  // ones where they stand, the shield allows nobody a move (found by
  // dropping every agent that could move until none is left to drop; agents
  // outside the part only add constraints, so it never moves again). The
  // agent stays instead, with no patience: stepping in would hold it, and
  // them, for good, if they stood where they stand (a prediction: they move
  // in the same step). Under the paper's rule two agents diagonally apart in
  // a two-lane pocket, the way out shut by a parked agent, are such a part
  // (docs/benchmarks.md, "Deadlocks"). Only where "for good" holds: rule
  // paper (under precedence no such part forms), goal tasks, every agent
  // shielded, no coins. Its own observation; the freeze rule above, with its
  // patience, remains for the rest. Off: the behaviour before 2026-12-22.
  bool avoid_deadlock = true;
  // A goal agent whose Q^tr was trained on the empty map (by Q-learning,
  // the paper's pretraining, or exact), on a map with walls, that has made no progress for this
  // many decisions (max Q^tr where it stands not above the best it has
  // stood at; counted under the priority protocol) replaces Q^tr by the
  // exact values of the real map, walls and the parked agents it knows of
  // (exact_values_by_distance on the agent's own moves with the walls), and
  // from then on plans around the parked agents it sees, as
  // replan_around_parked does (when that and remember_parked are on).
  // Its frame of k_stat moves plans around walls only within the frame: a
  // goal behind a wall whose way round is longer leads a lone agent to
  // oscillate between two frames for good (docs/algorithms.md, "When the
  // walls matter"). The map is the agent's own model (its static shield
  // already uses it); nothing is communicated. 0: never, the behaviour
  // before 2026-12-22; 12 until 2026-12-25 (1 measured best of 1, 2, 3, 4,
  // 8 and 12 over seven seed sets: docs/benchmarks.md, "Planning with the
  // walls at the first decision without progress").
  int walls_after = 1;
  // priority, agents that park (on_done "stay", parked "static"), goal
  // tasks, no coins: an agent does not step onto its goal while parking
  // there would cut a neighbour at work it knows of (seen now, or in the
  // last kMemory steps) off from the agent's own side of the goal, on the
  // map without the parked agents it knows of. Such a goal is a cut cell (a
  // doorway, the mouth of a pocket) and the neighbour, whose goal nobody
  // else knows, may need the way through it; parked, the agent would shut
  // that way for good. It makes way instead: its best response with that
  // neighbour as a mover heading for the goal, never onto the goal in that
  // decision. At most shut_in_patience such decisions per episode, so that
  // a neighbour whose own goal lies on its side never holds the agent off
  // for good. Its own observations and the map; nothing is communicated
  // (docs/algorithms.md, "Not onto a goal that shuts a neighbour in").
  // Off: the behaviour before 2026-12-22.
  bool avoid_shutting_in = true;
  int shut_in_patience = 10;
  // priority, rule paper: of an agent on a passage (passage_cells: a narrow
  // way with room beside it) and a neighbour off it, the one on the passage
  // goes first, in place of the names' rank; between two on passages, or
  // two off them, the names' rank decides. Under the paper's rule a crowd
  // waiting two cells apart at a corridor's mouth forbids every cell between
  // its members, so the agents inside cannot come out while the crowd has
  // the right of way; the crowd has room to make way, they have none. The
  // map is the agents' shared configuration, so both sides of a meeting
  // agree on it without a message. Not under precedence (no such seal
  // forms there; measured no better). Off: the behaviour before 2026-12-25
  // (docs/benchmarks.md, "Passages first").
  bool passage_first = true;
  PassageSettings passage;
};

// Counters over an episode, summed over agents.
struct OursStats {
  std::uint64_t decisions = 0;
  std::uint64_t static_triggers = 0;  // Q^st computed (not from the cache)
  std::uint64_t static_cache_hits = 0;
  std::uint64_t replans = 0;           // detour tables made (around parked agents, or with the walls)
  std::uint64_t dynamic_triggers = 0;  // MB-FH-IQL run
  std::uint64_t game_iterations = 0;   // Algorithm 1's iterations, summed
  std::uint64_t protocol_activations = 0;
  std::uint64_t nominal_branches = 0;
  std::uint64_t held_off_goal = 0;  // decisions in which avoid_shutting_in kept an agent off its goal
};

class OursController final : public Controller {
 public:
  OursController(const Shield& shield, const PretrainedFleet& fleet, OursSettings settings);
  [[nodiscard]] std::string_view name() const override { return settings_.exact ? "ours-exact" : "ours"; }
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  [[nodiscard]] Action propose(std::size_t agent, const Observation& observation) override;
  [[nodiscard]] bool concurrent() const override { return true; }
  [[nodiscard]] bool protocol_activated(std::size_t agent) const override { return agents_[agent].activated; }

  [[nodiscard]] OursStats stats() const;
  [[nodiscard]] const OursSettings& settings() const noexcept { return settings_; }

 private:
  enum class Pending : std::uint8_t { none, nominal, conservative };
  // (cell, task state, coin beliefs, parked cells in view)
  using CacheKey = std::tuple<Cell, std::uint32_t, std::vector<std::uint8_t>, std::vector<Cell>>;
  struct Seen {
    std::uint32_t agent;
    Cell cell;
    Coord heading;       // its last observed displacement; (0, 0) before any
    int age;             // steps since it was last seen (0: seen now)
    bool parked;         // seen parked: it will not move again
    double drift_x = 0;  // its observed moves, discounted by kDriftDecay per move (Mover::drift)
    double drift_y = 0;
    int held = 0;             // observations in a row in which it stood on the same cell
    std::vector<Cell> trail;  // Mover::trail: consecutive observed cells, this one last
  };
  static constexpr int kMemory = 3;  // steps a neighbour out of sight is remembered
  struct AgentState {
    Rng rng;
    std::uint64_t clock = 0;                            // steps this agent has decided: the episode's step count
    std::vector<Seen> seen;                             // the neighbours of the last step
    std::vector<Cell> parked_seen;                      // sorted: cells of parked agents seen so far
    Cell last_cell = std::numeric_limits<Cell>::max();  // where it stood at its last decision
    int still = 0;                                      // consecutive decisions on the same cell
    float best_value = -std::numeric_limits<float>::infinity();  // the highest max Q^tr it has stood at
    int stalled = 0;                                             // consecutive decisions without a new best_value
    std::uint64_t coordination = 0;                              // c_i
    Pending pending = Pending::none;
    Cell previous = 0;  // s_{i,t} of a conservative first step
    bool activated = false;
    std::map<CacheKey, std::unique_ptr<FrameQ>> static_cache;
    OursStats stats;
    // replan_around_parked: the agent's Q^tr around the parked agents in
    // `detoured` (null: the pretrained table), and the distances to its
    // goal that table is made of (empty: not computed yet).
    std::unique_ptr<QTable> detour;
    std::vector<Cell> detoured;
    std::vector<std::int32_t> goal_distance;
    // walls_after: the agent's own moves on the real map, once it plans
    // with the walls (null: those of Q^tr's training).
    std::unique_ptr<AgentMdp> walled;
    int held_off = 0;  // avoid_shutting_in: decisions held off the goal this episode
  };
  // What the agent remembers of `agent` (null: not seen in the last kMemory
  // steps).
  [[nodiscard]] static const Seen* seen_of(const AgentState& st, std::uint32_t agent);
  // The heading and drift of a neighbour whose record of the last step is
  // `it`, seen on `now`: those of the move it made, if it moved since it was
  // last seen (age 0), else the record's. remember() files them; movers()
  // reads them (latest_heading).
  struct Motion {
    Coord heading;
    double drift_x;
    double drift_y;
    bool moved;
  };
  [[nodiscard]] static Motion motion_since(const Grid& g, const Seen& it, Cell now);
  // The agent's Q^tr: its detour table when it has one.
  [[nodiscard]] const QTable& q_tr(std::size_t agent) const;
  // Replans around the parked cells it knows of when one of them is on a
  // shortest path from `self` to its goal (replan_around_parked).
  void replan(std::size_t agent, Cell self);
  // walls_after: Q^tr from the real map, once (for a table trained on the
  // empty map, on a map with walls).
  void plan_with_walls(std::size_t agent, Cell self);
  // Q^tr replaced by the detour table of `values` over `mdp` (the fleet's
  // model of the agent), made around the parked cells it knows of, with
  // `distances` to its goal (replan, plan_with_walls).
  static void install_detour(AgentState& st, const AgentMdp& mdp, std::vector<float> values,
                             std::vector<std::int32_t> distances);
  // Q^st for the agent's frame (null: Q^tr serves, no static trigger).
  const FrameQ* static_table(std::size_t agent, std::size_t state, const Observation& o,
                             const StaticFrameProblem& frame);
  // `parked`: the parked agents' cells the agent knows of (static obstacles).
  [[nodiscard]] bool static_trigger(std::size_t agent, std::size_t state, const Observation& o,
                                    std::span<const Cell> parked) const;
  // The priority protocol's movers (higher-ranked neighbours near enough to
  // meet within the plan's horizon), from the neighbours' observed headings;
  // `ways`: the agent's best moves, for keep_right.
  [[nodiscard]] std::vector<Mover> movers(std::size_t agent, const Observation& o, std::span<const Action> ways) const;
  // keep_right, head-on: whether neighbour `nb`, ahead in the agent's lane
  // along its only best move `way` and coming the other way, goes first (1)
  // or the agent does (0); -1 when that does not decide (not head-on, or
  // both or neither can make way to their right).
  [[nodiscard]] int head_on_first(std::size_t agent, const Observation& o, const Neighbour& nb, Action way) const;
  // keep_right, among equal moves: `first` unless it takes the agent
  // sideways into the lane of a neighbour coming the other way along one of
  // `ways`, then the first of `ways` that does not (`first` when none).
  [[nodiscard]] Action lane_choice(std::size_t agent, const Observation& o, Action first,
                                   std::span<const Action> ways) const;
  // The heading keep_right reads for a neighbour of o (seen now, or
  // remembered): its last observed move; `assumed` when it has never been
  // seen moving.
  [[nodiscard]] Coord seen_heading(std::size_t agent, const Neighbour& nb, Coord assumed) const;
  // Whether neighbour nb, at work, comes the other way to direction h (its
  // seen heading, or never seen moving).
  [[nodiscard]] bool coming_back(std::size_t agent, const Neighbour& nb, Delta h) const;
  void remember(std::size_t agent, const Observation& o);
  // Whether the shield allows the agent only stay on `c`, with the
  // neighbours of o where they stand.
  [[nodiscard]] bool frozen_at(const Observation& o, Cell c) const;
  // The cell move `a` takes the agent to when it would be frozen_at there,
  // and it is not its goal (freeze_patience, avoid_deadlock).
  [[nodiscard]] std::optional<Cell> freezing_target(std::size_t agent, const Observation& o, Action a) const;
  // Whether avoid_deadlock's "for good" holds for the agent (rule paper,
  // no coins, a goal task).
  [[nodiscard]] bool deadlock_applies(std::size_t agent) const;
  // Whether the agent on `target` and some of the neighbours at work of o
  // would form a part that never moves again (avoid_deadlock).
  [[nodiscard]] bool closes_deadlock(const Observation& o, Cell target) const;
  // avoid_shutting_in: the index in known.neighbours of a neighbour at
  // work that parking on `goal` would cut off from the side of the goal the
  // agent stands on (known.self), or -1.
  [[nodiscard]] int shuts_in(std::size_t agent, const Observation& known, Cell goal) const;
  // o with the neighbours remembered from the last kMemory steps added.
  [[nodiscard]] Observation recalled(std::size_t agent, const Observation& o, std::vector<Neighbour>& buf) const;

  // The static frame problem of the agent's decision; its frame
  // R_{i,k_stat}(p) from frames_ when the map is small enough.
  [[nodiscard]] StaticFrameProblem frame_problem(std::size_t agent, std::size_t state, const Observation& o,
                                                 std::span<const Cell> parked);

  const Shield& shield_;
  const PretrainedFleet& fleet_;
  OursSettings settings_;
  std::vector<std::unique_ptr<ReachAtlas>> atlas_storage_;
  std::vector<const ReachAtlas*> atlases_;  // by MotionModel::Kind
  MisController known_{fleet_};
  std::vector<AgentState> agents_;
  std::uint64_t salt_ = 0;  // the episode's seed, mixed into the ranks
  // By cell, passage_cells of the map when passage_first applies (rule
  // paper), else empty.
  std::vector<std::uint8_t> passage_;
  // Per agent, by cell: the cells of R_{i,k_stat}(p) (local_reach on the
  // map, which does not change, so kept across episodes), on maps of at
  // most kFrameCacheCells cells; larger maps compute it per decision. Each
  // agent's entry is touched by its own decisions only (threads decide
  // disjoint agents).
  static constexpr std::size_t kFrameCacheCells = 1024;
  std::vector<std::unordered_map<Cell, std::vector<Cell>>> frames_;
  // Per agent, by static_cache's key: the sampled model of the frame
  // problem (StaticFrameProblem::sampled_model) made with the pretrained
  // Q^tr, which does not change, so kept across episodes; a solve on it
  // draws what one from scratch draws. Only on maps of at most
  // kFrameCacheCells cells (a few MB per agent at most), and not while the
  // agent has a detour table. Each agent's entry is touched by its own
  // decisions only.
  static constexpr std::size_t kModelCacheSize = 1024;
  std::vector<std::map<CacheKey, SampledModel>> models_;
};

// The local planner of DMPS (Banerjee et al. 2024): when the greedy rollout
// of Q^tr meets a static or a worst-case dynamic constraint within k moves,
// solve the finite-horizon game over k moves in which both are paid alike
// (obstacle reward), with max Q^tr as terminal value, exactly, and act on it.
// Ties between equally valued moves (Q^tr's and the game's) are broken by the
// agent's own seeded generator, so mirror-symmetric meetings do not stay
// mirrored.
class DmpsController final : public Controller {
 public:
  DmpsController(const Shield& shield, const PretrainedFleet& fleet, int horizon = 7);
  [[nodiscard]] std::string_view name() const override { return "dmps"; }
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  [[nodiscard]] Action propose(std::size_t agent, const Observation& observation) override;
  [[nodiscard]] bool concurrent() const override { return true; }
  [[nodiscard]] std::uint64_t replans() const;

 private:
  const Shield& shield_;
  const PretrainedFleet& fleet_;
  int horizon_;
  std::vector<std::unique_ptr<ReachAtlas>> atlas_storage_;
  std::vector<const ReachAtlas*> atlases_;
  MisController known_{fleet_};
  std::vector<std::uint64_t> replans_;
  std::vector<Rng> rngs_;  // per agent: ties between equally valued moves
};

}  // namespace pshield
