#include "pshield/verify/compositional.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"
#include "test_support.hpp"
#include "verify_support.hpp"

namespace pshield {
namespace {

using test::good;

TEST(Compositional, CertifiesAgentsThatMeetTheSensingCondition) {
  for (const char* name :
       {"two_agents_see_each_other.json", "coin_hazard_passage.json", "diagonal_agents_eight_connected.json"}) {
    const auto r = check_compositional(Shield(good(name)));
    EXPECT_EQ(r.verdict, Verdict::certified) << name << ": " << r.reason;
    EXPECT_GT(r.configurations, 0u);
  }
  for (const char* name : {"exp1-narrow-corridor.json", "exp2-symmetric.json", "exp3-crowded-passage.json"}) {
    const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / name, {});
    EXPECT_EQ(check_compositional(Shield(sc)).verdict, Verdict::certified) << name;
  }
}

TEST(Compositional, InconclusiveWithAWitnessWhenRangesAreTooSmall) {
  const Scenario sc = good("blind_agents_two_apart_collide.json");
  const auto r = check_compositional(Shield(sc));
  EXPECT_EQ(r.verdict, Verdict::inconclusive);
  ASSERT_EQ(r.pairs.size(), 1u);
  ASSERT_TRUE(r.pairs[0].witness);
  EXPECT_EQ(r.pairs[0].witness->kind, ViolationKind::vertex_conflict);
  EXPECT_NE(r.reason.find("meet"), std::string::npos);
}

TEST(Compositional, UnshieldedAgentsAreOutsideItsPremises) {
  const Scenario sc = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "u", "map": {"rows": ["...."]},
          "agents": [{"name": "a", "start": [0, 0], "goal": [3, 0]}, {"name": "b", "start": [3, 0], "goal": [0, 0], "shielded": false}]})",
      "u.json", ".");
  const auto r = check_compositional(Shield(sc));
  EXPECT_EQ(r.verdict, Verdict::inconclusive);
  EXPECT_NE(r.reason.find("unshielded"), std::string::npos);
}

TEST(Compositional, GroupsAgentsIntoKinds) {
  const Scenario sc = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "k", "map": {"rows": ["......"]},
          "agents": [{"name": "a", "start": [0, 0], "goal": [5, 0]}, {"name": "b", "start": [2, 0], "goal": [1, 0]},
                     {"name": "c", "start": [5, 0], "goal": [4, 0], "sensing_range": 3}]})",
      "k.json", ".");
  const auto r = check_compositional(Shield(sc));
  EXPECT_EQ(r.verdict, Verdict::certified);
  ASSERT_EQ(r.kinds.size(), 2u);
  EXPECT_EQ(r.kinds[0].agents, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(r.pairs.size(), 2u);  // (0,0) and (0,1); kind 1 has one agent
}

TEST(Compositional, ScalesToAThousandAgentsOnBerlin) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() / "pshield_comp_berlin";
  std::filesystem::create_directories(tmp);
  const Grid g = read_movingai_map(dir / "Berlin_1_256.map");
  std::ofstream(tmp / "a.scen") << write_movingai_scen(generate_scen(g, "Berlin_1_256.map", 1000, 3));
  std::ofstream(tmp / "s.json") << R"({"format": "pshield-scenario/1", "name": "b", "map": {"file": ")"
                                << (dir / "Berlin_1_256.map").string()
                                << R"("}, "agents_from": {"scen": "a.scen", "count": 1000}})";
  const Scenario sc = load_scenario(tmp / "s.json", {});
  const auto r = check_compositional(Shield(sc));
  EXPECT_EQ(r.verdict, Verdict::certified) << r.reason;
  EXPECT_EQ(r.kinds.size(), 1u);
  std::filesystem::remove_all(tmp);
}

}  // namespace
}  // namespace pshield
