#include "pshield/verify/exhaustive.hpp"

namespace pshield {

std::string_view to_string(Verdict v) noexcept {
  switch (v) {
    case Verdict::certified:
      return "certified";
    case Verdict::violated:
      return "violated";
    case Verdict::inconclusive:
      return "inconclusive";
  }
  return "?";
}

std::optional<Violation> transition_violation(const Scenario& scenario, const JointState& from,
                                              std::span<const Action> actions) {
  const Grid& g = scenario.grid();
  for (std::size_t i = 0; i < from.positions.size(); ++i) {
    if (from.on_grid[i] == 0 || agent_done(scenario, from, i) || actions[i] == Action::stay) continue;
    const auto t = scenario.agents()[i].motion.step(g, from.positions[i], actions[i]);
    if (!t) return Violation{ViolationKind::blocked_cell, i, i, from.positions[i]};
    if (is_hazard_for(scenario, i, *t, from.coin_present)) return Violation{ViolationKind::hazard, i, i, *t};
  }
  const StepResult r = step(scenario, from, actions);
  if (!r.conflicts.empty()) return r.conflicts.front();
  return check_state(scenario, r.next);
}

template ExhaustiveResult check_exhaustive<Shield>(const Shield&, const ExhaustiveOptions&);

}  // namespace pshield
