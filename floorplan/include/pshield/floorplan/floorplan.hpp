#pragma once
// Floor plans in metres (pshield-floorplan/1, docs/formats/floorplan.md) and
// their conservative rasterisation onto the grid of docs/semantics.md.
//
// A cell is blocked when its closed square comes within the robot radius r of
// an obstacle (it meets the obstacle's Minkowski sum with the disc of radius
// r), or when the square, grown by r, does not lie inside the outer boundary.
// A free cell's square is therefore at distance more than r from every
// obstacle and from the outside; a disc robot whose centre moves along the
// segment between the centres of two adjacent free cells (the segment lies in
// their squares; a diagonal, allowed only without corner cutting, passes
// through the shared corner) never touches an obstacle: grid safety implies
// safety in the plane. The predicates are CGAL's, on the exact kernel
// (Epeck), so no rounding can free a cell that should be blocked.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pshield/models/grid.hpp"

namespace pshield {

struct Point2 {
  double x = 0;
  double y = 0;
};
using Polygon2 = std::vector<Point2>;  // a simple polygon, either orientation

struct FloorPlan {
  std::string name;
  double cell_size = 1;     // metres per cell side
  double robot_radius = 0;  // metres, > 0
  Polygon2 boundary;
  std::vector<Polygon2> obstacles;
};

// \throws Error (pshield.floorplan.E001 malformed, E002 bad geometry, json
// errors) naming the file and the JSON pointer.
[[nodiscard]] FloorPlan parse_floorplan(std::string_view text, const std::string& file);
[[nodiscard]] FloorPlan load_floorplan(const std::filesystem::path& path);

enum class CellVerdict : std::uint8_t { free, obstacle, outside };

struct Rasterized {
  Grid grid;
  std::vector<CellVerdict> verdict;  // per cell
  // Cell (x, y) covers [min_x + x c, min_x + (x + 1) c] x [max_y - (y + 1) c, max_y - y c]:
  // row 0 is the top of the plan (largest y), as in a map's text.
  double min_x = 0;
  double max_y = 0;
};

// The most exact tests rasterize() runs (cells x (boundary points +
// obstacles + 16), plus each obstacle's points x the cells near it): about
// two minutes on one core of the 2-core test machine.
inline constexpr double kRasterizeBudget = 2e9;

// \throws Error (pshield.map.E004) when the grid would be too large, or its
// work would exceed kRasterizeBudget (refused before any cell is tested).
[[nodiscard]] Rasterized rasterize(const FloorPlan& plan);

// Registers the floor plan loader with the scenario loader (scenario_io.hpp).
void enable_floorplan_maps();

}  // namespace pshield
