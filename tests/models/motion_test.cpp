#include "pshield/models/motion.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace pshield {
namespace {

// . . .
// . # .
// . . .
Grid ring() {
  return Grid(3, 3, {0, 0, 0, 0, 1, 0, 0, 0, 0});
}

TEST(Action, NamesRoundTrip) {
  for (std::size_t i = 0; i < kActionCount; ++i) {
    const auto a = static_cast<Action>(i);
    EXPECT_EQ(action_from_string(to_string(a)), a);
  }
  EXPECT_FALSE(action_from_string("jump"));
}

TEST(Action, UpDecreasesY) {
  EXPECT_EQ(delta(Action::up).dy, -1);
  EXPECT_EQ(delta(Action::down).dy, 1);
  EXPECT_EQ(delta(Action::left).dx, -1);
  EXPECT_EQ(delta(Action::right).dx, 1);
}

TEST(MotionModel, FourConnectedSteps) {
  const Grid g = ring();
  const MotionModel m;
  EXPECT_EQ(m.name(), "4-connected");
  EXPECT_EQ(m.moves().size(), 4u);
  EXPECT_EQ(m.step(g, g.index({0, 0}), Action::right), g.index({1, 0}));
  EXPECT_EQ(m.step(g, g.index({0, 0}), Action::down), g.index({0, 1}));
  EXPECT_FALSE(m.step(g, g.index({0, 0}), Action::up));          // off the map
  EXPECT_FALSE(m.step(g, g.index({1, 0}), Action::down));        // into the wall
  EXPECT_FALSE(m.step(g, g.index({0, 0}), Action::down_right));  // not a 4-connected move
  EXPECT_EQ(m.step(g, g.index({1, 0}), Action::stay), g.index({1, 0}));
}

TEST(MotionModel, EightConnectedDoesNotCutCorners) {
  const Grid g = ring();
  const MotionModel m(MotionModel::Kind::eight_connected);
  EXPECT_EQ(m.moves().size(), 8u);
  // (0,0) -> (1,1) is the wall itself.
  EXPECT_FALSE(m.step(g, g.index({0, 0}), Action::down_right));
  // (1,0) -> (0,1) passes the corner (0,0) and the wall (1,1): cut, refused.
  EXPECT_FALSE(m.step(g, g.index({1, 0}), Action::down_left));
  const Grid open(2, 2, {0, 0, 0, 0});
  EXPECT_EQ(m.step(open, open.index({0, 0}), Action::down_right), open.index({1, 1}));
}

TEST(MotionModel, OneStepReachHoldsTheCellItself) {
  const Grid g = ring();
  const MotionModel m;
  const auto r = m.one_step_reach(g, g.index({0, 0}));
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], g.index({0, 0}));
  EXPECT_NE(std::find(r.begin(), r.end(), g.index({1, 0})), r.end());
  EXPECT_NE(std::find(r.begin(), r.end(), g.index({0, 1})), r.end());
}

TEST(MotionModel, MetricsAreManhattanAndChebyshev) {
  EXPECT_EQ(MotionModel().distance({0, 0}, {2, 3}), 5);
  EXPECT_EQ(MotionModel(MotionModel::Kind::eight_connected).distance({0, 0}, {2, 3}), 3);
  EXPECT_EQ(MotionModel().distance({4, 1}, {1, 5}), 7);
}

TEST(MotionModel, NamesParse) {
  EXPECT_EQ(MotionModel::from_name("8-connected")->kind(), MotionModel::Kind::eight_connected);
  EXPECT_FALSE(MotionModel::from_name("6-connected"));
}

TEST(Components, SeparatesWalledRegions) {
  const Grid g(5, 1, {0, 0, 1, 0, 0});
  const auto c = connected_components(g, MotionModel());
  EXPECT_EQ(c.count, 2u);
  EXPECT_TRUE(c.connected(0, 1));
  EXPECT_FALSE(c.connected(1, 3));
  EXPECT_FALSE(c.connected(2, 2));  // a blocked cell is in no component
}

// Closed cells are left out like walls, but only walls cut corners: a
// diagonal move passes between two closed cells.
TEST(Components, LeaveOutClosedCells) {
  const Grid corridor(5, 1, std::vector<std::uint8_t>(5, 0));
  const std::vector<std::uint8_t> middle{0, 0, 1, 0, 0};
  const auto c = connected_components(corridor, MotionModel(), middle);
  EXPECT_EQ(c.count, 2u);
  EXPECT_FALSE(c.connected(1, 3));
  EXPECT_FALSE(c.connected(2, 2));
  EXPECT_EQ(connected_components(corridor, MotionModel()).count, 1u);
  const Grid square(2, 2, std::vector<std::uint8_t>(4, 0));
  const std::vector<std::uint8_t> diagonal{0, 1, 1, 0};
  EXPECT_FALSE(connected_components(square, MotionModel(), diagonal).connected(0, 3));
  EXPECT_TRUE(connected_components(square, MotionModel(MotionModel::Kind::eight_connected), diagonal).connected(0, 3));
}

TEST(Bfs, DistancesGoAroundWalls) {
  const Grid g = ring();
  const auto d = bfs_distances(g, MotionModel(), g.index({1, 0}));
  EXPECT_EQ(d[g.index({1, 2})], 4);
  EXPECT_EQ(d[g.index({1, 1})], -1);
  const auto d8 = bfs_distances(g, MotionModel(MotionModel::Kind::eight_connected), g.index({0, 0}));
  EXPECT_EQ(d8[g.index({2, 2})], 4);  // no corner cutting around the centre
}

}  // namespace
}  // namespace pshield
