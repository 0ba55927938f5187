// libFuzzer target for the input parsers: any bytes given as a scenario, a
// MovingAI map or a .scen must end in a value or a pshield::Error, never a
// crash, a hang or another exception. Build with clang and
// -DPSHIELD_FUZZ=ON; run build-fuzz/tests/fuzz/pshield_fuzz_scenario -max_total_time=60.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pshield/models/error.hpp"
#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)pshield::parse_scenario(text, "fuzz.json", "/nonexistent");
  } catch (const pshield::Error&) {
  }
  try {
    (void)pshield::parse_movingai_map(text, "fuzz.map");
  } catch (const pshield::Error&) {
  }
  try {
    (void)pshield::parse_movingai_scen(text, "fuzz.scen");
  } catch (const pshield::Error&) {
  }
  return 0;
}
