// Fuzz target: a MovingAI .map file (header `type`, `height`, `width`, `map`,
// then the rows), as a scenario's `"map": {"file": ...}` and `pshield scen-gen`
// read it. See fuzz_support.hpp for what counts as a finding.

#include "fuzz_support.hpp"
#include "pshield/models/movingai.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = pshield::fuzz::as_text(data, size);
  pshield::fuzz::self_test_trap(text);
  pshield::fuzz::reads_cleanly([&] { (void)pshield::parse_movingai_map(text, "fuzz.map"); });
  return 0;
}
