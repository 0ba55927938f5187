// PSHIELD_ASSERT: internal invariants are not bad input. A broken one throws
// InternalError naming the source line, never a pshield::Error with an id
// of bad input.
#include "pshield/models/assert.hpp"

#include <gtest/gtest.h>

#include <string>

#include "pshield/models/error.hpp"

namespace pshield {
namespace {

int checked_half(int n) {
  PSHIELD_ASSERT(n % 2 == 0, "n must be even, got " + std::to_string(n));
  return n / 2;
}

TEST(Assert, AHeldInvariantCostsNothingVisible) {
  EXPECT_EQ(checked_half(8), 4);
}

TEST(Assert, ABrokenInvariantNamesTheSourceLineAndTheCondition) {
  try {
    (void)checked_half(7);
    FAIL() << "no exception";
  } catch (const Error&) {
    FAIL() << "an internal invariant was reported as bad input";
  } catch (const InternalError& e) {
    const std::string what = e.what();
    // The source file from its folder on, not the build machine's absolute path.
    EXPECT_NE(what.find("assertion failed at models/assert_test.cpp:"), std::string::npos) << what;
    EXPECT_NE(what.find("n must be even, got 7"), std::string::npos) << what;
    EXPECT_NE(what.find("(n % 2 == 0)"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace pshield
