// Pretraining one agent alone on a 10 x 10 map (issue 4 target: < 10 ms; the
// paper reports 5.5 s): tabular Q-learning with the default settings, and
// the exact forms (docs/algorithms.md).

#include <benchmark/benchmark.h>

#include "pshield/models/scenario_io.hpp"
#include "pshield/runtime/pretrain.hpp"

namespace {

pshield::Scenario open10() {
  std::string rows;
  for (int y = 0; y < 10; ++y) rows += std::string(y ? ", " : "") + "\"..........\"";
  return pshield::parse_scenario(R"({"format": "pshield-scenario/1", "name": "open", "map": {"rows": [)" + rows +
                                     R"(]}, "agents": [{"name": "a", "start": [0, 0], "goal": [9, 9]}]})",
                                 "open.json", ".");
}

void BM_PretrainQLearning10x10(benchmark::State& state) {
  const pshield::Scenario sc = open10();
  const pshield::AgentMdp mdp(sc, 0, false);
  int episodes = 0;
  for (auto _ : state) {
    const auto p = pshield::pretrain_q_learning(mdp, {});
    episodes = p.episodes;
    benchmark::DoNotOptimize(p.q.max(mdp.start()));
  }
  state.counters["episodes"] = episodes;
}
BENCHMARK(BM_PretrainQLearning10x10)->Unit(benchmark::kMillisecond)->Repetitions(10)->ReportAggregatesOnly(true);

void BM_PretrainExact10x10(benchmark::State& state) {
  const pshield::Scenario sc = open10();
  const pshield::AgentMdp mdp(sc, 0, false);
  for (auto _ : state) benchmark::DoNotOptimize(pshield::pretrain_exact(mdp, {}).q.max(mdp.start()));
}
BENCHMARK(BM_PretrainExact10x10)->Unit(benchmark::kMicrosecond)->Repetitions(10)->ReportAggregatesOnly(true);

// The same values by the two other exact forms: BFS distance on the map (the
// form used with --with-obstacles) and plain value iteration.
void BM_PretrainExactByDistance10x10(benchmark::State& state) {
  const pshield::Scenario sc = open10();
  const pshield::AgentMdp mdp(sc, 0, true);
  for (auto _ : state) benchmark::DoNotOptimize(pshield::exact_values_by_distance(mdp, {})->front());
}
BENCHMARK(BM_PretrainExactByDistance10x10)->Unit(benchmark::kMicrosecond)->Repetitions(10)->ReportAggregatesOnly(true);

void BM_PretrainExactByIteration10x10(benchmark::State& state) {
  const pshield::Scenario sc = open10();
  const pshield::AgentMdp mdp(sc, 0, false);
  for (auto _ : state) benchmark::DoNotOptimize(pshield::exact_values_by_iteration(mdp, {}).front());
}
BENCHMARK(BM_PretrainExactByIteration10x10)->Unit(benchmark::kMicrosecond)->Repetitions(10)->ReportAggregatesOnly(true);

}  // namespace
