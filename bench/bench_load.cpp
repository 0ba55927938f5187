// Loading and validating scenarios. The headline figure (issue 2): Berlin_1_256
// with 1000 agents from a .scen, parsed and fully validated, median of
// repeated runs. The maps come from PSHIELD_MAP_PATH.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"

namespace {

namespace fs = std::filesystem;

std::optional<fs::path> find_map(const std::string& name) {
  for (const auto& d : pshield::MapSearchPath::from_environment().dirs()) {
    if (fs::exists(d / name)) return fs::absolute(d / name);  // the scenario below is in a temporary folder
  }
  return std::nullopt;
}

// A scenario folder holding a generated .scen of `agents` agents for `map`.
std::optional<fs::path> make_scenario(const std::string& map, std::size_t agents) {
  const auto map_path = find_map(map);
  if (!map_path) return std::nullopt;
  const fs::path dir = fs::temp_directory_path() / ("pshield_bench_" + std::to_string(agents));
  fs::create_directories(dir);
  const pshield::Grid grid = pshield::read_movingai_map(*map_path);
  std::ofstream(dir / "agents.scen") << pshield::write_movingai_scen(pshield::generate_scen(grid, map, agents, 1));
  std::ofstream(dir / "scenario.json") << R"({"format": "pshield-scenario/1", "name": "bench", "map": {"file": ")"
                                       << map_path->string()
                                       << R"("}, "agents_from": {"scen": "agents.scen", "count": )" << agents << "}}\n";
  return dir / "scenario.json";
}

void BM_LoadScenarioBerlin(benchmark::State& state) {
  const auto agents = static_cast<std::size_t>(state.range(0));
  const auto file = make_scenario("Berlin_1_256.map", agents);
  if (!file) {
    state.SkipWithError("Berlin_1_256.map not found: set PSHIELD_MAP_PATH (it ships in data/movingai)");
    return;
  }
  for (auto _ : state) {
    const pshield::Scenario s = pshield::load_scenario(*file, pshield::MapSearchPath{});
    benchmark::DoNotOptimize(s.agents().data());
  }
  state.counters["agents"] = static_cast<double>(agents);
}
BENCHMARK(BM_LoadScenarioBerlin)
    ->Arg(200)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(15)
    ->ReportAggregatesOnly(true);

void BM_ParseMovingAiMapBerlin(benchmark::State& state) {
  const auto map = find_map("Berlin_1_256.map");
  if (!map) {
    state.SkipWithError("Berlin_1_256.map not found: set PSHIELD_MAP_PATH (it ships in data/movingai)");
    return;
  }
  const std::string text = pshield::read_input_file(*map);
  for (auto _ : state) benchmark::DoNotOptimize(pshield::parse_movingai_map(text, "Berlin_1_256.map").free_count());
}
BENCHMARK(BM_ParseMovingAiMapBerlin)->Unit(benchmark::kMicrosecond);

void BM_LoadInlineExample(benchmark::State& state) {
  const fs::path file = fs::path(PSHIELD_EXAMPLES_DIR) / "exp3-crowded-passage.json";
  for (auto _ : state) {
    const pshield::Scenario s = pshield::load_scenario(file, pshield::MapSearchPath{});
    benchmark::DoNotOptimize(s.coins().data());
  }
}
BENCHMARK(BM_LoadInlineExample)->Unit(benchmark::kMicrosecond);

// parse_json_text on an array of n small objects (a long trace or policy has
// this shape): linear in n. The callback parser it replaced was quadratic
// (it rescanned the array after every object): about 6 s at n = 1e5.
void BM_ParseJsonArrayOfObjects(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::string text = "[";
  for (std::size_t i = 0; i < n; ++i) {
    text += (i == 0 ? "" : ",");
    text += R"({"positions": [[1, 2], [3, 4]], "actions": ["up", "stay"], "t": )" + std::to_string(i) + "}";
  }
  text += "]";
  for (auto _ : state) benchmark::DoNotOptimize(pshield::parse_json_text(text, "bench.json").size());
  state.SetComplexityN(static_cast<std::int64_t>(n));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseJsonArrayOfObjects)
    ->RangeMultiplier(4)
    ->Range(1 << 12, 1 << 18)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

}  // namespace

BENCHMARK_MAIN();
