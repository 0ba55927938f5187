// The one input reader: regular files only, bounded reads, no blocking on a
// FIFO; and the escaping of control characters in everything printed.

#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "pshield/models/error.hpp"
#include "pshield/models/input_file.hpp"
#include "pshield/models/scenario.hpp"
#include "pshield/models/scenario_io.hpp"
#include "test_support.hpp"

namespace pshield {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("pshield-input-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(ReadInputFile, ReadsARegularFileWholly) {
  const auto dir = temp_dir("regular");
  std::ofstream(dir / "a.txt", std::ios::binary) << std::string(10000, 'x') << "end";
  EXPECT_EQ(read_input_file(dir / "a.txt"), std::string(10000, 'x') + "end");
  std::ofstream(dir / "empty.txt", std::ios::binary);
  EXPECT_EQ(read_input_file(dir / "empty.txt"), "");
  std::filesystem::remove_all(dir);
}

TEST(ReadInputFile, RefusesMoreThanTheLimit) {
  const auto dir = temp_dir("limit");
  std::ofstream(dir / "a.txt", std::ios::binary) << std::string(100, 'x');
  EXPECT_EQ(read_input_file(dir / "a.txt", 100).size(), 100U);
  const std::string err = test::expect_error([&] { (void)read_input_file(dir / "a.txt", 99); }, errc::io_read);
  EXPECT_NE(err.find("a.txt"), std::string::npos) << err;
  std::filesystem::remove_all(dir);
}

TEST(ReadInputFile, RefusesWhatIsNotARegularFile) {
  const auto dir = temp_dir("special");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  // A FIFO without a writer: a reader that opened it would block for ever.
  for (const auto& p : {dir / "fifo", dir, std::filesystem::path("/dev/zero"), std::filesystem::path("/dev/null")}) {
    const std::string err = test::expect_error([&] { (void)read_input_file(p); }, errc::io_not_regular);
    EXPECT_NE(err.find(p.string()), std::string::npos) << err;
  }
  test::expect_error([&] { (void)read_input_file(dir / "none"); }, errc::io_read);
  std::filesystem::remove_all(dir);
}

TEST(EscapeControl, MakesControlCharactersVisible) {
  EXPECT_EQ(escape_control("plain text, ünïcödé 漢字"), "plain text, ünïcödé 漢字");
  EXPECT_EQ(escape_control("a\x1b[31mred\x07"), "a\\x1b[31mred\\x07");
  EXPECT_EQ(escape_control("line\nnext\ttab\r"), "line\\nnext\\ttab\\r");
  EXPECT_EQ(escape_control("del\x7f"), "del\\x7f");
  EXPECT_EQ(escape_control("csi\xc2\x9b"), "csi\\u009b");     // U+009B, the C1 CSI
  EXPECT_EQ(escape_control("bad\xff\xc3"), "bad\\xff\\xc3");  // not UTF-8
  EXPECT_EQ(escape_control("overlong\xe0\x80\xaf"), "overlong\\xe0\\x80\\xaf");
  EXPECT_FALSE(has_control("ünïcödé"));
  EXPECT_TRUE(has_control("a\x1b"));
  EXPECT_TRUE(has_control("\xc2\x85"));
}

TEST(EscapeControl, ErrorTextsAreEscaped) {
  const Error e(errc::io_read, {"evil\x1b]0;title\x07.json", {}, 0, 0}, "cannot\x1b[2J read");
  EXPECT_STREQ(e.what(), "pshield.io.E001: evil\\x1b]0;title\\x07.json: cannot\\x1b[2J read");
}

TEST(EscapeControl, NamesWithControlCharactersAreRefused) {
  const std::string agent = R"({"format": "pshield-scenario/1", "name": "s", "map": {"rows": ["..."]},
    "agents": [{"name": "a\u001b[31m", "start": [0, 0], "goal": [2, 0]}]})";
  const std::string err = test::expect_error([&] { (void)parse_scenario(agent, "s.json", "."); }, errc::name_control);
  EXPECT_NE(err.find("/agents/0/name"), std::string::npos) << err;
  EXPECT_EQ(err.find('\x1b'), std::string::npos) << "the raw ESC reached the message";
  const std::string scenario = R"({"format": "pshield-scenario/1", "name": "s\u0007", "map": {"rows": ["..."]},
    "agents": [{"name": "a", "start": [0, 0], "goal": [2, 0]}]})";
  test::expect_error([&] { (void)parse_scenario(scenario, "s.json", "."); }, errc::name_control);
  const std::string c1 = R"({"format": "pshield-scenario/1", "name": "s", "map": {"rows": ["..."]},
    "agents": [{"name": "a\u009b", "start": [0, 0], "goal": [2, 0]}]})";
  test::expect_error([&] { (void)parse_scenario(c1, "s.json", "."); }, errc::name_control);
  // Printable Unicode names stay allowed.
  const std::string fine = R"({"format": "pshield-scenario/1", "name": "s", "map": {"rows": ["..."]},
    "agents": [{"name": "Zoë 漢", "start": [0, 0], "goal": [2, 0]}]})";
  EXPECT_EQ(parse_scenario(fine, "s.json", ".").agents()[0].name, "Zoë 漢");
}

TEST(NoEcho, AMapFileThatIsNotAMapIsNotQuoted) {
  const auto dir = temp_dir("echo");
  std::ofstream(dir / "secret.map", std::ios::binary) << "root:$6$SECRETHASH:19000:0:99999:7:::\n";
  const std::string text = R"({"format": "pshield-scenario/1", "name": "s", "map": {"file": "secret.map"},
    "agents": [{"name": "a", "start": [0, 0], "goal": [0, 0]}]})";
  const std::string err = test::expect_error([&] { (void)parse_scenario(text, "s.json", dir); }, errc::map_header);
  EXPECT_EQ(err.find("SECRET"), std::string::npos) << err;
  EXPECT_EQ(err.find("root"), std::string::npos) << err;
  // Nor as JSON (a policy, trace or certificate reader's parse error).
  const std::string jerr =
      test::expect_error([&] { (void)parse_json_text("root:$6$SECRETHASH:19000", "p.json"); }, errc::json_syntax);
  EXPECT_EQ(jerr.find("SECRET"), std::string::npos) << jerr;
  EXPECT_EQ(jerr.find("root"), std::string::npos) << jerr;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace pshield
