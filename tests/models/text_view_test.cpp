#include "pshield/models/text_view.hpp"

#include <gtest/gtest.h>

#include "pshield/models/scenario_io.hpp"

namespace pshield {
namespace {

const Scenario& corridor() {
  static const Scenario s = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "corridor", "map": {"rows": ["#######", "#.....#", "#######"]},
          "agents": [{"name": "a", "start": [1, 1], "goal": [5, 1]},
                     {"name": "b", "start": [4, 1], "coins": "blue", "sensing_range": 1, "shielded": false}],
          "coins": [{"at": [2, 1], "color": "blue"}]})",
      "corridor.json", ".");
  return s;
}

TEST(TextView, PlainDrawingIsExact) {
  EXPECT_EQ(render_text(corridor()),
            "corridor: 7 x 3, 2 agents, 1 coin\n"
            "#######\n"
            "#A3.Ba#\n"
            "#######\n"
            "  A a  [1, 1] -> [5, 1] (goal a), range 2, 4-connected\n"
            "  B b  [4, 1] collects blue coins (3), range 1, 4-connected, UNSHIELDED\n");
}

TEST(TextView, ColourUsesAnsiAndPlainDoesNot) {
  const std::string colour = render_text(corridor(), {.colour = true});
  EXPECT_NE(colour.find("\x1b["), std::string::npos);
  EXPECT_EQ(render_text(corridor()).find('\x1b'), std::string::npos);
}

TEST(TextView, LegendIsCapped) {
  const std::string text = render_text(corridor(), {.colour = false, .max_legend_agents = 1});
  EXPECT_NE(text.find("... and 1 more agents"), std::string::npos);
  EXPECT_EQ(text.find("  B b"), std::string::npos);
}

}  // namespace
}  // namespace pshield
