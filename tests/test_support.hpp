#pragma once
// Helpers shared by the test files.

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

#include "pshield/models/error.hpp"
#include "pshield/models/map_search.hpp"
#include "pshield_test_config.hpp"

namespace pshield::test {

// The folder of the MovingAI maps, found as users find them: the first folder
// of PSHIELD_MAP_PATH that holds them. CTest points PSHIELD_MAP_PATH at the
// repository's data/movingai (PSHIELD_TEST_MAP_PATH).
inline std::optional<std::filesystem::path> movingai_dir() {
  for (const auto& d : MapSearchPath::from_environment().dirs()) {
    if (std::filesystem::exists(d / "empty-8-8.map")) return d;
  }
  return std::nullopt;
}

// The maps ship with the repository, so a test that cannot find them fails.
#define PSHIELD_REQUIRE_MOVINGAI(dir_var)                                                                \
  const auto dir_var##_opt = ::pshield::test::movingai_dir();                                            \
  ASSERT_TRUE(dir_var##_opt.has_value()) << "MovingAI maps not found on PSHIELD_MAP_PATH (expected the " \
                                            "repository's data/movingai)";                               \
  const std::filesystem::path dir_var = *dir_var##_opt

// Runs f, expecting a pshield::Error with this id; returns its text.
template <typename F>
std::string expect_error(F&& f, std::string_view id) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.id(), id) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected error " << id << ", nothing was thrown";
  return {};
}

}  // namespace pshield::test
