// Mutation tests: each deliberately broken shield is caught by the exhaustive
// check on some scenario, with a trace that replays through T to a violation,
// while the real shield is certified on the same scenario. The compositional
// check does not certify them either.

#include <gtest/gtest.h>

#include "flawed_shields.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/verify/compositional.hpp"
#include "pshield/verify/exhaustive.hpp"
#include "test_support.hpp"
#include "verify_support.hpp"

namespace pshield {
namespace {

using test::opts;

struct MutantCase {
  test::Flaw flaw;
  const char* scenario;
};

void PrintTo(const MutantCase& c, std::ostream* os) {
  *os << to_string(c.flaw) << " on " << c.scenario;
}

class Mutant : public ::testing::TestWithParam<MutantCase> {};

TEST_P(Mutant, IsCaughtWithAReplayingTrace) {
  const Scenario sc =
      load_scenario(std::filesystem::path(PSHIELD_TEST_DATA_DIR) / "good" / GetParam().scenario, MapSearchPath{});
  const Shield real(sc);
  ASSERT_EQ(check_exhaustive(real, opts()).verdict, Verdict::certified) << "the real shield must pass here";
  ASSERT_EQ(check_compositional(real).verdict, Verdict::certified);

  const test::FlawedShield mutant(real, GetParam().flaw);
  const auto r = check_exhaustive(mutant, opts());
  ASSERT_EQ(r.verdict, Verdict::violated);
  ASSERT_TRUE(r.counterexample);
  const Counterexample& cex = *r.counterexample;
  EXPECT_EQ(cex.states.front(), initial_state(sc));
  // The trace replays: each shielded action is what the mutant allows, each
  // step leads to the next state, and the last one breaks the property.
  ObservationBuffer buf;
  for (std::size_t t = 0; t < cex.actions.size(); ++t) {
    for (std::size_t i = 0; i < sc.agents().size(); ++i) {
      if (cex.states[t].on_grid[i] == 0 || agent_done(sc, cex.states[t], i)) continue;
      const ActionMask m = mutant.allowed(mutant.observe(i, cex.states[t], buf));
      EXPECT_NE(m & (ActionMask{1} << static_cast<int>(cex.actions[t][i])), 0) << "step " << t << " agent " << i;
    }
    EXPECT_EQ(step(sc, cex.states[t], cex.actions[t]).next, cex.states[t + 1]);
  }
  const auto v = transition_violation(sc, cex.states[cex.states.size() - 2], cex.actions.back());
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, cex.violation);
  // And the real shield would not have taken that last step.
  const JointState& last = cex.states[cex.states.size() - 2];
  bool real_allows_all = true;
  for (std::size_t i = 0; i < sc.agents().size(); ++i) {
    if (last.on_grid[i] == 0 || agent_done(sc, last, i)) continue;
    const ActionMask m = real.allowed(real.observe(i, last, buf));
    real_allows_all = real_allows_all && (m & (ActionMask{1} << static_cast<int>(cex.actions.back()[i]))) != 0;
  }
  EXPECT_FALSE(real_allows_all);

  EXPECT_NE(check_compositional(mutant).verdict, Verdict::certified);
}

INSTANTIATE_TEST_SUITE_P(
    BrokenShields, Mutant,
    ::testing::Values(MutantCase{test::Flaw::ignores_staying_neighbour, "two_agents_see_each_other.json"},
                      MutantCase{test::Flaw::ignores_swaps, "two_agents_see_each_other.json"},
                      MutantCase{test::Flaw::assumes_neighbours_stay, "two_agents_see_each_other.json"},
                      MutantCase{test::Flaw::wrong_metric, "diagonal_agents_eight_connected.json"},
                      MutantCase{test::Flaw::off_by_one_range, "two_agents_see_each_other.json"},
                      MutantCase{test::Flaw::forgets_hazards, "coin_hazard_passage.json"},
                      MutantCase{test::Flaw::enters_parked_cell, "goal_beside_parked_agent.json"},
                      MutantCase{test::Flaw::parks_everyone, "two_agents_see_each_other.json"},
                      MutantCase{test::Flaw::precedence_inverted_first, "two_agents_precedence.json"},
                      MutantCase{test::Flaw::precedence_enters_cell, "two_agents_precedence.json"},
                      MutantCase{test::Flaw::precedence_equal_ranks, "two_agents_precedence.json"}),
    [](const auto& param_info) { return std::string(to_string(param_info.param.flaw)); });

}  // namespace
}  // namespace pshield
