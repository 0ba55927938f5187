#include "pshield/synth/reach.hpp"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <set>

#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"
#include "random_scenario.hpp"
#include "test_support.hpp"

namespace pshield {
namespace {

std::set<Cell> as_set(std::span<const Cell> s) {
  return {s.begin(), s.end()};
}

// The ground truth: cells at BFS distance <= k.
std::set<Cell> bfs_reach(const Grid& g, MotionModel m, Cell p, int k) {
  const auto d = bfs_distances(g, m, p);
  std::set<Cell> out;
  for (Cell c = 0; c < g.cell_count(); ++c) {
    if (d[c] >= 0 && d[c] <= k) out.insert(c);
  }
  return out;
}

void expect_engines_agree(const Grid& g, MotionModel m, int K) {
  const ReachAtlas bfs(g, m, K, ReachAtlas::Engine::bfs);
  const ReachAtlas gb(g, m, K, ReachAtlas::Engine::graphblas);
  const ReachAtlas bg(g, m, K, ReachAtlas::Engine::boost_graph);
  EXPECT_EQ(bfs, gb);
  EXPECT_EQ(bfs, bg);
  for (Cell p = 0; p < g.cell_count(); ++p) {
    if (!g.is_free(p)) continue;
    for (int k = 0; k <= K; ++k)
      ASSERT_EQ(as_set(bfs.reach(p, k)), bfs_reach(g, m, p, k)) << "cell " << p << " k " << k;
  }
}

TEST(ReachAtlas, OpenGridBallsHaveTheirClosedFormSize) {
  const Grid g(15, 15, std::vector<std::uint8_t>(225, 0));
  const ReachAtlas four(g, MotionModel(), 3);
  const ReachAtlas eight(g, MotionModel(MotionModel::Kind::eight_connected), 3);
  const Cell centre = g.index({7, 7});
  for (int k = 0; k <= 3; ++k) {
    EXPECT_EQ(four.reach(centre, k).size(), static_cast<std::size_t>(2 * k * k + 2 * k + 1));
    EXPECT_EQ(eight.reach(centre, k).size(), static_cast<std::size_t>((2 * k + 1) * (2 * k + 1)));
  }
  EXPECT_EQ(four.reach(centre, 0)[0], centre);
  // R(1 | p) is the motion model's one-step reach.
  EXPECT_EQ(as_set(four.reach(centre, 1)), as_set(MotionModel().one_step_reach(g, centre)));
}

TEST(ReachAtlas, DepthsAreNonDecreasing) {
  const Grid g(6, 4, {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0});
  const ReachAtlas a(g, MotionModel(), 4);
  for (Cell p = 0; p < g.cell_count(); ++p) {
    if (!g.is_free(p)) continue;
    const auto d = a.depths(p, 4);
    EXPECT_TRUE(std::is_sorted(d.begin(), d.end()));
  }
}

TEST(ReachAtlas, EnginesAgreeOnABenchmarkMap) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  const Grid g = read_movingai_map(dir / "room-32-32-4.map");
  expect_engines_agree(g, MotionModel(), 7);
  expect_engines_agree(g, MotionModel(MotionModel::Kind::eight_connected), 3);
}

TEST(ReachAtlas, MemoryIsCellsTimesBallNotCellsSquared) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  const Grid g = read_movingai_map(dir / "Berlin_1_256.map");
  const int K = 7;
  const ReachAtlas a(g, MotionModel(), K);
  const std::size_t ball = static_cast<std::size_t>(2 * K * K + 2 * K + 1);
  EXPECT_LE(a.stored_cells(), g.free_count() * ball);
  EXPECT_LT(a.stored_cells(), g.free_count() * g.free_count() / 100);
}

RC_GTEST_PROP(ReachAtlasProp, GraphBlasAndBoostEqualBfs, ()) {
  test::RandomLimits l;
  l.max_side = 9;
  const Scenario sc = test::random_scenario(l);
  const int K = *rc::gen::inRange(0, 6);
  for (MotionModel m : {MotionModel(), MotionModel(MotionModel::Kind::eight_connected)}) {
    const ReachAtlas bfs(sc.grid(), m, K, ReachAtlas::Engine::bfs);
    RC_ASSERT(bfs == ReachAtlas(sc.grid(), m, K, ReachAtlas::Engine::graphblas));
    RC_ASSERT(bfs == ReachAtlas(sc.grid(), m, K, ReachAtlas::Engine::boost_graph));
    for (Cell p = 0; p < sc.grid().cell_count(); ++p) {
      if (sc.grid().is_free(p)) RC_ASSERT(as_set(bfs.reach(p, K)) == bfs_reach(sc.grid(), m, p, K));
    }
  }
}

TEST(WorstCaseSet, IsTheProductOfTheNeighboursReachSets) {
  const Scenario sc = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "w", "map": {"rows": [".......", "......."]},
          "agents": [{"name": "i", "start": [3, 0], "goal": [3, 1], "sensing_range": 4},
                     {"name": "j", "start": [0, 0], "goal": [0, 1]},
                     {"name": "k", "start": [6, 1], "goal": [6, 0], "motion": "8-connected"}]})",
      "w.json", ".");
  const Shield shield(sc);
  const ReachAtlas four(sc.grid(), MotionModel(), 2);
  const ReachAtlas eight(sc.grid(), MotionModel(MotionModel::Kind::eight_connected), 2);
  const ReachAtlas* atlases[] = {&four, &eight};
  ObservationBuffer buf;
  const Observation o = shield.observe(0, initial_state(sc), buf);
  ASSERT_EQ(o.neighbours.size(), 2u);
  const WorstCaseSet w1 = worst_case_set(sc, o, atlases, 1);
  // j at [0,0] (4-connected): 3 cells; k at [6,1] (8-connected): 4 cells.
  EXPECT_EQ(w1.cardinality(), 3u * 4u);
  EXPECT_TRUE(w1.may_be_occupied(sc.grid().index({1, 0})));
  EXPECT_TRUE(w1.may_be_occupied(sc.grid().index({5, 0})));  // k's diagonal
  EXPECT_FALSE(w1.may_be_occupied(sc.grid().index({3, 0})));
  const WorstCaseSet w2 = worst_case_set(sc, o, atlases, 2);
  EXPECT_TRUE(w2.may_be_occupied(sc.grid().index({2, 0})));
  EXPECT_EQ(w2.self(), sc.grid().index({3, 0}));
}

}  // namespace
}  // namespace pshield
