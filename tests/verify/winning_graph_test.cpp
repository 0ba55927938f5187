// The explicit winning-region graph of synth/ and the exhaustive checker of
// verify/ are two computations of the same W_t: they must agree.

#include <gtest/gtest.h>

#include "pshield/models/scenario_io.hpp"
#include "pshield/synth/winning.hpp"
#include "pshield/verify/exhaustive.hpp"
#include "test_support.hpp"
#include "verify_support.hpp"

namespace pshield {
namespace {

using test::good;

TEST(WinningGraph, AgreesWithTheExhaustiveChecker) {
  for (const char* name : {"two_agents_see_each_other.json", "coin_hazard_passage.json",
                           "diagonal_agents_eight_connected.json", "blind_agent_walks_into_staying_neighbour.json"}) {
    const Shield shield(good(name));
    for (Initial init : {Initial::given, Initial::all}) {
      SCOPED_TRACE(std::string(name) + " " + std::string(to_string(init)));
      const JointGraph g = build_joint_graph(shield, init);
      ExhaustiveOptions o;
      o.initial = init;
      const auto r = check_exhaustive(shield, o);
      const bool graph_safe = std::all_of(g.edges.begin(), g.edges.end(), [](const JointEdge& e) { return e.safe; });
      EXPECT_EQ(graph_safe, r.verdict == Verdict::certified);
      if (r.verdict != Verdict::certified) continue;
      EXPECT_EQ(g.states.size(), r.states);
      EXPECT_EQ(g.edges.size(), r.transitions);
      EXPECT_EQ(g.level_sizes, r.level_sizes);
    }
  }
}

TEST(WinningGraph, ExportsGraphMlAndDot) {
  const Shield shield(good("blind_agents_two_apart_collide.json"));
  const JointGraph g = build_joint_graph(shield, Initial::given);
  ASSERT_GE(g.states.size(), 3u);  // the start and the two single moves; the collision attempt leads back
  const std::string ml = joint_graph_graphml(shield.scenario(), g);
  EXPECT_NE(ml.find("<graphml"), std::string::npos);
  EXPECT_NE(ml.find("a[1, 1] b[3, 1]"), std::string::npos);
  EXPECT_NE(ml.find("right,left"), std::string::npos);
  const std::string dot = joint_graph_dot(shield.scenario(), g);
  EXPECT_EQ(dot.rfind("digraph", 0), 0u);
  EXPECT_NE(dot.find("color=red"), std::string::npos);  // the unsafe transition is marked
}

TEST(WinningGraph, RefusesLargeInstances) {
  const Shield shield(load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp2-symmetric.json", {}));
  test::expect_error([&] { (void)build_joint_graph(shield, Initial::given, 1000); }, errc::verify_budget);
}

}  // namespace
}  // namespace pshield

namespace pshield {
namespace {

TEST(WinningGraph, UnshieldedAttemptsIntoWallsAreUnsafeEdges) {
  const Scenario sc = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "u", "map": {"rows": ["#..#"]},
          "agents": [{"name": "a", "start": [1, 0], "goal": [2, 0], "shielded": false}]})",
      "u.json", ".");
  const JointGraph g = build_joint_graph(Shield(sc), Initial::given);
  // From [1,0]: stay and right are safe; left into the wall, up and down off
  // the map are unsafe attempts. From [2,0] the agent is done: stay.
  ASSERT_EQ(g.edges.size(), 6u);
  EXPECT_EQ(std::count_if(g.edges.begin(), g.edges.end(), [](const JointEdge& e) { return !e.safe; }), 3);
  ExhaustiveOptions o;
  EXPECT_EQ(check_exhaustive(Shield(sc), o).verdict, Verdict::violated);
}

}  // namespace
}  // namespace pshield
