#pragma once
// Compositional (assume-guarantee) check of the safety property, after
// proofs/THEOREM.md: every violation involves one agent (a wall, a hazard)
// or two (a vertex conflict, a swap); observing more agents or believing more
// hazards present only removes allowed actions (monotonicity); stay is always
// allowed. So it suffices to check
//   - each agent kind alone on every free cell, under every presence of the
//     coins next to it: no allowed move into a wall or a present hazard;
//   - each pair of agent kinds on every pair of cells close enough to
//     interact, each seeing only the other and no hazard (the most permissive
//     observation): no allowed pair of moves meets in a cell or swaps; and,
//     when finished agents park (on_done "stay", parked "static"), the same
//     with either agent parked: it only stays, and the other's mask comes
//     from an observation that flags it parked;
// on the real map. Agents are grouped into kinds (motion model, sensing
// range), so the cost grows with kinds, not agents. The pair enumeration
// moves each agent by its real motion model, so it is exact for the pair
// whatever model the shield assumes for neighbours. The premises (every agent
// shielded, the shield monotone at every configuration checked, observe()
// flagging a neighbour parked exactly when it is done and parks) are checked
// too; when one fails, or a pair check fails, the verdict is inconclusive and
// says why. The allowed moves come from the shield itself, so the check
// covers either shield.rule ("paper" or "precedence") as deployed; the rule
// only changes which sensing ranges pass (THEOREM.md, Lemmas 5 and 5p).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pshield/synth/shield.hpp"
#include "pshield/verify/exhaustive.hpp"
#include "pshield/verify/result.hpp"

namespace pshield {

struct AgentKind {
  MotionModel motion;
  int sensing_range = 0;
  std::vector<std::size_t> agents;  // indices of the agents of this kind
};

struct PairWitness {
  Cell first_cell = 0;
  Cell second_cell = 0;
  Action first_action = Action::stay;
  Action second_action = Action::stay;
  ViolationKind kind = ViolationKind::vertex_conflict;
  bool first_parked = false;  // the configuration: which agent, if any, is parked
  bool second_parked = false;
};

struct PairResult {
  std::size_t first_kind = 0;
  std::size_t second_kind = 0;
  // Configurations checked: each ordered pair of cells once with both agents
  // mobile and, when finished agents park (on_done "stay", parked "static"),
  // once with each of the two parked.
  std::uint64_t configurations = 0;
  std::uint64_t parked_configurations = 0;  // those of them with one agent parked
  std::optional<PairWitness> witness;       // set when the pair check failed
};

struct SingleResult {
  std::size_t agent = 0;  // the representative of its motion, range and colour
  std::uint64_t configurations = 0;
  std::optional<Violation> witness;  // a move into a wall or a present hazard
  Cell cell = 0;
};

struct CompositionalResult {
  Verdict verdict = Verdict::certified;  // certified or inconclusive
  std::string reason;                    // why inconclusive
  std::vector<AgentKind> kinds;
  std::vector<PairResult> pairs;
  std::vector<SingleResult> singles;
  std::uint64_t configurations = 0;
};

template <ShieldModel S>
[[nodiscard]] CompositionalResult check_compositional(const S& shield);

extern template CompositionalResult check_compositional<Shield>(const Shield&);

}  // namespace pshield

#include "pshield/verify/detail/compositional_impl.hpp"
