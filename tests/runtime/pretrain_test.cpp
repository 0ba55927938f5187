#include "pshield/runtime/pretrain.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pshield/models/scenario_io.hpp"
#include "test_support.hpp"

namespace pshield {
namespace {

Scenario open10(const std::string& agents, const std::string& coins = "[]") {
  std::string rows;
  for (int y = 0; y < 10; ++y) rows += std::string(y ? ", " : "") + "\"..........\"";
  return parse_scenario(R"({"format": "pshield-scenario/1", "name": "open", "map": {"rows": [)" + rows +
                            R"(]}, "agents": )" + agents + R"(, "coins": )" + coins + "}",
                        "open.json", ".");
}

// Greedy rollout on the MDP: steps until terminal, or -1 after `limit`.
int greedy_steps(const AgentMdp& mdp, const QTable& q, int limit = 1000) {
  std::size_t s = mdp.start();
  for (int t = 0; t < limit; ++t) {
    if (mdp.terminal(s)) return t;
    s = mdp.step(s, q.argmax(s)).next;
  }
  return -1;
}

TEST(Pretrain, ExactValuesAreTheDiscountedReturnOfAShortestPath) {
  const Scenario sc = open10(R"([{"name": "a", "start": [0, 0], "goal": [6, 3]}])");
  const AgentMdp mdp(sc, 0, false);
  const PretrainSettings settings;
  const Pretrained p = pretrain_exact(mdp, settings);
  ASSERT_TRUE(p.converged);
  const int d = 9;
  double v = 0;
  for (int t = 0; t < d - 1; ++t) v += std::pow(settings.gamma, t) * -1.0;
  v += std::pow(settings.gamma, d - 1) * (100.0 - 1.0);
  EXPECT_NEAR(p.q.max(mdp.start()), v, 1e-3);
  EXPECT_EQ(greedy_steps(mdp, p.q), d);
}

TEST(Pretrain, QLearningFindsAShortestPathAndRecordsItsModel) {
  const Scenario sc = open10(R"([{"name": "a", "start": [0, 0], "goal": [6, 3]}])");
  const AgentMdp mdp(sc, 0, false);
  const Pretrained p = pretrain_q_learning(mdp, {});
  EXPECT_EQ(greedy_steps(mdp, p.q), 9);
  ASSERT_TRUE(p.model);
  EXPECT_GT(p.model->size(), 100u);
  // Every recorded sample is what the model does.
  for (std::size_t s = 0; s < mdp.state_count(); ++s) {
    for (std::size_t a = 0; a < mdp.action_count(); ++a) {
      if (const auto m = p.model->query(s, a)) {
        const auto o = mdp.step(s, a);
        EXPECT_EQ(m->next, o.next);
        EXPECT_FLOAT_EQ(static_cast<float>(m->reward), static_cast<float>(o.reward));
      }
    }
  }
}

// episode.actions "with_stay": stay is the last column; it stays put and pays
// a step, so it is never the best action away from the goal, and the learned
// values and paths are those of the paper's action set.
TEST(Pretrain, WithStayAddsALastStayColumnThatCostsAStep) {
  for (const char* motion : {"4-connected", "8-connected"}) {
    const Scenario paper =
        open10(std::string(R"([{"name": "a", "start": [0, 0], "goal": [6, 3], "motion": ")") + motion + R"("}])");
    const Scenario sc = paper.with_actions(ActionSet::with_stay);
    const AgentMdp without(paper, 0, false);
    const AgentMdp mdp(sc, 0, false);
    ASSERT_EQ(mdp.action_count(), without.action_count() + 1) << motion;
    const std::size_t stay = mdp.action_count() - 1;
    EXPECT_EQ(mdp.action(stay), Action::stay);
    for (std::size_t a = 0; a < without.action_count(); ++a) EXPECT_EQ(mdp.action(a), without.action(a));
    const auto o = mdp.step(mdp.start(), stay);
    EXPECT_EQ(o.next, mdp.start());
    EXPECT_DOUBLE_EQ(o.reward, sc.rewards().step);
    const Pretrained exact = pretrain_exact(mdp, {});
    const Pretrained exact_paper = pretrain_exact(without, {});
    EXPECT_NEAR(exact.q.max(mdp.start()), exact_paper.q.max(without.start()), 1e-3) << motion;
    for (std::size_t s = 0; s < mdp.state_count(); ++s) {
      if (!mdp.terminal(s)) {
        EXPECT_NE(exact.q.argmax(s), stay) << motion << " state " << s;
      }
    }
    const Pretrained learned = pretrain_q_learning(mdp, {});
    EXPECT_EQ(learned.q.actions(), mdp.action_count());
    EXPECT_EQ(greedy_steps(mdp, learned.q), greedy_steps(without, exact_paper.q)) << motion;
  }
}

TEST(Pretrain, SameSeedSameTable) {
  const Scenario sc = open10(R"([{"name": "a", "start": [2, 2], "goal": [9, 9]}])");
  const AgentMdp mdp(sc, 0, false);
  PretrainSettings s;
  s.seed = 5;
  const Pretrained a = pretrain_q_learning(mdp, s);
  const Pretrained b = pretrain_q_learning(mdp, s);
  for (std::size_t st = 0; st < mdp.state_count(); ++st) {
    for (std::size_t k = 0; k < mdp.action_count(); ++k) ASSERT_EQ(a.q.at(st, k), b.q.at(st, k));
  }
}

TEST(Pretrain, ObstacleFreeTrainingIgnoresWallsAndTheOptionDoesNot) {
  const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp1-narrow-corridor.json", {});
  // Through the gap: 10 steps either way (the gap lies on a shortest path).
  for (bool walls : {false, true}) {
    const AgentMdp mdp(sc, 0, walls);
    EXPECT_EQ(greedy_steps(mdp, pretrain_exact(mdp, {}).q), 10) << walls;
  }
  // A goal behind a wall: the obstacle-free table walks straight into it.
  const Scenario wall = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "w", "map": {"rows": ["#####", "#.#.#", "#...#", "#####"]},
          "agents": [{"name": "a", "start": [1, 1], "goal": [3, 1]}]})",
      "w.json", ".");
  EXPECT_EQ(greedy_steps(AgentMdp(wall, 0, false), pretrain_exact(AgentMdp(wall, 0, false), {}).q), 2);
  EXPECT_EQ(greedy_steps(AgentMdp(wall, 0, true), pretrain_exact(AgentMdp(wall, 0, true), {}).q), 4);
}

TEST(Pretrain, CollectingAgentsLearnToTakeEveryCoin) {
  const Scenario sc =
      open10(R"([{"name": "r", "start": [0, 0], "coins": "red"}])",
             R"([{"at": [5, 0], "color": "red"}, {"at": [5, 5], "color": "red"}, {"at": [0, 9], "color": "blue"}])");
  const AgentMdp mdp(sc, 0, false);
  EXPECT_EQ(mdp.state_count(), 100u * 4u);
  EXPECT_EQ(greedy_steps(mdp, pretrain_exact(mdp, {}).q), 10);
  EXPECT_EQ(greedy_steps(mdp, pretrain_q_learning(mdp, {}).q), 10);
}

}  // namespace
}  // namespace pshield

namespace pshield {
namespace {

// The closed form on the BFS distance equals value iteration, with and
// without walls, for both motion models (the fleet-scale exact path).
TEST(Pretrain, DistanceValuesEqualValueIteration) {
  for (const char* motion : {"4-connected", "8-connected"}) {
    for (bool walls : {false, true}) {
      const Scenario sc = parse_scenario(std::string(R"({"format": "pshield-scenario/1", "name": "w",
          "map": {"rows": ["......", ".##.#.", "...#..", "#.....", "..#.#."]},
          "agents": [{"name": "a", "start": [0, 0], "goal": [5, 4], "motion": ")") +
                                             motion + R"("}]})",
                                         "w.json", ".");
      const AgentMdp mdp(sc, 0, walls);
      PretrainSettings settings;
      settings.tolerance = 1e-7;
      const auto by_distance = exact_values_by_distance(mdp, settings);
      ASSERT_TRUE(by_distance);
      const auto by_iteration = exact_values_by_iteration(mdp, settings);
      for (Cell c = 0; c < sc.grid().cell_count(); ++c) {
        if (walls && !sc.grid().is_free(c)) continue;
        EXPECT_NEAR((*by_distance)[c], by_iteration[c], 1e-3) << motion << " walls " << walls << " cell " << c;
      }
      // And the table derived from them picks the same moves.
      const QTable a(mdp, *by_distance, settings.gamma);
      const QTable b(mdp, by_iteration, settings.gamma);
      for (Cell c = 0; c < sc.grid().cell_count(); ++c) {
        if (!walls || sc.grid().is_free(c)) {
          EXPECT_NEAR(a.max(c), b.max(c), 1e-3);
        }
      }
      // pretrain_exact: metric-backed on the empty map, distance-backed with
      // walls; the same values either way.
      const Pretrained p = pretrain_exact(mdp, settings);
      for (Cell c = 0; c < sc.grid().cell_count(); ++c) {
        if (!walls || sc.grid().is_free(c)) {
          EXPECT_NEAR(p.q.max(c), b.max(c), 1e-3) << motion << " walls " << walls << " cell " << c;
        }
      }
      if (walls) {
        EXPECT_EQ(p.q.bytes(), a.bytes());
      } else {
        EXPECT_LE(p.q.bytes(), (6 + 5 + 1) * sizeof(float));  // V per distance, nothing per cell
      }
      // One float per state: 1/|A| of a dense table.
      EXPECT_EQ(a.bytes(), mdp.state_count() * sizeof(float));
      EXPECT_EQ(QTable(mdp.state_count(), mdp.action_count()).bytes(), a.bytes() * mdp.action_count());
    }
  }
}

TEST(Pretrain, DistanceFormDoesNotApplyToCoinsOrRewardingSteps) {
  const Scenario coins = parse_scenario(R"({"format": "pshield-scenario/1", "name": "c", "map": {"rows": ["...."]},
      "agents": [{"name": "a", "start": [0, 0], "coins": "red"}], "coins": [{"at": [3, 0], "color": "red"}]})",
                                        "c.json", ".");
  EXPECT_FALSE(exact_values_by_distance(AgentMdp(coins, 0, false), {}));
  const Scenario paid = parse_scenario(R"({"format": "pshield-scenario/1", "name": "p", "map": {"rows": ["...."]},
      "agents": [{"name": "a", "start": [0, 0], "goal": [3, 0]}], "rewards": {"step": 1}})",
                                       "p.json", ".");
  EXPECT_FALSE(exact_values_by_distance(AgentMdp(paid, 0, false), {}));
  // Value iteration still solves them: walking right is best for the coin.
  const Pretrained p = pretrain_exact(AgentMdp(coins, 0, false), {});
  EXPECT_TRUE(p.converged);
  EXPECT_FALSE(p.q.dense());
}

}  // namespace
}  // namespace pshield
