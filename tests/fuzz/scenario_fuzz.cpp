// Fuzz target: a scenario file (pshield-scenario/1, docs/formats/scenario.md)
// as `pshield validate` reads it, from text. Map and .scen files it names are
// looked up in a folder that does not exist (absolute names are still read,
// and refused when they are not regular files). See fuzz_support.hpp for what
// counts as a finding, and scripts/fuzz.sh to run it.

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = pshield::fuzz::as_text(data, size);
  pshield::fuzz::self_test_trap(text);
  pshield::fuzz::reads_cleanly([&] { (void)pshield::parse_scenario(text, "fuzz.json", "/nonexistent"); });
  return 0;
}
