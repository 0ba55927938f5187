// Fuzz target: a MovingAI .scen file, read, then held against a small map as
// a scenario's `agents_from` does (every start and goal on the map and free,
// the dimensions those of the map). See fuzz_support.hpp for what counts as a
// finding.

#include "fuzz_support.hpp"
#include "pshield/models/movingai.hpp"

namespace {

const pshield::Grid& small_map() {
  // 8 x 8 with walls, the size of the .scen seeds' map (data/movingai/random-8-8-20.map).
  static const pshield::Grid grid =
      pshield::read_movingai_map(std::filesystem::path(PSHIELD_SOURCE_DIR) / "data/movingai/random-8-8-20.map");
  return grid;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = pshield::fuzz::as_text(data, size);
  pshield::fuzz::self_test_trap(text);
  pshield::fuzz::reads_cleanly([&] {
    const auto entries = pshield::parse_movingai_scen(text, "fuzz.scen");
    pshield::check_scen_against(entries, entries.size(), small_map(), "fuzz.scen");
  });
  return 0;
}
