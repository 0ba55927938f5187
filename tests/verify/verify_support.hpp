#pragma once
// Helpers shared by the verification tests.

#include <filesystem>

#include "pshield/models/scenario_io.hpp"
#include "pshield/verify/exhaustive.hpp"
#include "pshield_test_config.hpp"

namespace pshield::test {

// A scenario of tests/data/good.
inline Scenario good(const char* name) {
  return load_scenario(std::filesystem::path(PSHIELD_TEST_DATA_DIR) / "good" / name, MapSearchPath{});
}

inline ExhaustiveOptions opts(Initial initial = Initial::given, unsigned threads = 1,
                              std::uint64_t max_states = std::uint64_t{1} << 32) {
  ExhaustiveOptions o;
  o.initial = initial;
  o.threads = threads;
  o.max_states = max_states;
  return o;
}

}  // namespace pshield::test
