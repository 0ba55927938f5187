#pragma once
// What every pshield fuzz target shares. A target hands the bytes to one
// reader and calls `reads_cleanly`: the reader may return a value or throw
// pshield::Error (bad input, the documented outcome); anything else is a
// finding that libFuzzer reports and saves: a crash, an ASan/UBSan report, any
// other exception (it reaches std::terminate; pshield::InternalError, a broken
// PSHIELD_ASSERT, among them), an Error with a pshield.internal id, a hang
// (-timeout), too much memory (-rss_limit_mb / -malloc_limit_mb), or an Error
// whose message is longer than kMaxMessage (a reader that echoes the file back).
//
// The harness's own self-test (scripts/fuzz.sh --self-test) sets
// PSHIELD_FUZZ_SELFTEST to a marker string: an input containing it aborts, as
// a broken reader would, so the script can show that a finding fails the run.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "pshield/models/error.hpp"
#include "pshield/models/scenario.hpp"
#include "pshield/models/scenario_io.hpp"

namespace pshield::fuzz {

// Longer than any message pshield writes for people; a message beyond it
// quotes the input.
inline constexpr std::size_t kMaxMessage = 2048;

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline void self_test_trap(std::string_view text) {
  static const char* const marker = std::getenv("PSHIELD_FUZZ_SELFTEST");
  if (marker != nullptr && *marker != '\0' && text.find(marker) != std::string_view::npos) {
    std::fputs("pshield fuzz self-test: the marker input was read; aborting as a broken reader would\n", stderr);
    std::abort();
  }
}

template <typename Read>
void reads_cleanly(Read&& read) {
  try {
    read();
  } catch (const Error& e) {
    if (e.id().starts_with("pshield.internal.")) {  // a bug, not bad input (as InternalError is)
      std::fprintf(stderr, "pshield fuzz: an internal error: %.300s\n", e.what());
      std::abort();
    }
    if (std::string_view(e.what()).size() > kMaxMessage) {
      std::fprintf(stderr, "pshield fuzz: an error message of %zu bytes (the input echoed?): %.300s...\n",
                   std::string_view(e.what()).size(), e.what());
      std::abort();
    }
  }
}

// The scenarios a file of another kind (policy, trace, certificate) is read
// against, from the source tree: the reader is tried against each, so a seed
// written for any of them reaches past the digest check.
inline std::vector<Scenario> load_scenarios(std::initializer_list<const char*> relative) {
  std::vector<Scenario> out;
  for (const char* r : relative) out.push_back(load_scenario(std::filesystem::path(PSHIELD_SOURCE_DIR) / r));
  return out;
}

}  // namespace pshield::fuzz
