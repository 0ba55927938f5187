#include "pshield/models/validate.hpp"

#include "pshield/models/error.hpp"
#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"

namespace pshield {

namespace {
std::string counted(std::size_t n, const char* singular, const char* plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural);
}
}  // namespace

FileSummary validate_file(const std::filesystem::path& file, const MapSearchPath& search) {
  const std::string ext = file.extension().string();
  if (ext == ".map") {
    const Grid g = read_movingai_map(file);
    return {"map", std::to_string(g.width()) + " x " + std::to_string(g.height()) + " map, " +
                       counted(g.free_count(), "free cell", "free cells")};
  }
  if (ext == ".scen") {
    const auto entries = read_movingai_scen(file);
    if (entries.empty()) return {"scen", "no agents"};
    const auto map_path = search.resolve(entries.front().map, file.parent_path(), file.string(), {});
    const Grid g = read_movingai_map(map_path);
    check_scen_against(entries, entries.size(), g, file.string());
    return {"scen", counted(entries.size(), "agent", "agents") + " on " + map_path.string()};
  }
  const Scenario s = load_scenario(file, search);
  return {"scenario", "\"" + s.name() + "\", " + std::to_string(s.grid().width()) + " x " +
                          std::to_string(s.grid().height()) + ", " + counted(s.agents().size(), "agent", "agents") +
                          ", " + counted(s.coins().size(), "coin", "coins")};
}

}  // namespace pshield
