#include <cmath>
#include <nlohmann/json.hpp>

#include "internal.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"

namespace pshield {

namespace {

using json = nlohmann::json;
constexpr std::string_view kFormat = "pshield-floorplan/1";

[[noreturn]] void fail(std::string_view id, const std::string& file, const std::string& ptr, const std::string& what) {
  throw Error(id, {file, ptr, 0, 0}, what);
}

double number(const json& j, const std::string& file, const std::string& ptr) {
  if (!j.is_number()) fail(errc::floorplan_malformed, file, ptr, "expected a number, found " + brief_json(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(errc::floorplan_malformed, file, ptr, "must be a finite number");
  return v;
}

Polygon2 polygon(const json& j, const std::string& file, const std::string& ptr) {
  if (!j.is_array()) fail(errc::floorplan_malformed, file, ptr, "a polygon is a list of [x, y] points in metres");
  Polygon2 out;
  for (std::size_t k = 0; k < j.size(); ++k) {
    const std::string at = ptr + "/" + std::to_string(k);
    if (!j[k].is_array() || j[k].size() != 2) fail(errc::floorplan_malformed, file, at, "a point is [x, y]");
    out.push_back({number(j[k][0], file, at + "/0"), number(j[k][1], file, at + "/1")});
  }
  if (out.size() < 3) fail(errc::floorplan_geometry, file, ptr, "a polygon needs at least three points");
  return out;
}

}  // namespace

FloorPlan parse_floorplan(std::string_view text, const std::string& file) {
  const json j = parse_json_text(text, file);
  if (!j.is_object()) fail(errc::floorplan_malformed, file, "", "a floor plan is a JSON object");
  static const std::vector<std::string> known{"format", "name", "cell_size", "robot_radius", "boundary", "obstacles"};
  for (const auto& [key, value] : j.items()) {
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      fail(errc::floorplan_malformed, file, "/" + key, "unknown field");
    }
  }
  for (const char* key : {"format", "cell_size", "robot_radius", "boundary"}) {
    if (!j.contains(key))
      fail(errc::floorplan_malformed, file, std::string("/") + key, "the required field is missing");
  }
  if (!j["format"].is_string() || j["format"].get<std::string>() != kFormat) {
    fail(errc::floorplan_malformed, file, "/format", "not a pshield-floorplan/1");
  }
  FloorPlan plan;
  if (j.contains("name")) {
    if (!j["name"].is_string()) fail(errc::floorplan_malformed, file, "/name", "expected a string");
    plan.name = j["name"].get<std::string>();
    if (has_control(plan.name)) fail(errc::floorplan_malformed, file, "/name", "the name has a control character");
  }
  plan.cell_size = number(j["cell_size"], file, "/cell_size");
  if (plan.cell_size <= 0) fail(errc::floorplan_geometry, file, "/cell_size", "must be positive");
  plan.robot_radius = number(j["robot_radius"], file, "/robot_radius");
  if (plan.robot_radius <= 0) fail(errc::floorplan_geometry, file, "/robot_radius", "must be positive (metres)");
  plan.boundary = polygon(j["boundary"], file, "/boundary");
  if (j.contains("obstacles")) {
    if (!j["obstacles"].is_array()) fail(errc::floorplan_malformed, file, "/obstacles", "a list of polygons");
    for (std::size_t k = 0; k < j["obstacles"].size(); ++k) {
      plan.obstacles.push_back(polygon(j["obstacles"][k], file, "/obstacles/" + std::to_string(k)));
    }
  }
  detail::check_floorplan_geometry(plan, file);
  return plan;
}

FloorPlan load_floorplan(const std::filesystem::path& path) {
  return parse_floorplan(read_input_file(path), path.string());
}

void enable_floorplan_maps() {
  set_floorplan_loader([](const std::filesystem::path& path) { return rasterize(load_floorplan(path)).grid; });
}

}  // namespace pshield
