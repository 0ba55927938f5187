#pragma once
#include <string>

#include "pshield/floorplan/floorplan.hpp"

namespace pshield::detail {
// Polygons simple, with at least three vertices, not degenerate
// (rasterize.cpp, on CGAL's exact kernel). \throws pshield.floorplan.E002.
void check_floorplan_geometry(const FloorPlan& plan, const std::string& file);
}  // namespace pshield::detail
