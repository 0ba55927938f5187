#include "pshield/models/movingai.hpp"

#include <gtest/gtest.h>

#include <set>

#include "pshield/models/motion.hpp"
#include "test_support.hpp"

namespace pshield {
namespace {

TEST(MovingAiMap, ParsesTheStandardForm) {
  const Grid g = parse_movingai_map("type octile\nheight 2\nwidth 3\nmap\n.@T\nGS.\n", "t.map");
  EXPECT_EQ(g.width(), 3);
  EXPECT_EQ(g.height(), 2);
  EXPECT_TRUE(g.is_free(Coord{0, 0}));
  EXPECT_FALSE(g.is_free(Coord{1, 0}));
  EXPECT_FALSE(g.is_free(Coord{2, 0}));
  EXPECT_TRUE(g.is_free(Coord{0, 1}));  // G
  EXPECT_TRUE(g.is_free(Coord{1, 1}));  // S
}

TEST(MovingAiMap, LenientWhereRealFilesAre) {
  // No type line, width before height, CRLF, trailing blank lines.
  const Grid g = parse_movingai_map("width 2\r\nheight 2\r\nmap\r\n..\r\n.@\r\n\r\n\r\n", "t.map");
  EXPECT_EQ(g.free_count(), 3u);
  // Letters outside the legend are blocked, as docs/semantics.md says.
  EXPECT_FALSE(parse_movingai_map("height 1\nwidth 2\nmap\n.x\n", "t.map").is_free(Coord{1, 0}));
}

TEST(MovingAiMap, StrictWhereItMatters) {
  test::expect_error([] { (void)parse_movingai_map("height 2\nwidth 2\nmap\n..\n.\n", "t.map"); }, errc::map_ragged);
  test::expect_error([] { (void)parse_movingai_map("height 3\nwidth 2\nmap\n..\n..\n", "t.map"); }, errc::map_height);
  test::expect_error([] { (void)parse_movingai_map("height 1\nwidth 2\nmap\n..\n..\n", "t.map"); }, errc::map_height);
  test::expect_error([] { (void)parse_movingai_map("height 1\nmap\n..\n", "t.map"); }, errc::map_header);
  test::expect_error([] { (void)parse_movingai_map("height 1\nwidth 2\n..\n", "t.map"); }, errc::map_header);
  test::expect_error([] { (void)parse_movingai_map("height -1\nwidth 2\nmap\n", "t.map"); }, errc::map_header);
}

TEST(MovingAiMap, HugeDeclaredMapFailsBeforeAllocating) {
  // 10^5 x 10^5 would be 10 GB of cells; the header alone is rejected.
  const std::string err = test::expect_error(
      [] { (void)parse_movingai_map("type octile\nheight 100000\nwidth 100000\nmap\n...\n", "huge.map"); },
      errc::map_too_large);
  EXPECT_NE(err.find("huge.map:1"), std::string::npos);
  // Within the limits but absent: the row count is checked before the grid exists.
  test::expect_error([] { (void)parse_movingai_map("height 8000\nwidth 8000\nmap\n..\n", "big.map"); },
                     errc::map_height);
}

TEST(MovingAiMap, WriteThenReadGivesTheSameGrid) {
  const Grid g(4, 3, {0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0});
  EXPECT_EQ(parse_movingai_map(write_movingai_map(g), "w.map"), g);
}

TEST(MovingAiMap, EveryBenchmarkMapLoads) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  int maps = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".map") continue;
    SCOPED_TRACE(entry.path().string());
    const Grid g = read_movingai_map(entry.path());
    EXPECT_GT(g.free_count(), 0u);
    ++maps;
  }
  EXPECT_GE(maps, 20);
  const Grid berlin = read_movingai_map(dir / "Berlin_1_256.map");
  EXPECT_EQ(berlin.width(), 256);
  EXPECT_EQ(berlin.height(), 256);
}

TEST(MovingAiScen, EveryShippedScenMatchesItsMap) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  int scens = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".scen") continue;
    SCOPED_TRACE(entry.path().string());
    const auto entries = read_movingai_scen(entry.path());
    ASSERT_FALSE(entries.empty());
    const Grid g = read_movingai_map(dir / entries.front().map);
    check_scen_against(entries, entries.size(), g, entry.path().filename().string());
    ++scens;
  }
  EXPECT_GE(scens, 4);
}

TEST(MovingAiScen, ParsesWithAndWithoutVersion) {
  const auto a = parse_movingai_scen("version 1\n0\tm.map\t4\t2\t0\t0\t3\t1\t4\n", "a.scen");
  const auto b = parse_movingai_scen("0 m.map 4 2 0 0 3 1 4.5\n", "b.scen");
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(a[0].line, 2);
  EXPECT_EQ(a[0].goal, (Coord{3, 1}));
  EXPECT_EQ(b[0].line, 1);
  EXPECT_DOUBLE_EQ(b[0].optimal_length, 4.5);
  test::expect_error([] { (void)parse_movingai_scen("0 m.map 4 2 0 0 3 1\n", "c.scen"); }, errc::scen_syntax);
}

TEST(MovingAiScen, RealScenMatchesItsMap) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  const auto entries = read_movingai_scen(dir / "random-32-32-10-random-1.scen");
  const Grid g = read_movingai_map(dir / "random-32-32-10.map");
  EXPECT_GT(entries.size(), 100u);
  check_scen_against(entries, entries.size(), g, "random-32-32-10-random-1.scen");
  // The scen's optimal lengths are octile; 4-connected BFS is never shorter.
  const auto d = bfs_distances(g, MotionModel(), g.index(entries[0].start));
  EXPECT_GE(d[g.index(entries[0].goal)] + 1e-9, entries[0].optimal_length);
}

TEST(GenerateScen, DistinctStartsAndGoalsDeterministicInTheSeed) {
  const Grid g(6, 6, std::vector<std::uint8_t>(36, 0));
  const auto a = generate_scen(g, "open.map", 12, 42);
  const auto b = generate_scen(g, "open.map", 12, 42);
  const auto c = generate_scen(g, "open.map", 12, 43);
  EXPECT_EQ(write_movingai_scen(a), write_movingai_scen(b));
  EXPECT_NE(write_movingai_scen(a), write_movingai_scen(c));
  std::set<Coord> starts;
  std::set<Coord> goals;
  for (const auto& e : a) {
    starts.insert(e.start);
    goals.insert(e.goal);
    EXPECT_NE(e.start, e.goal);
    EXPECT_EQ(e.optimal_length, MotionModel().distance(e.start, e.goal));  // open map: Manhattan
  }
  EXPECT_EQ(starts.size(), 12u);
  EXPECT_EQ(goals.size(), 12u);
  const auto reread = parse_movingai_scen(write_movingai_scen(a), "r.scen");
  ASSERT_EQ(reread.size(), a.size());
  EXPECT_EQ(reread[3].start, a[3].start);
  test::expect_error([&] { (void)generate_scen(g, "open.map", 37, 1); }, errc::out_of_range);
}

TEST(GenerateScen, StaysInTheLargestComponent) {
  // A 2-cell pocket on the left, a 5-cell room on the right.
  const Grid g(8, 1, {0, 0, 1, 0, 0, 0, 0, 0});
  const auto comp = connected_components(g, MotionModel());
  for (const auto& e : generate_scen(g, "p.map", 5, 9)) {
    EXPECT_TRUE(comp.connected(g.index(e.start), g.index({3, 0})));
    EXPECT_TRUE(comp.connected(g.index(e.goal), g.index({3, 0})));
  }
}

// --well-formed: the goals leave the map connected (is_well_formed), on a
// maze with two-wide corridors where random goals do not; the same seed
// draws the same file, and the starts are those drawn without the flag.
TEST(GenerateScen, WellFormedGoalsNeverCutTheMap) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  const Grid g = read_movingai_map(dir / "maze-32-32-2.map");
  int plain_cut = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const auto wf = generate_scen(g, "maze-32-32-2.map", 60, seed, true);
    const auto plain = generate_scen(g, "maze-32-32-2.map", 60, seed);
    ASSERT_EQ(wf.size(), 60u);
    EXPECT_TRUE(is_well_formed(g, wf)) << "seed " << seed;
    plain_cut += is_well_formed(g, plain) ? 0 : 1;
    EXPECT_EQ(write_movingai_scen(wf), write_movingai_scen(generate_scen(g, "maze-32-32-2.map", 60, seed, true)));
    std::set<Coord> goals;
    for (std::size_t i = 0; i < wf.size(); ++i) {
      EXPECT_EQ(wf[i].start, plain[i].start);
      EXPECT_NE(wf[i].start, wf[i].goal);
      goals.insert(wf[i].goal);
    }
    EXPECT_EQ(goals.size(), 60u);
  }
  // The negative control: random goals do cut this maze (the check can fail).
  EXPECT_GT(plain_cut, 0);
}

// is_well_formed on hand-made instances: a goal in a one-wide corridor cuts
// it; at a dead end it does not; a goal whose every neighbour is a goal has
// none in the region.
TEST(GenerateScen, IsWellFormedOnHandMadeInstances) {
  const Grid corridor(5, 1, std::vector<std::uint8_t>(5, 0));
  auto entry = [](Coord start, Coord goal) {
    ScenEntry e;
    e.start = start;
    e.goal = goal;
    return e;
  };
  EXPECT_FALSE(is_well_formed(corridor, {entry({0, 0}, {2, 0})}));
  EXPECT_TRUE(is_well_formed(corridor, {entry({0, 0}, {4, 0}), entry({1, 0}, {0, 0})}));
  EXPECT_FALSE(is_well_formed(corridor, {entry({2, 0}, {0, 0}), entry({3, 0}, {1, 0}), entry({4, 0}, {3, 0})}));
  const Grid open(3, 3, std::vector<std::uint8_t>(9, 0));
  EXPECT_TRUE(is_well_formed(open, {entry({0, 0}, {1, 1})}));
  // The centre's four neighbours are goals: it keeps no neighbour in the region.
  EXPECT_FALSE(is_well_formed(open, {entry({0, 0}, {1, 1}), entry({0, 2}, {1, 0}), entry({2, 0}, {0, 1}),
                                     entry({2, 2}, {2, 1}), entry({2, 1}, {1, 2})}));
  // Too many well-formed goals for a corridor: a clear error.
  test::expect_error([&] { (void)generate_scen(corridor, "c.map", 3, 1, true); }, errc::out_of_range);
}

}  // namespace
}  // namespace pshield
