// Property: load(save(s)) == s for random valid scenarios, and saving is
// stable (save(load(save(s))) is byte for byte save(s)).

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>

#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"
#include "random_scenario.hpp"

namespace pshield {
namespace {

RC_GTEST_PROP(ScenarioRoundTrip, LoadOfSaveIsTheSameScenario, ()) {
  const Scenario s = test::random_scenario();
  const std::string saved = save_scenario_text(s);
  const Scenario back = parse_scenario(saved, "saved.json", ".");
  RC_ASSERT(back == s);
  RC_ASSERT(save_scenario_text(back) == saved);
  RC_ASSERT(canonical_scenario_text(back) == canonical_scenario_text(s));
}

RC_GTEST_PROP(ScenarioRoundTrip, MovingAiMapRoundTrips, ()) {
  const Scenario s = test::random_scenario();
  RC_ASSERT(parse_movingai_map(write_movingai_map(s.grid()), "w.map") == s.grid());
}

}  // namespace
}  // namespace pshield
