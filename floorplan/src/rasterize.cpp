// The one translation unit that sees CGAL (TOOLCHAIN.md: keep it in few).
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/squared_distance_2.h>

#include <algorithm>
#include <cmath>

#include "internal.hpp"
#include "pshield/models/error.hpp"

namespace pshield {

namespace {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using FT = K::FT;
using P = K::Point_2;
using S = K::Segment_2;

struct Box {
  double x0, y0, x1, y1;
};

struct ExactPolygon {
  std::vector<P> points;
  std::vector<S> edges;
  std::vector<Box> edge_boxes;  // for a floating-point prefilter with a safe margin
  Box box;
};

ExactPolygon exact(const Polygon2& poly) {
  ExactPolygon out;
  out.box = {poly[0].x, poly[0].y, poly[0].x, poly[0].y};
  for (const Point2& p : poly) {
    out.points.emplace_back(p.x, p.y);  // doubles are exact rationals
    out.box = {std::min(out.box.x0, p.x), std::min(out.box.y0, p.y), std::max(out.box.x1, p.x),
               std::max(out.box.y1, p.y)};
  }
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Point2& a = poly[k];
    const Point2& b = poly[(k + 1) % poly.size()];
    out.edges.emplace_back(out.points[k], out.points[(k + 1) % poly.size()]);
    out.edge_boxes.push_back({std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x), std::max(a.y, b.y)});
  }
  return out;
}

// Whether two boxes are certainly farther apart than r (in every coordinate
// gap, with a margin far above double rounding of the inputs).
bool surely_apart(const Box& a, const Box& b, double r) {
  const double scale = 1 + std::max({std::abs(a.x0), std::abs(a.x1), std::abs(a.y0), std::abs(a.y1), std::abs(b.x0),
                                     std::abs(b.x1), std::abs(b.y0), std::abs(b.y1)});
  const double m = r + 1e-9 * scale;
  return b.x0 - a.x1 > m || a.x0 - b.x1 > m || b.y0 - a.y1 > m || a.y0 - b.y1 > m;
}

// The closed square and the polygon come within distance r (squared r2),
// exactly: an edge pair within r, or one inside the other.
bool within(const std::array<S, 4>& square, const std::array<P, 4>& corners, const Box& sbox, const ExactPolygon& poly,
            const FT& r2, double r) {
  for (std::size_t e = 0; e < poly.edges.size(); ++e) {
    if (surely_apart(sbox, poly.edge_boxes[e], r)) continue;
    for (const S& s : square) {
      if (CGAL::squared_distance(s, poly.edges[e]) <= r2) return true;
    }
  }
  // No edge within r: either disjoint, or one contains the other.
  if (CGAL::bounded_side_2(poly.points.begin(), poly.points.end(), corners[0], K()) != CGAL::ON_UNBOUNDED_SIDE) {
    return true;  // the square inside the polygon
  }
  const P& v = poly.points[0];
  return corners[0].x() <= v.x() && v.x() <= corners[2].x() && corners[0].y() <= v.y() && v.y() <= corners[2].y();
}

}  // namespace

namespace detail {

void check_floorplan_geometry(const FloorPlan& plan, const std::string& file) {
  auto check = [&](const Polygon2& poly, const std::string& ptr) {
    const ExactPolygon e = exact(poly);
    if (!CGAL::is_simple_2(e.points.begin(), e.points.end(), K())) {
      throw Error(errc::floorplan_geometry, {file, ptr, 0, 0}, "the polygon crosses itself or repeats a point");
    }
    FT area;
    CGAL::area_2(e.points.begin(), e.points.end(), area, K());
    if (area == 0) throw Error(errc::floorplan_geometry, {file, ptr, 0, 0}, "the polygon has no area");
  };
  check(plan.boundary, "/boundary");
  for (std::size_t k = 0; k < plan.obstacles.size(); ++k) check(plan.obstacles[k], "/obstacles/" + std::to_string(k));
}

}  // namespace detail

Rasterized rasterize(const FloorPlan& plan) {
  const ExactPolygon boundary = exact(plan.boundary);
  std::vector<ExactPolygon> obstacles;
  for (const Polygon2& o : plan.obstacles) obstacles.push_back(exact(o));
  const double c = plan.cell_size;
  const double r = plan.robot_radius;
  const double wd = std::ceil((boundary.box.x1 - boundary.box.x0) / c);
  const double hd = std::ceil((boundary.box.y1 - boundary.box.y0) / c);
  if (!(wd >= 1 && hd >= 1) || wd > static_cast<double>(Grid::kMaxSide) || hd > static_cast<double>(Grid::kMaxSide) ||
      wd * hd > static_cast<double>(Grid::kMaxCells)) {
    throw Error(errc::map_too_large, {plan.name, "/cell_size", 0, 0},
                "the plan would be " + std::to_string(wd) + " x " + std::to_string(hd) +
                    " cells, beyond the grid's limits; use a larger cell_size");
  }
  // The work, bounded before it starts: every cell tests the boundary's
  // edges and vertices and every obstacle's box, and the cells near an
  // obstacle (its box grown by r and a cell) its edges. A plan of many
  // vertices at a fine cell size would otherwise run for days.
  double work = wd * hd * (16.0 + static_cast<double>(boundary.points.size() + obstacles.size()));
  for (const ExactPolygon& o : obstacles) {
    const double near_w = std::ceil((o.box.x1 - o.box.x0 + 2 * r) / c) + 2;
    const double near_h = std::ceil((o.box.y1 - o.box.y0 + 2 * r) / c) + 2;
    work += std::min(near_w * near_h, wd * hd) * static_cast<double>(o.points.size());
  }
  if (work > kRasterizeBudget) {
    throw Error(errc::map_too_large, {plan.name, "/cell_size", 0, 0},
                "rasterising the plan would take about " + std::to_string(static_cast<long long>(work / 1e6)) +
                    " million exact tests (" + std::to_string(static_cast<long long>(wd)) + " x " +
                    std::to_string(static_cast<long long>(hd)) + " cells), beyond the limit of " +
                    std::to_string(static_cast<long long>(kRasterizeBudget / 1e6)) +
                    " million; use a larger cell_size or polygons with fewer points");
  }
  const auto width = static_cast<std::int64_t>(wd);
  const auto height = static_cast<std::int64_t>(hd);
  Rasterized out{Grid(1, 1, {0}), {}, boundary.box.x0, boundary.box.y1};
  const FT r2 = FT(r) * FT(r);
  const FT fc(c);
  const FT min_x(out.min_x);
  const FT max_y(out.max_y);
  std::vector<std::uint8_t> blocked(static_cast<std::size_t>(width * height), 0);
  out.verdict.assign(blocked.size(), CellVerdict::free);
  for (std::int64_t y = 0; y < height; ++y) {
    for (std::int64_t x = 0; x < width; ++x) {
      // The square, exactly: [min_x + x c, min_x + (x + 1) c] x [max_y - (y + 1) c, max_y - y c].
      const FT x0 = min_x + FT(static_cast<double>(x)) * fc;
      const FT x1 = x0 + fc;
      const FT y1 = max_y - FT(static_cast<double>(y)) * fc;
      const FT y0 = y1 - fc;
      const std::array<P, 4> corners{P(x0, y0), P(x1, y0), P(x1, y1), P(x0, y1)};
      const std::array<S, 4> square{S(corners[0], corners[1]), S(corners[1], corners[2]), S(corners[2], corners[3]),
                                    S(corners[3], corners[0])};
      const double dx0 = out.min_x + static_cast<double>(x) * c;
      const double dy1 = out.max_y - static_cast<double>(y) * c;
      const Box sbox{dx0, dy1 - c, dx0 + c, dy1};
      const auto k = static_cast<std::size_t>(y * width + x);
      // Outside: the boundary comes within r of the square, or the square is
      // not inside it.
      bool outside = false;
      for (std::size_t e = 0; e < boundary.edges.size() && !outside; ++e) {
        if (surely_apart(sbox, boundary.edge_boxes[e], r)) continue;
        for (const S& s : square) {
          if (CGAL::squared_distance(s, boundary.edges[e]) <= r2) {
            outside = true;
            break;
          }
        }
      }
      if (!outside) {
        outside = CGAL::bounded_side_2(boundary.points.begin(), boundary.points.end(), corners[0], K()) !=
                  CGAL::ON_BOUNDED_SIDE;
      }
      if (outside) {
        out.verdict[k] = CellVerdict::outside;
        blocked[k] = 1;
        continue;
      }
      for (const ExactPolygon& o : obstacles) {
        if (surely_apart(sbox, o.box, r)) continue;
        if (within(square, corners, sbox, o, r2, r)) {
          out.verdict[k] = CellVerdict::obstacle;
          blocked[k] = 1;
          break;
        }
      }
    }
  }
  out.grid = Grid(width, height, std::move(blocked));
  return out;
}

}  // namespace pshield
