#pragma once
// What several benchmarks share: Berlin_1_256 from PSHIELD_MAP_PATH with a
// generated .scen of n agents (seed 1).

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"

namespace pshield::bench {

// The scenario, or nullopt after marking the benchmark skipped when the map
// is not on the search path. `extra` is appended to the scenario's JSON
// object (for example `, "episode": {"max_steps": 10}`).
inline std::optional<Scenario> berlin_scenario(benchmark::State& state, std::size_t agents, const std::string& tag,
                                               const std::string& extra = "") {
  std::optional<std::filesystem::path> map;
  for (const auto& d : MapSearchPath::from_environment().dirs()) {
    // Absolute: the scenario written below lives in a temporary folder, and
    // PSHIELD_MAP_PATH may be relative (data/movingai from the repository root).
    if (std::filesystem::exists(d / "Berlin_1_256.map")) map = std::filesystem::absolute(d / "Berlin_1_256.map");
  }
  if (!map) {
    state.SkipWithError("Berlin_1_256.map not found: set PSHIELD_MAP_PATH (it ships in data/movingai)");
    return std::nullopt;
  }
  const auto dir = std::filesystem::temp_directory_path() / ("pshield_bench_" + tag);
  std::filesystem::create_directories(dir);
  const Grid grid = read_movingai_map(*map);
  std::ofstream(dir / "a.scen") << write_movingai_scen(generate_scen(grid, "Berlin_1_256.map", agents, 1));
  std::ofstream(dir / "s.json") << R"({"format": "pshield-scenario/1", "name": "berlin", "map": {"file": ")"
                                << map->string() << R"("}, "agents_from": {"scen": "a.scen", "count": )" << agents
                                << "}" << extra << "}";
  return load_scenario(dir / "s.json", {});
}

}  // namespace pshield::bench
