// The one formatter of human-facing numbers (cli/format.hpp).
#include "format.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

namespace pshield::cli {
namespace {

TEST(Format, GroupedIntegers) {
  EXPECT_EQ(grouped(std::uint64_t{0}), "0");
  EXPECT_EQ(grouped(std::uint64_t{999}), "999");
  EXPECT_EQ(grouped(std::uint64_t{1000}), "1,000");
  EXPECT_EQ(grouped(std::uint64_t{1712459709}), "1,712,459,709");
  EXPECT_EQ(grouped(-1234567), "-1,234,567");
  EXPECT_EQ(grouped(std::numeric_limits<std::int64_t>::min()), "-9,223,372,036,854,775,808");
}

TEST(Format, CountsAreIntegersWithSingularAndPlural) {
  EXPECT_EQ(count(1, "episode"), "1 episode");
  EXPECT_EQ(count(0, "collision"), "0 collisions");
  EXPECT_EQ(count(1, "state"), "1 state");
  EXPECT_EQ(count(10556001, "state"), "10,556,001 states");
  EXPECT_EQ(count(2, "activation"), "2 activations");
  EXPECT_EQ(count(1, "policy", "policies"), "1 policy");
  EXPECT_EQ(count(3, "policy", "policies"), "3 policies");
  EXPECT_EQ(noun(1, "agent"), "agent");
  EXPECT_EQ(noun(2, "agent"), "agents");
}

TEST(Format, NumbersToSignificantDigitsWithoutNoise) {
  EXPECT_EQ(number(40.6), "40.6");
  EXPECT_EQ(number(40.600000), "40.6");
  EXPECT_EQ(number(16.0), "16");
  EXPECT_EQ(number(0.0), "0");
  EXPECT_EQ(number(-0.0), "0");
  EXPECT_EQ(number(1.0), "1");
  EXPECT_EQ(number(0.95), "0.95");
  EXPECT_EQ(number(0.0038172910000000004), "0.00382");
  EXPECT_EQ(number(-1047.6), "-1,048");
  EXPECT_EQ(number(-1047.6, 5), "-1,047.6");
  EXPECT_EQ(number(1234567.8), "1,234,568");
  EXPECT_EQ(number(0.0000401), "0.0000401");
  EXPECT_EQ(number(2.0 / 3), "0.667");
  EXPECT_EQ(number(-0.0001), "-0.0001");
}

TEST(Format, NonFiniteValuesSayWhatTheyMean) {
  EXPECT_EQ(number(std::numeric_limits<double>::infinity()), "unbounded");
  EXPECT_EQ(number(-std::numeric_limits<double>::infinity()), "-unbounded");
  EXPECT_EQ(number(std::numeric_limits<double>::quiet_NaN()), "n/a");
  EXPECT_EQ(duration(std::numeric_limits<double>::infinity()), "unbounded");
  EXPECT_EQ(fixed(std::numeric_limits<double>::quiet_NaN()), "n/a");
}

TEST(Format, FixedDecimalsGrouped) {
  EXPECT_EQ(fixed(-1047.6), "-1,047.6");
  EXPECT_EQ(fixed(1234567.891, 2), "1,234,567.89");
  EXPECT_EQ(fixed(-0.04), "0.0");  // no "-0.0"
  EXPECT_EQ(fixed(5, 0), "5");
}

TEST(Format, DurationsInTheUnitThatFits) {
  EXPECT_EQ(duration(0), "0 s");
  EXPECT_EQ(duration(4.0059e-05), "40.1 us");
  EXPECT_EQ(duration(8.12e-7), "812 ns");
  EXPECT_EQ(duration(0.0038172910000000004), "3.82 ms");
  EXPECT_EQ(duration(4.5612), "4.56 s");
  EXPECT_EQ(duration(123.4), "123 s");
  EXPECT_EQ(duration(1503), "25 min 3 s");
  EXPECT_EQ(duration(7500), "2 h 05 min");
  EXPECT_EQ(duration(-0.5), "-500 ms");
}

TEST(Format, BytesInBinaryUnits) {
  EXPECT_EQ(bytes(0), "0 bytes");
  EXPECT_EQ(bytes(1), "1 byte");
  EXPECT_EQ(bytes(512), "512 bytes");
  EXPECT_EQ(bytes(1536), "1.5 KiB");
  EXPECT_EQ(bytes(12 * 1024 * 1024 + 300 * 1024), "12.3 MiB");
  EXPECT_EQ(bytes(std::uint64_t{1342177280}), "1.25 GiB");
}

TEST(Format, Percentages) {
  EXPECT_EQ(percent(0.95), "95%");
  EXPECT_EQ(percent(1.0), "100%");
  EXPECT_EQ(percent(1.0 / 3), "33.3%");
  EXPECT_EQ(percent(0), "0%");
}

TEST(Format, TidyDropsArithmeticNoiseOnly) {
  EXPECT_EQ(tidy(0.0038172910000000004), 0.003817291);
  EXPECT_EQ(tidy(0.1 + 0.2), 0.3);
  EXPECT_EQ(tidy(3.0), 3.0);
  EXPECT_EQ(tidy(1.0 / 3), 0.333333333333333);
  nlohmann::ordered_json j = {{"t", 0.0038172910000000004}, {"n", 7}, {"list", {0.1 + 0.2, "x", nullptr}}};
  tidy_numbers(j);
  EXPECT_EQ(j.dump(), R"({"t":0.003817291,"n":7,"list":[0.3,"x",null]})");
}

}  // namespace
}  // namespace pshield::cli
