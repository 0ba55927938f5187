#include "pshield/runtime/static_shield.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "pshield/models/scenario_io.hpp"
#include "pshield_test_config.hpp"

namespace pshield {
namespace {

// The agent was trained without walls; at deployment a wall stands between
// it and its goal. Row 1 is blocked except at x = 5.
//   ........
//   #####.##
//   ........
const char* kDetour = R"({"format": "pshield-scenario/1", "name": "detour",
    "map": {"rows": ["........", "#####.##", "........"]},
    "agents": [{"name": "a", "start": [1, 0], "goal": [1, 2]}]})";

struct Fixture {
  Scenario sc = parse_scenario(kDetour, "d.json", ".");
  AgentMdp mdp{sc, 0, false};
  Pretrained tr = pretrain_exact(mdp, {});
  Shield shield{sc};
  ObservationBuffer buf;
};

TEST(StaticShield, TheTrainedPolicyRunsIntoTheWall) {
  Fixture f;
  const std::size_t s = f.mdp.start();
  EXPECT_EQ(f.mdp.action(f.tr.q.argmax(s)), Action::down);
}

TEST(StaticShield, ExactReplanningFindsTheDetourThroughTheGap) {
  Fixture f;
  const Observation o = f.shield.observe(0, initial_state(f.sc), f.buf);
  const StaticFrameProblem p(f.sc, 0, f.mdp, f.tr.q, f.mdp.start(), o, {}, {});
  const FrameQ q = p.solve_exact();
  const Cell start = f.sc.grid().index({1, 0});
  EXPECT_EQ(f.mdp.action(q.argmax(start)), Action::right);
  // Follow Q^st: right to the gap (4), down twice (2), then left along the
  // bottom row; R_7([1, 0]) ends at [4, 2], so the eighth move leaves the
  // frame at [3, 2], on the shortest path to the goal.
  Cell c = start;
  int steps = 0;
  for (; steps < 30; ++steps) {
    const auto out = p.step(c, q.argmax(c));
    c = out.next;
    if (out.terminal) {
      ++steps;
      break;
    }
  }
  EXPECT_EQ(steps, 8);
  EXPECT_EQ(c, f.sc.grid().index({3, 2}));
}

TEST(StaticShield, SampledAgreesWithExactOnTheFirstMove) {
  Fixture f;
  const Observation o = f.shield.observe(0, initial_state(f.sc), f.buf);
  const StaticFrameProblem p(f.sc, 0, f.mdp, f.tr.q, f.mdp.start(), o, {}, {});
  const FrameQ exact = p.solve_exact();
  const Cell start = f.sc.grid().index({1, 0});
  int agree = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed);
    const FrameQ sampled = p.solve_sampled(rng);
    if (sampled.argmax(start) == exact.argmax(start)) ++agree;
  }
  EXPECT_GE(agree, 18);
}

TEST(StaticShield, BlockedCellsActLikeWalls) {
  Fixture f;
  const Observation o = f.shield.observe(0, initial_state(f.sc), f.buf);
  const Cell gap_side = f.sc.grid().index({2, 0});
  const Cell blocked[] = {gap_side};
  const StaticFrameProblem p(f.sc, 0, f.mdp, f.tr.q, f.mdp.start(), o, blocked, {});
  const auto out = p.step(f.sc.grid().index({1, 0}), 3);  // action 3 = right
  ASSERT_EQ(f.mdp.action(3), Action::right);
  EXPECT_FALSE(out.terminal);
  EXPECT_EQ(out.next, f.sc.grid().index({1, 0}));
  EXPECT_DOUBLE_EQ(out.value, -1.0 - 100.0);
}

TEST(StaticShield, LeavingTheFrameIsTerminalWithTheTrainedValue) {
  Fixture f;
  const Observation o = f.shield.observe(0, initial_state(f.sc), f.buf);
  StaticShieldSettings s;
  s.horizon = 1;
  const StaticFrameProblem p(f.sc, 0, f.mdp, f.tr.q, f.mdp.start(), o, {}, s);
  const Cell two = f.sc.grid().index({2, 0});
  const auto out = p.step(two, 3);  // from [2,0] right to [3,0], outside R_1([1,0])
  EXPECT_TRUE(out.terminal);
  EXPECT_NEAR(out.value, -1.0 + 0.99 * f.tr.q.max(f.mdp.state(f.sc.grid().index({3, 0}), 0)), 1e-4);
}

// local_reach is the breadth-first search of the whole map cut at `depth`:
// the same cells, in cell order, with the same fewest moves (bfs_distances
// is the reference), on random maps under both motion models, from cells
// near the border and inside, with depths beyond the map's size.
TEST(StaticShield, LocalReachIsTheBreadthFirstSearchCutAtTheDepth) {
  Rng rng(20261221);
  std::size_t compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const auto w = static_cast<std::int64_t>(1 + rng.below(12));
    const auto h = static_cast<std::int64_t>(1 + rng.below(12));
    std::vector<std::uint8_t> blocked(static_cast<std::size_t>(w * h));
    for (auto& b : blocked) b = rng.unit() < 0.3 ? 1 : 0;
    const Grid g(w, h, blocked);
    const MotionModel m(trial % 2 == 0 ? MotionModel::Kind::four_connected : MotionModel::Kind::eight_connected);
    const auto start = static_cast<Cell>(rng.below(g.cell_count()));
    if (!g.is_free(start)) continue;
    const int depth = static_cast<int>(rng.below(15));
    const std::vector<std::int32_t> dist = bfs_distances(g, m, start);
    LocalReach want;
    for (Cell c = 0; c < g.cell_count(); ++c) {
      if (dist[c] < 0 || dist[c] > depth) continue;
      want.cells.push_back(c);
      want.depth.push_back(static_cast<std::uint8_t>(dist[c]));
    }
    const LocalReach got = local_reach(g, m, start, depth);
    ASSERT_EQ(got.cells, want.cells) << "trial " << trial;
    ASSERT_EQ(got.depth, want.depth) << "trial " << trial;
    compared += got.cells.size();
  }
  EXPECT_GT(compared, 1000u);  // the maps were not all walls
}

}  // namespace
}  // namespace pshield

#include "pshield/runtime/baselines.hpp"

namespace pshield {
namespace {

TEST(DynaQ, ReplansAroundTheWallWhereMisStaysStuck) {
  const Scenario sc = parse_scenario(kDetour, "d.json", ".");
  const Shield shield(sc);
  const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::exact, {});
  MisController mis(fleet);
  EXPECT_FALSE(run_episode(shield, mis, {.seed = 1, .record_trace = false}).result.steps);
  DynaQController dynaq(shield, fleet, {});
  const Episode ep = run_episode(shield, dynaq, {.seed = 1, .record_trace = false});
  ASSERT_TRUE(ep.result.steps);
  EXPECT_LE(*ep.result.steps, 14);  // the detour is 10 steps; sampled re-planning may wander a little
  EXPECT_GT(dynaq.replans(), 0u);
  EXPECT_EQ(ep.result.collisions, 0u);
}

// exp1: two agents meet at the gap in mirror symmetry. Re-planning alone
// answers a mirrored configuration with mirrored moves, for ever; Dyna-Q's
// exploration (epsilon-greedy in re-planned steps, the agent's own seeded
// stream) breaks the symmetry. The control without exploration shows the
// check can fail.
TEST(DynaQ, ExplorationBreaksAMirrorSymmetricMeeting) {
  const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp1-narrow-corridor.json", {});
  const Shield shield(sc);
  const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::q_learning, {});
  StaticShieldSettings st;
  st.horizon = sc.horizons().stat;
  auto finished = [&](double explore) {
    DynaQController dynaq(shield, fleet, st, explore);
    int n = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const Episode ep = run_episode(shield, dynaq, {.seed = seed, .record_trace = false});
      EXPECT_EQ(ep.result.collisions, 0u);
      n += ep.result.steps ? 1 : 0;
    }
    return n;
  };
  EXPECT_EQ(finished(DynaQController::kDefaultExplore), 10);
  EXPECT_LE(finished(0.0), 3);
}

}  // namespace
}  // namespace pshield
