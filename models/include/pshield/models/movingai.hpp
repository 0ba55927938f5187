#pragma once
// MovingAI benchmark files (Sturtevant 2012; Stern et al. 2019): .map grids
// and .scen agent lists. Lenient where real files are (no "type" or "version"
// line, header keys in any order, CRLF line ends), strict where it matters
// (ragged rows, a row count that differs from the header, a start or goal
// off the map or on a blocked cell).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pshield/models/grid.hpp"

namespace pshield {

// Parses the text of a .map file; `file` names it in errors.
[[nodiscard]] Grid parse_movingai_map(std::string_view text, const std::string& file);
[[nodiscard]] Grid read_movingai_map(const std::filesystem::path& path);
[[nodiscard]] std::string write_movingai_map(const Grid& grid);

struct ScenEntry {
  int line = 0;  // 1-based line in the .scen file
  std::int64_t bucket = 0;
  std::string map;
  std::int64_t width = 0;
  std::int64_t height = 0;
  Coord start;
  Coord goal;
  double optimal_length = 0;
};

// Parses a .scen file's text (syntax only: see check_scen_against).
[[nodiscard]] std::vector<ScenEntry> parse_movingai_scen(std::string_view text, const std::string& file);
[[nodiscard]] std::vector<ScenEntry> read_movingai_scen(const std::filesystem::path& path);
[[nodiscard]] std::string write_movingai_scen(const std::vector<ScenEntry>& entries);

// Checks the first `count` entries against a grid: dimensions, starts and
// goals on the map and free. Throws pshield.scenario.E022, pshield.scen.E002
// or E003 with the line.
void check_scen_against(const std::vector<ScenEntry>& entries, std::size_t count, const Grid& grid,
                        const std::string& file);

// A random instance in MovingAI form: `count` agents with pairwise distinct
// starts and pairwise distinct goals, all in the largest 4-connected
// component, optimal_length the 4-connected shortest path. Deterministic in
// `seed`. Throws pshield.scenario.E005 when the component is too small.
// well_formed: the goals are drawn so that the component without them stays
// connected and every goal keeps a neighbour in it (is_well_formed): agents
// parked on their goals then never cut anyone off from a goal, whatever the
// order of arrival (docs/benchmarks.md, "Sealed off"); a candidate goal that
// would break it is skipped, and E005 says how many goals fit when fewer
// than `count` do. The starts are drawn as without it.
[[nodiscard]] std::vector<ScenEntry> generate_scen(const Grid& grid, const std::string& map_name, std::size_t count,
                                                   std::uint64_t seed, bool well_formed = false);

// Whether the goals of `entries` are well formed on the grid for 4-connected
// agents that stay on their goals: the free cells of the largest component
// that are no goal form one connected region, every goal has a neighbour in
// it, and every start lies in it or on a goal. Then every agent, wherever it
// stands, can reach its goal around the parked agents.
[[nodiscard]] bool is_well_formed(const Grid& grid, const std::vector<ScenEntry>& entries);

}  // namespace pshield
