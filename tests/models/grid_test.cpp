#include "pshield/models/grid.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace pshield {
namespace {

Grid three_by_two() {
  return Grid(3, 2, {0, 1, 0, 0, 0, 1});
}

TEST(Grid, IndexIsRowMajorFromTopLeft) {
  const Grid g = three_by_two();
  EXPECT_EQ(g.index({0, 0}), 0u);
  EXPECT_EQ(g.index({2, 0}), 2u);
  EXPECT_EQ(g.index({0, 1}), 3u);
  EXPECT_EQ(g.index({2, 1}), 5u);
  for (Cell c = 0; c < g.cell_count(); ++c) EXPECT_EQ(g.index(g.coord(c)), c);
}

TEST(Grid, OffMapIsBlocked) {
  const Grid g = three_by_two();
  EXPECT_TRUE(g.is_free(Coord{0, 0}));
  EXPECT_FALSE(g.is_free(Coord{1, 0}));
  EXPECT_FALSE(g.is_free(Coord{-1, 0}));
  EXPECT_FALSE(g.is_free(Coord{3, 0}));
  EXPECT_FALSE(g.is_free(Coord{0, 2}));
  EXPECT_FALSE(g.is_free(Cell{6}));
  EXPECT_EQ(g.free_count(), 4u);
}

TEST(Grid, RowsUseMovingAiLetters) {
  EXPECT_EQ(three_by_two().to_rows(), (std::vector<std::string>{".@.", "..@"}));
}

TEST(Grid, RejectsEmptyAndOversizedMaps) {
  test::expect_error([] { Grid(0, 3, {}); }, errc::map_empty);
  test::expect_error([] { Grid(Grid::kMaxSide + 1, 1, {}); }, errc::map_too_large);
  test::expect_error([] { Grid(Grid::kMaxSide, Grid::kMaxSide, {}); }, errc::map_too_large);
}

TEST(Grid, RejectsCellDataOfTheWrongSize) {
  test::expect_error([] { Grid(2, 2, {0, 0, 0}); }, errc::map_height);
}

}  // namespace
}  // namespace pshield
