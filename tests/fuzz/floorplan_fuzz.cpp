// Fuzz target: a floor plan (pshield-floorplan/1, docs/formats/floorplan.md),
// read and rasterised as `pshield rasterize` and a scenario's
// `"map": {"floorplan": ...}` do. Rasterising is part of reading: a plan that
// parses but cannot be rasterised must be refused with an id too. See
// fuzz_support.hpp for what counts as a finding.
//
// Rasterising takes time in proportion to the cells (exact geometry per
// cell: 2-4 ms a cell in this instrumented build, about 20 times Release),
// so plans of more than kMaxFuzzCells cells are parsed and checked but not
// rasterised; plans beyond the grid's limits still are (they are refused
// before any cell is looked at).

#include <algorithm>
#include <cmath>

#include "fuzz_support.hpp"
#include "pshield/floorplan/floorplan.hpp"

namespace {

constexpr double kMaxFuzzCells = 512;  // examples/floorplans/warehouse.json has 504

bool too_slow_to_rasterise(const pshield::FloorPlan& plan) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const pshield::Point2& p : plan.boundary) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  const double w = std::ceil((x1 - x0) / plan.cell_size);
  const double h = std::ceil((y1 - y0) / plan.cell_size);
  const auto side = static_cast<double>(pshield::Grid::kMaxSide);
  return w * h > kMaxFuzzCells && w <= side && h <= side && w * h <= static_cast<double>(pshield::Grid::kMaxCells);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = pshield::fuzz::as_text(data, size);
  pshield::fuzz::self_test_trap(text);
  pshield::fuzz::reads_cleanly([&] {
    const pshield::FloorPlan plan = pshield::parse_floorplan(text, "fuzz.floorplan.json");
    if (!too_slow_to_rasterise(plan)) (void)pshield::rasterize(plan);
  });
  return 0;
}
