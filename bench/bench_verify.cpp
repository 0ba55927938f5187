// Verification benchmarks (issue 3):
//   - exhaustive, initial all, 4 agents on an empty 8 x 8 map (the empty-8-8
//     of MovingAI, inline here): about 1.5 x 10^7 joint states and 10^10
//     transitions, one thread and two;
//   - compositional, 1000 agents on Berlin_1_256 (from PSHIELD_MAP_PATH).
// Counters report states/s and transitions/s.

#include <benchmark/benchmark.h>

#include "bench_support.hpp"

#include <filesystem>
#include <fstream>

#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/verify/compositional.hpp"
#include "pshield/verify/exhaustive.hpp"

namespace {

pshield::Scenario empty_8x8(int agents) {
  std::string rows;
  for (int y = 0; y < 8; ++y) rows += std::string(y ? ", " : "") + "\"........\"";
  std::string list;
  for (int i = 0; i < agents; ++i) {
    list += std::string(i ? ", " : "") + R"({"name": "a)" + std::to_string(i) + R"(", "start": [)" +
            std::to_string(2 * i) + R"(, 0], "goal": [)" + std::to_string(7 - 2 * i) + ", 7]}";
  }
  return pshield::parse_scenario(R"({"format": "pshield-scenario/1", "name": "empty-8-8", "map": {"rows": [)" + rows +
                                     R"(]}, "agents": [)" + list + "]}",
                                 "bench.json", ".");
}

void BM_ExhaustiveEmpty8x8AllInitial(benchmark::State& state) {
  const pshield::Shield shield(empty_8x8(static_cast<int>(state.range(0))));
  pshield::ExhaustiveOptions o;
  o.initial = pshield::Initial::all;
  o.threads = static_cast<unsigned>(state.range(1));
  o.skip_complete_layers = state.range(2) != 0;
  pshield::ExhaustiveResult r;
  for (auto _ : state) r = pshield::check_exhaustive(shield, o);
  state.counters["states"] = static_cast<double>(r.states);
  state.counters["transitions"] = static_cast<double>(r.transitions);
  state.counters["enumerated"] = static_cast<double>(r.enumerated);
  state.counters["states_per_s"] =
      benchmark::Counter(static_cast<double>(r.states), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["transitions_per_s"] =
      benchmark::Counter(static_cast<double>(r.transitions), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["enumerated_per_s"] =
      benchmark::Counter(static_cast<double>(r.enumerated), benchmark::Counter::kIsIterationInvariantRate);
  if (r.verdict != pshield::Verdict::certified) state.SkipWithError("not certified");
}
BENCHMARK(BM_ExhaustiveEmpty8x8AllInitial)
    ->Args({3, 1, 1})
    ->Args({3, 1, 0})
    ->Args({4, 1, 1})
    ->Args({4, 2, 1})
    ->Args({4, 1, 0})
    ->Args({4, 2, 0})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

void BM_ExhaustiveEmpty8x8Given(benchmark::State& state) {
  const pshield::Shield shield(empty_8x8(static_cast<int>(state.range(0))));
  pshield::ExhaustiveOptions o;
  o.threads = static_cast<unsigned>(state.range(1));
  pshield::ExhaustiveResult r;
  for (auto _ : state) r = pshield::check_exhaustive(shield, o);
  state.counters["states"] = static_cast<double>(r.states);
  state.counters["transitions"] = static_cast<double>(r.transitions);
  state.counters["enumerated_per_s"] =
      benchmark::Counter(static_cast<double>(r.enumerated), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ExhaustiveEmpty8x8Given)
    ->Args({3, 1})
    ->Args({3, 2})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

void BM_CompositionalBerlin(benchmark::State& state) {
  const auto scenario = pshield::bench::berlin_scenario(state, static_cast<std::size_t>(state.range(0)), "comp");
  if (!scenario) return;
  const pshield::Shield shield(*scenario);
  pshield::CompositionalResult r;
  for (auto _ : state) r = pshield::check_compositional(shield);
  state.counters["configurations"] = static_cast<double>(r.configurations);
  if (r.verdict != pshield::Verdict::certified) state.SkipWithError("not certified");
}
BENCHMARK(BM_CompositionalBerlin)->Arg(1000)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace
