// Every file under tests/data/bad is rejected with the id and location that
// tests/data/bad/manifest.tsv names for it.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "pshield/models/validate.hpp"
#include "test_support.hpp"

namespace pshield {
namespace {

struct BadCase {
  std::string file;
  std::string id;
  std::string where;
};

std::vector<BadCase> read_manifest() {
  std::vector<BadCase> out;
  std::ifstream in(std::filesystem::path(PSHIELD_TEST_DATA_DIR) / "bad" / "manifest.tsv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    BadCase c;
    std::getline(fields, c.file, '\t');
    std::getline(fields, c.id, '\t');
    std::getline(fields, c.where, '\t');
    out.push_back(c);
  }
  return out;
}

void PrintTo(const BadCase& c, std::ostream* os) {
  *os << c.file;
}

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, IsRejectedWithItsIdAndLocation) {
  const BadCase& c = GetParam();
  const auto path = std::filesystem::path(PSHIELD_TEST_DATA_DIR) / "bad" / c.file;
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const std::string text = test::expect_error([&] { (void)validate_file(path, MapSearchPath{}); }, c.id);
  EXPECT_NE(text.find(c.where), std::string::npos) << text << "\n  does not name " << c.where;
  // Messages say what was expected; they quote the file at most briefly
  // (format_long_array.json, unknown_field_long_name.json).
  EXPECT_LE(text.size(), 1024u) << text.substr(0, 300);
}

std::string case_name(const ::testing::TestParamInfo<BadCase>& info) {
  std::string n = info.param.file;
  for (char& ch : n) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return n;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(read_manifest()), case_name);

TEST(BadInputCorpus, HoldsAtLeastTwentyFiveCasesCoveringTheIssueList) {
  const auto cases = read_manifest();
  EXPECT_GE(cases.size(), 25u);
  std::set<std::string> ids;
  for (const auto& c : cases) ids.insert(c.id);
  for (const char* id : {"pshield.json.E001", "pshield.scenario.E003", "pshield.map.E002", "pshield.map.E001",
                         "pshield.scenario.E011", "pshield.scenario.E012", "pshield.scenario.E013",
                         "pshield.scenario.E015", "pshield.scenario.E016", "pshield.scenario.E017",
                         "pshield.scenario.E005", "pshield.scenario.E002", "pshield.map.E006", "pshield.map.E004"}) {
    EXPECT_TRUE(ids.count(id)) << "no bad input exercises " << id;
  }
}

}  // namespace
}  // namespace pshield
