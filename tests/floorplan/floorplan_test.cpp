// Floor plans: the conservative rasterisation checked by an independent
// floating-point geometry (a second implementation, not CGAL), on the shipped
// warehouse and on random plans; the plane-safety consequence along the moves
// between free cells; bad inputs; scenarios naming a floor plan.
#include "pshield/floorplan/floorplan.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <filesystem>

#include "pshield/models/error.hpp"
#include "pshield/models/motion.hpp"
#include "pshield/models/scenario_io.hpp"
#include "test_support.hpp"

namespace pshield {
namespace {

// ---- an independent geometry in doubles ----
double cross(Point2 o, Point2 a, Point2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

double point_segment(Point2 p, Point2 a, Point2 b) {
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

bool segments_cross(Point2 a, Point2 b, Point2 c, Point2 d) {
  const double d1 = cross(c, d, a);
  const double d2 = cross(c, d, b);
  const double d3 = cross(a, b, c);
  const double d4 = cross(a, b, d);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

double segment_segment(Point2 a, Point2 b, Point2 c, Point2 d) {
  if (segments_cross(a, b, c, d)) return 0;
  return std::min({point_segment(a, c, d), point_segment(b, c, d), point_segment(c, a, b), point_segment(d, a, b)});
}

bool inside(Point2 p, const Polygon2& poly) {  // ray casting; points on edges are not asked
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Point2 a = poly[i];
    const Point2 b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

double polygon_edges_distance(const std::array<Point2, 4>& sq, const Polygon2& poly) {
  double best = INFINITY;
  for (std::size_t e = 0; e < poly.size(); ++e) {
    for (std::size_t s = 0; s < 4; ++s) {
      best = std::min(best, segment_segment(sq[s], sq[(s + 1) % 4], poly[e], poly[(e + 1) % poly.size()]));
    }
  }
  return best;
}

std::array<Point2, 4> square_of(const Rasterized& r, double c, std::int64_t x, std::int64_t y) {
  const double x0 = r.min_x + static_cast<double>(x) * c;
  const double y1 = r.max_y - static_cast<double>(y) * c;
  return {Point2{x0, y1 - c}, Point2{x0 + c, y1 - c}, Point2{x0 + c, y1}, Point2{x0, y1}};
}

// Distance from the square to the obstacle (0 when they overlap).
double obstacle_distance(const std::array<Point2, 4>& sq, const Polygon2& o) {
  const Point2 centre{(sq[0].x + sq[2].x) / 2, (sq[0].y + sq[2].y) / 2};
  if (inside(centre, o)) return 0;
  if (o[0].x >= sq[0].x && o[0].x <= sq[2].x && o[0].y >= sq[0].y && o[0].y <= sq[2].y) return 0;
  return polygon_edges_distance(sq, o);
}

// Every problem of the rasterisation against the definition (empty: none).
std::vector<std::string> audit(const FloorPlan& plan, const Rasterized& r, double slack = 1e-9) {
  std::vector<std::string> problems;
  const double c = plan.cell_size;
  const double rad = plan.robot_radius;
  for (std::int64_t y = 0; y < r.grid.height(); ++y) {
    for (std::int64_t x = 0; x < r.grid.width(); ++x) {
      const auto sq = square_of(r, c, x, y);
      const Point2 centre{(sq[0].x + sq[2].x) / 2, (sq[0].y + sq[2].y) / 2};
      const double d_boundary = polygon_edges_distance(sq, plan.boundary);
      const bool in = inside(centre, plan.boundary);
      double d_obstacle = INFINITY;
      for (const auto& o : plan.obstacles) d_obstacle = std::min(d_obstacle, obstacle_distance(sq, o));
      const CellVerdict v = r.verdict[static_cast<std::size_t>(y * r.grid.width() + x)];
      const std::string at = "[" + std::to_string(x) + ", " + std::to_string(y) + "]";
      if (v == CellVerdict::free && !(in && d_boundary > rad - slack && d_obstacle > rad - slack)) {
        problems.push_back(at + " is free but within " + std::to_string(std::min(d_boundary, d_obstacle)) +
                           " m of an obstacle or the outside");
      }
      if (v == CellVerdict::obstacle && !(d_obstacle <= rad + slack)) {
        problems.push_back(at + " is blocked by an obstacle " + std::to_string(d_obstacle) + " m away");
      }
      if (v == CellVerdict::outside && !(d_boundary <= rad + slack || !in)) {
        problems.push_back(at + " is blocked as outside but lies inside, " + std::to_string(d_boundary) +
                           " m from the boundary");
      }
      if ((v == CellVerdict::free) != r.grid.is_free(static_cast<Cell>(y * r.grid.width() + x))) {
        problems.push_back(at + ": the grid and the verdict disagree");
      }
    }
  }
  return problems;
}

// Along every move between free cells (4 directions, and diagonals that cut
// no corner), the disc's centre keeps more than r from obstacles and outside.
std::vector<std::string> plane_audit(const FloorPlan& plan, const Rasterized& r) {
  std::vector<std::string> problems;
  const Grid& g = r.grid;
  const double c = plan.cell_size;
  auto centre = [&](Coord p) {
    return Point2{r.min_x + (static_cast<double>(p.x) + 0.5) * c, r.max_y - (static_cast<double>(p.y) + 0.5) * c};
  };
  const MotionModel eight(MotionModel::Kind::eight_connected);
  for (Cell cell = 0; cell < g.cell_count(); ++cell) {
    if (!g.is_free(cell)) continue;
    for (Action a : eight.moves()) {
      const auto t = eight.step(g, cell, a);
      if (!t) continue;
      const Point2 p = centre(g.coord(cell));
      const Point2 q = centre(g.coord(*t));
      for (int k = 0; k <= 20; ++k) {
        const Point2 m{p.x + (q.x - p.x) * k / 20.0, p.y + (q.y - p.y) * k / 20.0};
        double d = INFINITY;
        for (std::size_t e = 0; e < plan.boundary.size(); ++e) {
          d = std::min(d, point_segment(m, plan.boundary[e], plan.boundary[(e + 1) % plan.boundary.size()]));
        }
        bool hit = !inside(m, plan.boundary);
        for (const auto& o : plan.obstacles) {
          hit = hit || inside(m, o);
          for (std::size_t e = 0; e < o.size(); ++e) d = std::min(d, point_segment(m, o[e], o[(e + 1) % o.size()]));
        }
        if (hit || d <= plan.robot_radius) {
          problems.push_back("the move from cell " + std::to_string(cell) + " brings the robot within " +
                             std::to_string(d) + " m of an obstacle");
          break;
        }
      }
    }
  }
  return problems;
}

FloorPlan warehouse() {
  return load_floorplan(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "floorplans" / "warehouse.json");
}

TEST(Floorplan, TheWarehouseIsRasterisedConservatively) {
  const FloorPlan plan = warehouse();
  const Rasterized r = rasterize(plan);
  EXPECT_EQ(r.grid.width(), 28);  // 14 m x 9 m in cells of 0.5 m
  EXPECT_EQ(r.grid.height(), 18);
  const auto problems = audit(plan, r);
  EXPECT_TRUE(problems.empty()) << problems.front();
  const auto moves = plane_audit(plan, r);
  EXPECT_TRUE(moves.empty()) << moves.front();
  std::size_t obstacle = 0;
  std::size_t outside = 0;
  for (CellVerdict v : r.verdict) {
    obstacle += v == CellVerdict::obstacle;
    outside += v == CellVerdict::outside;
  }
  EXPECT_GT(obstacle, 40u);
  EXPECT_GT(outside, 60u);  // the border ring and the notched corner
  EXPECT_GT(r.grid.free_count(), 150u);
}

TEST(Floorplan, TheAuditCatchesARasteriserThatForgetsTheRadius) {
  // The warehouse for a robot of radius 0.45 m, rasterised as if it were
  // 0.1 m: both audits against the real radius must fail (the checks can
  // fail). With radius 0.2 m < half a cell the paths between centres would
  // still be safe, so the plane audit needs the larger robot to bite.
  FloorPlan plan = warehouse();
  plan.robot_radius = 0.45;
  FloorPlan thin = plan;
  thin.robot_radius = 0.1;
  const Rasterized r = rasterize(thin);
  EXPECT_FALSE(audit(plan, r).empty());
  EXPECT_FALSE(plane_audit(plan, r).empty());
  EXPECT_TRUE(audit(plan, rasterize(plan)).empty());
  EXPECT_TRUE(plane_audit(plan, rasterize(plan)).empty());
  // And a rasteriser that blocks too much (twice the radius) is caught too.
  FloorPlan fat = plan;
  fat.robot_radius = plan.robot_radius * 2;
  EXPECT_FALSE(audit(plan, rasterize(fat)).empty());
}

TEST(Floorplan, TouchingAtExactlyTheRadiusIsBlocked) {
  // An obstacle edge exactly r from a cell's edge: exact arithmetic blocks it.
  const FloorPlan plan = parse_floorplan(R"({"format": "pshield-floorplan/1", "cell_size": 1, "robot_radius": 0.25,
      "boundary": [[-10, -10], [10, -10], [10, 10], [-10, 10]],
      "obstacles": [[[2.25, 0], [3, 0], [3, 1], [2.25, 1]]]})",
                                         "touch.json");
  const Rasterized r = rasterize(plan);
  // Cell x = 11 covers [1, 2] in x; the obstacle starts at 2.25.
  const std::size_t row = static_cast<std::size_t>(10 - 1);  // y in [0, 1]: row 9 from the top (max_y = 10)
  EXPECT_EQ(r.verdict[row * 20 + 11], CellVerdict::obstacle);
  EXPECT_EQ(r.verdict[row * 20 + 10], CellVerdict::free);  // [0, 1]: 1.25 away
}

RC_GTEST_PROP(FloorplanProp, RandomPlansAreRasterisedConservatively, ()) {
  FloorPlan plan;
  plan.cell_size = *rc::gen::element(0.25, 0.5, 1.0);
  plan.robot_radius = *rc::gen::inRange(5, 100) / 100.0;
  const double w = *rc::gen::inRange(2, 9);
  const double h = *rc::gen::inRange(2, 9);
  if (*rc::gen::arbitrary<bool>()) {
    plan.boundary = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  } else {  // a convex polygon: a slanted hexagon
    plan.boundary = {{w / 3, 0}, {w, 0}, {w, 2 * h / 3}, {2 * w / 3, h}, {0, h}, {0, h / 3}};
  }
  const int n = *rc::gen::inRange(0, 5);
  for (int k = 0; k < n; ++k) {
    const double x = *rc::gen::inRange(0, 100) / 100.0 * w;
    const double y = *rc::gen::inRange(0, 100) / 100.0 * h;
    const double a = *rc::gen::inRange(5, 150) / 100.0;
    const double b = *rc::gen::inRange(5, 150) / 100.0;
    if (*rc::gen::arbitrary<bool>()) {
      plan.obstacles.push_back({{x, y}, {x + a, y}, {x + a, y + b}, {x, y + b}});
    } else {
      plan.obstacles.push_back({{x, y}, {x + a, y + b / 3}, {x + a / 4, y + b}});
    }
  }
  const Rasterized r = rasterize(plan);
  const auto problems = audit(plan, r, 1e-7);
  RC_ASSERT(problems.empty());
  RC_ASSERT(plane_audit(plan, r).empty());
}

TEST(Floorplan, BadInputNamesTheFileAndField) {
  auto id_of = [](const char* text) -> std::string {
    try {
      (void)parse_floorplan(text, "bad.json");
    } catch (const Error& e) {
      return e.id() + " " + e.where().pointer;
    }
    return "accepted";
  };
  EXPECT_EQ(id_of(R"({"format": "pshield-floorplan/1", "cell_size": 1, "robot_radius": 0.2,
      "boundary": [[0, 0], [4, 4], [4, 0], [0, 4]]})"),
            "pshield.floorplan.E002 /boundary");  // a bow tie crosses itself
  EXPECT_EQ(id_of(R"({"format": "pshield-floorplan/1", "cell_size": 1, "robot_radius": 0.2,
      "boundary": [[0, 0], [4, 0], [4, 4]], "obstacles": [[[1, 1], [2, 2], [3, 3]]]})"),
            "pshield.floorplan.E002 /obstacles/0");  // no area
  EXPECT_EQ(id_of(R"({"format": "pshield-floorplan/1", "cell_size": 1, "robot_radius": 0,
      "boundary": [[0, 0], [4, 0], [4, 4]]})"),
            "pshield.floorplan.E002 /robot_radius");
  EXPECT_EQ(id_of(R"({"format": "pshield-floorplan/1", "cell_size": 1, "robot_radius": 0.2, "colour": 1,
      "boundary": [[0, 0], [4, 0], [4, 4]]})"),
            "pshield.floorplan.E001 /colour");
  EXPECT_EQ(id_of(R"({"format": "pshield-floorplan/1", "cell_size": 1, "robot_radius": 0.2,
      "boundary": [[0, 0], [4, "x"], [4, 4]]})"),
            "pshield.floorplan.E001 /boundary/1/1");
  EXPECT_EQ(id_of(R"({"format": "pshield-floorplan/1", "robot_radius": 0.2, "boundary": [[0, 0], [4, 0], [4, 4]]})"),
            "pshield.floorplan.E001 /cell_size");
  EXPECT_EQ(
      id_of(R"({"format": "pshield-floorplan/1", "cell_size": 1, "robot_radius": 0.2, "boundary": [[0, 0], [4, 0]]})"),
      "pshield.floorplan.E002 /boundary");
  // A huge plan is refused before anything is allocated.
  const FloorPlan huge = parse_floorplan(R"({"format": "pshield-floorplan/1", "cell_size": 0.001, "robot_radius": 0.2,
      "boundary": [[0, 0], [1000, 0], [1000, 1000], [0, 1000]]})",
                                         "huge.json");
  try {
    (void)rasterize(huge);
    ADD_FAILURE() << "a 10^6 x 10^6 grid was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.id(), errc::map_too_large);
  }
}

// A boundary of 1,000 points at a fine cell size (3,000 x 3,000 cells, well
// inside the grid's limits) would take days of exact tests: refused at once,
// naming the field. The same polygon at a coarse cell size is rasterised.
TEST(Floorplan, ThePlansWorkIsBoundedBeforeItStarts) {
  std::string ring;
  for (int k = 0; k < 1000; ++k) {
    const double a = 2 * 3.141592653589793 * k / 1000;
    ring +=
        (k ? ", [" : "[") + std::to_string(15 + 15 * std::cos(a)) + ", " + std::to_string(15 + 15 * std::sin(a)) + "]";
  }
  auto plan = [&](const char* cell) {
    return parse_floorplan(std::string(R"({"format": "pshield-floorplan/1", "name": "ring", "cell_size": )") + cell +
                               R"(, "robot_radius": 0.001, "boundary": [)" + ring + "]}",
                           "ring.json");
  };
  try {
    (void)rasterize(plan("0.01"));
    ADD_FAILURE() << "1,000 points at 3,000 x 3,000 cells were accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.id(), errc::map_too_large);
    EXPECT_EQ(e.where().pointer, "/cell_size");
    EXPECT_NE(std::string(e.what()).find("million exact tests"), std::string::npos) << e.what();
  }
  const Rasterized coarse = rasterize(plan("3"));  // the control: 10 x 10 cells
  EXPECT_EQ(coarse.grid.width(), 10);
}

TEST(Floorplan, AScenarioMayNameAFloorPlanAsItsMap) {
  enable_floorplan_maps();
  const auto path = std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "warehouse.json";
  const Scenario sc = load_scenario(path, {});
  EXPECT_EQ(sc.grid(), rasterize(warehouse()).grid);
  EXPECT_TRUE(sc.map_source().floorplan);
  EXPECT_EQ(sc.map_source().file, "floorplans/warehouse.json");
}

}  // namespace
}  // namespace pshield
