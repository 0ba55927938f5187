#include "pshield/models/scenario_io.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "pshield/models/movingai.hpp"
#include "test_support.hpp"

namespace pshield {
namespace {

const std::filesystem::path kExamples = PSHIELD_EXAMPLES_DIR;

constexpr std::string_view kCorridor = R"({
  "format": "pshield-scenario/1",
  "name": "narrow-corridor",
  "map": {"rows": ["#######", "#.....#", "#######"]},
  "agents": [
    {"name": "a", "start": [1, 1], "goal": [5, 1], "sensing_range": 3},
    {"name": "b", "start": [5, 1], "coins": "red", "motion": "4-connected"}
  ],
  "coins": [{"at": [3, 1], "color": "red"}],
  "rewards": {"goal": 100, "step": -1},
  "episode": {"max_steps": 200, "on_done": "stay"},
  "shield": {"k_stat": 7, "k_dyna": 2}
})";

TEST(ScenarioIo, LoadsTheFormatExampleWithDefaults) {
  const Scenario s = parse_scenario(kCorridor, "corridor.json", ".");
  EXPECT_EQ(s.name(), "narrow-corridor");
  EXPECT_EQ(s.grid().width(), 7);
  EXPECT_EQ(s.grid().height(), 3);
  ASSERT_EQ(s.agents().size(), 2u);
  const AgentSpec& a = s.agents()[0];
  EXPECT_EQ(s.grid().coord(a.start), (Coord{1, 1}));
  EXPECT_EQ(std::get<GoalTask>(a.task).goal, s.grid().index({5, 1}));
  EXPECT_EQ(a.sensing_range, 3);
  const AgentSpec& b = s.agents()[1];
  EXPECT_EQ(std::get<CoinTask>(b.task).colour, "red");
  EXPECT_EQ(b.sensing_range, AgentSpec::kDefaultSensingRange);
  EXPECT_TRUE(b.shielded);
  EXPECT_EQ(b.motion, MotionModel());
  // Fields left out take the documented defaults.
  EXPECT_EQ(s.rewards().collision, -10);
  EXPECT_EQ(s.rewards().obstacle, -100);
  EXPECT_EQ(s.rewards().wrong_coin, -100);
  EXPECT_EQ(s.rewards().coin, 100);
  EXPECT_EQ(s.coin_at(s.grid().index({3, 1})), 0u);
  EXPECT_FALSE(s.coin_at(s.grid().index({2, 1})));
}

TEST(ScenarioIo, MinimalScenarioTakesEveryDefault) {
  const Scenario s = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "m", "map": {"rows": ["..."]},
          "agents": [{"name": "a", "start": [0, 0], "goal": [2, 0]}]})",
      "m.json", ".");
  EXPECT_EQ(s.rewards(), Rewards{});
  EXPECT_EQ(s.episode().max_steps, 200);
  EXPECT_EQ(s.episode().on_done, OnDone::stay);
  EXPECT_EQ(s.horizons().stat, 7);
  EXPECT_EQ(s.horizons().dyna, 2);
}

TEST(ScenarioIo, SharedGoalsAreFineWhenFinishedAgentsVanish) {
  const std::string text = R"({"format": "pshield-scenario/1", "name": "m", "map": {"rows": ["...."]},
      "agents": [{"name": "a", "start": [0, 0], "goal": [2, 0]}, {"name": "b", "start": [3, 0], "goal": [2, 0]}],
      "episode": {"on_done": ")";
  EXPECT_NO_THROW((void)parse_scenario(text + "vanish\"}}", "v.json", "."));
  test::expect_error([&] { (void)parse_scenario(text + "stay\"}}", "v.json", "."); }, errc::shared_goal);
}

TEST(ScenarioIo, SaveThenLoadIsTheSameScenario) {
  const Scenario s = parse_scenario(kCorridor, "corridor.json", ".");
  const Scenario back = parse_scenario(save_scenario_text(s), "saved.json", ".");
  EXPECT_EQ(back, s);
  EXPECT_EQ(canonical_scenario_text(back), canonical_scenario_text(s));
}

TEST(ScenarioIo, CanonicalTextIgnoresLayoutAndDefaults) {
  const Scenario a = parse_scenario(kCorridor, "a.json", ".");
  // The same scenario with explicit defaults and keys in another order.
  const std::string b_text = R"({"shield": {"k_dyna": 2, "k_stat": 7}, "name": "narrow-corridor",
    "format": "pshield-scenario/1", "map": {"rows": ["#######", "#.....#", "#######"]},
    "coins": [{"color": "red", "at": [3, 1]}],
    "agents": [{"start": [1, 1], "name": "a", "goal": [5, 1], "sensing_range": 3, "shielded": true},
               {"name": "b", "start": [5, 1], "coins": "red", "sensing_range": 2}],
    "rewards": {"goal": 100.0, "coin": 100, "collision": -10}})";
  const Scenario b = parse_scenario(b_text, "b.json", ".");
  EXPECT_EQ(a, b);
  EXPECT_EQ(canonical_scenario_text(a), canonical_scenario_text(b));
  // And a real difference shows.
  const Scenario c = parse_scenario(
      std::string(kCorridor).replace(std::string(kCorridor).find("\"step\": -1"), 10, "\"step\": -2"), "c.json", ".");
  EXPECT_NE(a, c);
  EXPECT_NE(canonical_scenario_text(a), canonical_scenario_text(c));
}

TEST(ScenarioIo, ParkedOptionReadsWritesAndCounts) {
  const std::string base = R"({"format": "pshield-scenario/1", "name": "p", "map": {"rows": ["..."]},
    "agents": [{"name": "a", "start": [0, 0], "goal": [2, 0]}])";
  const Scenario dflt = parse_scenario(base + "}", "d.json", ".");
  EXPECT_EQ(dflt.shield().parked, Parked::static_);
  const Scenario stat = parse_scenario(base + R"(, "shield": {"parked": "static"}})", "s.json", ".");
  const Scenario mob = parse_scenario(base + R"(, "shield": {"parked": "mobile"}})", "m.json", ".");
  EXPECT_EQ(stat, dflt);
  EXPECT_EQ(canonical_scenario_text(stat), canonical_scenario_text(dflt));
  EXPECT_EQ(mob.shield().parked, Parked::mobile);
  EXPECT_NE(mob, stat);
  EXPECT_NE(canonical_scenario_text(mob), canonical_scenario_text(stat));
  EXPECT_NE(canonical_scenario_text(mob).find(R"("parked":"mobile")"), std::string::npos);
  EXPECT_EQ(parse_scenario(save_scenario_text(mob), "again.json", "."), mob);
  EXPECT_EQ(stat.with_shield(ShieldSpec{Parked::mobile}), mob);
  try {
    (void)parse_scenario(base + R"(, "shield": {"parked": "frozen"}})", "f.json", ".");
    FAIL() << "an unknown parked value must be an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 R"(pshield.scenario.E010: f.json: /shield/parked: "frozen" is not one of "static", "mobile")");
  }
}

TEST(ScenarioIo, ShippedExamplesLoad) {
  for (const char* name : {"exp1-narrow-corridor.json", "exp2-symmetric.json", "exp3-crowded-passage.json"}) {
    SCOPED_TRACE(name);
    const Scenario s = load_scenario(kExamples / name, MapSearchPath{});
    EXPECT_GE(s.agents().size(), 2u);
    EXPECT_EQ(parse_scenario(save_scenario_text(s), "again.json", "."), s);
  }
}

TEST(ScenarioIo, PaperExperimentsMatchTheirDescriptions) {
  const Scenario e1 = load_scenario(kExamples / "exp1-narrow-corridor.json", MapSearchPath{});
  EXPECT_EQ(e1.agents().size(), 2u);
  const Scenario e2 = load_scenario(kExamples / "exp2-symmetric.json", MapSearchPath{});
  ASSERT_EQ(e2.agents().size(), 4u);
  // Mirror symmetry: the map and the agents map onto themselves under x -> W-1-x.
  const Grid& g = e2.grid();
  for (std::int64_t y = 0; y < g.height(); ++y) {
    for (std::int64_t x = 0; x < g.width(); ++x) {
      EXPECT_EQ(g.is_free(Coord{x, y}), g.is_free(Coord{g.width() - 1 - x, y}));
      EXPECT_EQ(g.is_free(Coord{x, y}), g.is_free(Coord{y, x}));
    }
  }
  const Scenario e3 = load_scenario(kExamples / "exp3-crowded-passage.json", MapSearchPath{});
  EXPECT_GE(e3.agents().size(), 3u);
  for (const auto& a : e3.agents()) EXPECT_TRUE(std::holds_alternative<CoinTask>(a.task));
  std::set<std::string> colours;
  for (const auto& c : e3.coins()) colours.insert(c.colour);
  EXPECT_GE(colours.size(), 3u);
}

TEST(ScenarioIo, MovingAiExamplesLoadFromTheSearchPath) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  const MapSearchPath search({dir});
  const Scenario room = load_scenario(kExamples / "movingai" / "room-32-32-4-8.json", search);
  EXPECT_EQ(room.agents().size(), 8u);
  const Scenario berlin = load_scenario(kExamples / "movingai" / "berlin-200.json", search);
  EXPECT_EQ(berlin.agents().size(), 200u);
  EXPECT_EQ(berlin.grid().width(), 256);
  const Scenario random = load_scenario(kExamples / "movingai" / "random-32-32-10-20.json", search);
  EXPECT_EQ(random.agents()[0].sensing_range, 3);
  // agents_from keeps the .scen order: agent 0 is the first line.
  const auto entries = read_movingai_scen(dir / "random-32-32-10-random-1.scen");
  EXPECT_EQ(random.grid().coord(random.agents()[0].start), entries[0].start);
  // Saved as loaded, the map stays a file reference.
  EXPECT_NE(save_scenario_text(room).find("\"file\": \"room-32-32-4.map\""), std::string::npos);
}

TEST(ScenarioIo, MapSearchPathOrder) {
  const auto tmp = std::filesystem::temp_directory_path() / "pshield_search_test";
  std::filesystem::create_directories(tmp / "first");
  std::filesystem::create_directories(tmp / "second");
  std::ofstream(tmp / "second" / "only.map") << "height 1\nwidth 1\nmap\n.\n";
  const MapSearchPath search({tmp / "first", tmp / "second"});
  EXPECT_EQ(search.resolve("only.map", tmp, "s.json", "/map/file"), tmp / "second" / "only.map");
  std::ofstream(tmp / "only.map") << "height 1\nwidth 1\nmap\n.\n";
  // The scenario's own folder comes first.
  EXPECT_EQ(search.resolve("only.map", tmp, "s.json", "/map/file"), tmp / "only.map");
  const std::string err =
      test::expect_error([&] { (void)search.resolve("none.map", tmp, "s.json", "/map/file"); }, errc::map_not_found);
  EXPECT_NE(err.find((tmp / "second" / "none.map").string()), std::string::npos);
  std::filesystem::remove_all(tmp);
}

TEST(ErrorCatalogue, IdsAreUniqueAndDocumented) {
  std::ifstream doc(std::filesystem::path(PSHIELD_SOURCE_DIR) / "docs" / "errors.md");
  ASSERT_TRUE(doc) << "docs/errors.md is missing";
  const std::string text((std::istreambuf_iterator<char>(doc)), std::istreambuf_iterator<char>());
  std::set<std::string_view> ids;
  for (const auto& e : error_catalogue()) {
    EXPECT_TRUE(ids.insert(e.id).second) << e.id << " appears twice";
    EXPECT_NE(text.find("`" + std::string(e.id) + "`"), std::string::npos) << e.id << " is not in docs/errors.md";
  }
}

TEST(Error, TextNamesIdFileAndPointer) {
  const Error e(errc::blocked_cell, {"corridor.json", "/agents/1/start", 0, 0}, "[4, 2] is a blocked cell");
  EXPECT_STREQ(e.what(), "pshield.scenario.E012: corridor.json: /agents/1/start: [4, 2] is a blocked cell");
  const Error f(errc::map_ragged, {"x.map", {}, 7, 3}, "row 2 is short");
  EXPECT_STREQ(f.what(), "pshield.map.E002: x.map:7:3: row 2 is short");
}

}  // namespace
}  // namespace pshield
