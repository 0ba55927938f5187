// Fuzz target: a floor plan (pshield-floorplan/1, docs/formats/floorplan.md),
// read and rasterised as `pshield rasterize` and a scenario's
// `"map": {"floorplan": ...}` do. Rasterising is part of reading: a plan that
// parses but cannot be rasterised must be refused with an id too. See
// fuzz_support.hpp for what counts as a finding.

#include "fuzz_support.hpp"
#include "pshield/floorplan/floorplan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = pshield::fuzz::as_text(data, size);
  pshield::fuzz::self_test_trap(text);
  pshield::fuzz::reads_cleanly([&] {
    const pshield::FloorPlan plan = pshield::parse_floorplan(text, "fuzz.floorplan.json");
    (void)pshield::rasterize(plan);
  });
  return 0;
}
