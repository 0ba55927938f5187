#include "pshield/verify/optimal.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <map>

#include "pshield/models/scenario_io.hpp"
#include "random_scenario.hpp"

namespace pshield {
namespace {

Scenario inline_scenario(const std::string& body) {
  return parse_scenario(R"({"format": "pshield-scenario/1", "name": "t", )" + body + "}", "t.json", ".");
}

ActionMask all_moves(const Scenario& sc, std::size_t i) {
  ActionMask m = 1;
  for (Action a : sc.agents()[i].motion.moves())
    m = static_cast<ActionMask>(m | (ActionMask{1} << static_cast<int>(a)));
  return m;
}

// What a policy under the shield can do: any allowed action, for active agents.
ActionMask allowed_by(const Shield& shield, std::size_t i, const JointState& s) {
  if (!shield.scenario().agents()[i].shielded) return all_moves(shield.scenario(), i);
  ObservationBuffer buf;
  return shield.allowed(shield.observe(i, s, buf));
}

bool all_done(const Scenario& sc, const JointState& s) {
  for (std::size_t i = 0; i < s.positions.size(); ++i) {
    if (s.on_grid[i] != 0 && !agent_done(sc, s, i)) return false;
  }
  return true;
}

// Every joint action a policy under the shield can take from s.
std::vector<std::vector<Action>> joint_actions(const Shield& shield, const JointState& s) {
  const Scenario& sc = shield.scenario();
  std::vector<std::vector<Action>> out{{}};
  for (std::size_t i = 0; i < s.positions.size(); ++i) {
    std::vector<Action> mine{Action::stay};
    if (s.on_grid[i] != 0 && !agent_done(sc, s, i)) {
      const ActionMask m = allowed_by(shield, i, s);
      for (Action a : sc.agents()[i].motion.moves()) {
        if ((m >> static_cast<int>(a)) & 1U) mine.push_back(a);
      }
    }
    std::vector<std::vector<Action>> grown;
    for (const auto& prefix : out) {
      for (Action a : mine) {
        grown.push_back(prefix);
        grown.back().push_back(a);
      }
    }
    out = std::move(grown);
  }
  return out;
}

using Key = std::tuple<std::vector<Cell>, std::vector<std::uint8_t>, std::vector<std::uint8_t>>;
Key key(const JointState& s) {
  return {s.positions, s.coin_present, s.on_grid};
}

// Independent brute force: breadth-first over JointStates by T, every joint
// action enumerated; the level at which all agents are first done.
std::optional<int> brute_makespan(const Shield& shield) {
  const Scenario& sc = shield.scenario();
  std::map<Key, int> seen;
  std::vector<JointState> level{initial_state(sc)};
  seen[key(level[0])] = 0;
  for (int t = 0; !level.empty(); ++t) {
    std::vector<JointState> next;
    for (const JointState& s : level) {
      if (all_done(sc, s)) return t;
      for (const auto& a : joint_actions(shield, s)) {
        JointState n = step(sc, s, a).next;
        if (seen.emplace(key(n), t + 1).second) next.push_back(std::move(n));
      }
    }
    level = std::move(next);
  }
  return std::nullopt;
}

// Independent brute force of the best return: every (state, time) up to
// max_steps, the episode ending when all are done.
double brute_best_return(const Shield& shield) {
  const Scenario& sc = shield.scenario();
  std::map<Key, std::pair<JointState, double>> layer{{key(initial_state(sc)), {initial_state(sc), 0.0}}};
  double best = -std::numeric_limits<double>::infinity();
  for (int t = 0; !layer.empty(); ++t) {
    std::map<Key, std::pair<JointState, double>> next;
    for (const auto& [k, sv] : layer) {
      const auto& [s, v] = sv;
      if (all_done(sc, s) || t == sc.episode().max_steps) {
        best = std::max(best, v);
        continue;
      }
      for (const auto& a : joint_actions(shield, s)) {
        StepResult r = step(sc, s, a);
        double w = v;
        for (double x : r.rewards) w += x;
        auto [it, fresh] = next.try_emplace(key(r.next), r.next, w);
        if (!fresh) it->second.second = std::max(it->second.second, w);
      }
    }
    layer = std::move(next);
  }
  return best;
}

// The plan is one a policy under the shield can make happen: each action
// allowed, each state T of the one before, the return as summed by T.
void expect_valid_plan(const Shield& shield, const JointPlan& p) {
  const Scenario& sc = shield.scenario();
  ASSERT_EQ(p.states.size(), p.actions.size() + 1);
  EXPECT_EQ(p.states[0], initial_state(sc));
  double ret = 0;
  for (std::size_t t = 0; t < p.actions.size(); ++t) {
    const JointState& s = p.states[t];
    EXPECT_FALSE(all_done(sc, s)) << "the episode ended before step " << t;
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
      if (s.on_grid[i] == 0 || agent_done(sc, s, i)) {
        EXPECT_EQ(p.actions[t][i], Action::stay);
      } else {
        EXPECT_TRUE((allowed_by(shield, i, s) >> static_cast<int>(p.actions[t][i])) & 1U)
            << "step " << t << " agent " << i << " takes " << to_string(p.actions[t][i]);
      }
    }
    const StepResult r = step(sc, s, p.actions[t]);
    for (double x : r.rewards) ret += x;
    EXPECT_EQ(r.next, p.states[t + 1]) << "step " << t;
  }
  EXPECT_DOUBLE_EQ(ret, p.total_return);
  EXPECT_EQ(p.finished, all_done(sc, p.states.back()));
}

// The mutant: a search that lets every agent take any move, ignoring the shield.
OptimalResult ignoring_shield(const Scenario& sc) {
  return solve_optimal(sc, [&](std::size_t i, const JointState&) { return all_moves(sc, i); });
}

TEST(Optimal, OneAgentNeedsItsDistance) {
  const Shield shield(inline_scenario(R"("map": {"rows": ["......", ".####.", "......"]},
      "agents": [{"name": "a", "start": [0, 0], "goal": [5, 2]}])"));
  const OptimalResult r = solve_optimal(shield);
  ASSERT_EQ(r.status, OptimalStatus::solved);
  ASSERT_TRUE(r.fastest && r.best_return);
  EXPECT_EQ(r.fastest->steps(), 7);
  EXPECT_EQ(r.best_return->steps(), 7);
  EXPECT_DOUBLE_EQ(r.best_return->total_return, 100.0 - 7.0);  // goal reward minus one per step
  EXPECT_TRUE(r.best_return->finished);
  expect_valid_plan(shield, *r.fastest);
  expect_valid_plan(shield, *r.best_return);
}

TEST(Optimal, StartOnGoalIsDoneAtOnce) {
  const Shield shield(inline_scenario(R"("map": {"rows": ["..."]},
      "agents": [{"name": "a", "start": [1, 0], "goal": [1, 0]}])"));
  const OptimalResult r = solve_optimal(shield);
  ASSERT_TRUE(r.fastest && r.best_return);
  EXPECT_EQ(r.fastest->steps(), 0);
  EXPECT_DOUBLE_EQ(r.best_return->total_return, 0.0);
}

// Head-on in a corridor with a bay two cells deep: one agent must step
// aside. Ignoring the shield, it ducks one cell and the other follows it
// through at once: 4 + 2 = 6 steps, return 200 - (5 + 6). The shield forbids
// entering a cell the other could reach next, so the real optimum is slower.
const char* const kCorridorWithBay =
    R"("map": {"rows": ["#######", "#.....#", "###.###", "###.###", "#######"]},
    "agents": [{"name": "a", "start": [1, 1], "goal": [5, 1]}, {"name": "b", "start": [5, 1], "goal": [1, 1]}])";
// The same with a bay one cell deep: whoever waits in it keeps the corridor
// cell beside it in its reach, so under the shield nobody ever passes.
const char* const kCorridorWithShallowBay = R"("map": {"rows": ["#######", "#.....#", "###.###", "#######"]},
    "agents": [{"name": "a", "start": [1, 1], "goal": [5, 1]}, {"name": "b", "start": [5, 1], "goal": [1, 1]}],
    "episode": {"max_steps": 20})";

TEST(Optimal, HeadOnInACorridorWithABay) {
  const Scenario sc = inline_scenario(kCorridorWithBay);
  const Shield shield(sc);
  const OptimalResult r = solve_optimal(shield);
  ASSERT_EQ(r.status, OptimalStatus::solved);
  ASSERT_TRUE(r.fastest && r.best_return);
  expect_valid_plan(shield, *r.fastest);
  expect_valid_plan(shield, *r.best_return);
  EXPECT_EQ(r.fastest->steps(), brute_makespan(shield));
  EXPECT_DOUBLE_EQ(r.best_return->total_return, brute_best_return(shield));
  EXPECT_TRUE(r.best_return->finished);

  const OptimalResult mutant = ignoring_shield(sc);
  ASSERT_TRUE(mutant.fastest && mutant.best_return);
  EXPECT_EQ(mutant.fastest->steps(), 6);
  EXPECT_DOUBLE_EQ(mutant.best_return->total_return, 200.0 - 11.0);
  // The mutant is strictly better, so the tests tell the two apart.
  EXPECT_LT(mutant.fastest->steps(), r.fastest->steps());
  EXPECT_GT(mutant.best_return->total_return, r.best_return->total_return);
}

// b rests on its goal next to a's goal: a sees it, and its shield never lets
// a enter a cell b could reach. No plan finishes; the best episode is to run
// out the clock.
// b rests on its goal from the start; with parked "mobile" the shield treats
// it as able to move, so a may never enter [3, 0], the cell beside it.
const char* const kGoalNeverEntered = R"("map": {"rows": ["....."]}, "episode": {"max_steps": 10},
    "shield": {"parked": "mobile"},
    "agents": [{"name": "a", "start": [0, 0], "goal": [3, 0]}, {"name": "b", "start": [4, 0], "goal": [4, 0]}])";

TEST(Optimal, GoalThatTheShieldNeverLetsInIsUnreachable) {
  const Scenario sc = inline_scenario(kGoalNeverEntered);
  const Shield shield(sc);
  const OptimalResult r = solve_optimal(shield);
  ASSERT_EQ(r.status, OptimalStatus::solved);
  EXPECT_FALSE(r.fastest);
  ASSERT_TRUE(r.best_return);
  EXPECT_FALSE(r.best_return->finished);
  EXPECT_EQ(r.best_return->steps(), 10);
  EXPECT_DOUBLE_EQ(r.best_return->total_return, -10.0);
  expect_valid_plan(shield, *r.best_return);

  // Under the default parked "static" b forbids only its own cell: a gets in.
  std::string body = kGoalNeverEntered;
  body.replace(body.find(R"("parked": "mobile")"), 18, R"("parked": "static")");
  const Shield parked(inline_scenario(body));
  const OptimalResult rp = solve_optimal(parked);
  ASSERT_EQ(rp.status, OptimalStatus::solved);
  ASSERT_TRUE(rp.fastest);
  EXPECT_EQ(rp.fastest->steps(), 3);
  EXPECT_DOUBLE_EQ(rp.best_return->total_return, 97.0);

  const OptimalResult mutant = ignoring_shield(sc);
  ASSERT_TRUE(mutant.fastest);
  EXPECT_EQ(mutant.fastest->steps(), 3);
}

TEST(Optimal, AShallowBayDeadlocksUnderTheShield) {
  const Scenario sc = inline_scenario(kCorridorWithShallowBay);
  const Shield shield(sc);
  const OptimalResult r = solve_optimal(shield);
  ASSERT_EQ(r.status, OptimalStatus::solved);
  EXPECT_FALSE(r.fastest);
  EXPECT_FALSE(brute_makespan(shield));
  ASSERT_TRUE(r.best_return);
  EXPECT_FALSE(r.best_return->finished);
  EXPECT_DOUBLE_EQ(r.best_return->total_return, brute_best_return(shield));
  expect_valid_plan(shield, *r.best_return);
  const OptimalResult mutant = ignoring_shield(sc);
  ASSERT_TRUE(mutant.fastest);
  EXPECT_EQ(mutant.fastest->steps(), 6);
}

TEST(Optimal, CoinsArePartOfTheState) {
  const Shield shield(inline_scenario(R"("map": {"rows": ["....."]},
      "agents": [{"name": "a", "start": [2, 0], "coins": "red"}],
      "coins": [{"at": [0, 0], "color": "red"}, {"at": [4, 0], "color": "red"}])"));
  const OptimalResult r = solve_optimal(shield);
  ASSERT_TRUE(r.fastest && r.best_return);
  EXPECT_EQ(r.fastest->steps(), 6);  // 2 to one end, 4 to the other
  EXPECT_DOUBLE_EQ(r.best_return->total_return, 200.0 - 6.0);
  expect_valid_plan(shield, *r.best_return);
}

// Two collectors of one colour share its coins: each takes the nearer one. A
// bound that made each agent tour every coin of its colour would overshoot.
TEST(Optimal, CollectorsOfOneColourShareTheWork) {
  const Shield shield(inline_scenario(R"("map": {"rows": ["......."]},
      "agents": [{"name": "a", "start": [2, 0], "coins": "red"}, {"name": "b", "start": [4, 0], "coins": "red"}],
      "coins": [{"at": [0, 0], "color": "red"}, {"at": [6, 0], "color": "red"}])"));
  const OptimalResult r = solve_optimal(shield);
  ASSERT_TRUE(r.fastest && r.best_return);
  EXPECT_EQ(r.fastest->steps(), 2);
  EXPECT_DOUBLE_EQ(r.best_return->total_return, 200.0 - 4.0);
  EXPECT_EQ(r.fastest->steps(), brute_makespan(shield));
  EXPECT_DOUBLE_EQ(r.best_return->total_return, brute_best_return(shield));
}

// A positive step reward makes costs negative: the layered programme decides
// (here: wander, collecting the step reward, and reach the goal on the last
// step: 6 + 2, where the fastest plan earns 3 + 2).
TEST(Optimal, PositiveStepRewardIsSolvedByLayers) {
  const Shield shield(inline_scenario(R"("map": {"rows": ["...."]}, "rewards": {"step": 1, "goal": 2},
      "episode": {"max_steps": 6}, "agents": [{"name": "a", "start": [0, 0], "goal": [3, 0]}])"));
  const OptimalResult r = solve_optimal(shield);
  ASSERT_TRUE(r.fastest && r.best_return);
  EXPECT_EQ(r.fastest->steps(), 3);
  EXPECT_DOUBLE_EQ(r.fastest->total_return, 5.0);
  EXPECT_TRUE(r.best_return->finished);
  EXPECT_EQ(r.best_return->steps(), 6);
  EXPECT_DOUBLE_EQ(r.best_return->total_return, 8.0);
  EXPECT_DOUBLE_EQ(r.best_return->total_return, brute_best_return(shield));
  expect_valid_plan(shield, *r.best_return);
}

TEST(Optimal, LimitIsReportedNotACrash) {
  const Shield shield(inline_scenario(kCorridorWithBay));
  const OptimalResult r = solve_optimal(shield, {.max_states = 3});
  EXPECT_EQ(r.status, OptimalStatus::limit_hit);
  EXPECT_FALSE(r.best_return);
  EXPECT_NE(r.limit_reason.find("--max-states"), std::string::npos);
}

// A small copy of a random scenario: the brute force stays cheap.
Scenario with_max_steps(const Scenario& sc, int max_steps) {
  EpisodeSettings ep = sc.episode();
  ep.max_steps = std::min(ep.max_steps, max_steps);
  return Scenario(sc.name(), sc.grid(), {sc.agents().begin(), sc.agents().end()},
                  {sc.coins().begin(), sc.coins().end()}, sc.rewards(), ep, sc.horizons(), sc.shield(),
                  sc.map_source());
}

RC_GTEST_PROP(OptimalProp, MatchesBruteForceOnTinyScenarios, ()) {
  test::RandomLimits limits;
  limits.max_side = 4;
  limits.max_agents = 3;
  limits.max_coins = 2;
  const Shield shield(with_max_steps(test::random_scenario(limits), 8));
  const OptimalResult r = solve_optimal(shield);
  RC_ASSERT(r.status == OptimalStatus::solved);
  const auto brute = brute_makespan(shield);
  RC_ASSERT(r.fastest.has_value() == brute.has_value());
  if (brute) RC_ASSERT(r.fastest->steps() == *brute);
  RC_ASSERT(r.best_return.has_value());
  const double best = brute_best_return(shield);
  RC_ASSERT(std::abs(r.best_return->total_return - best) < 1e-6);
}

}  // namespace
}  // namespace pshield
