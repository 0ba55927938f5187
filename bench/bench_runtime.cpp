// The runtime issue's performance targets, measured side by side in one run:
//   - BM_OursDecision: one decision of Ours (propose(), the predictive shield
//     and the protocol; the shield's filter is not included) over every
//     agent-step of 20 seeded episodes of a paper scenario, sampled and exact
//     variants in the same run; counters give the median, 90th percentile
//     and mean, and the median of the decisions that solved a game.
//     Targets: median < 50 us at (k_stat, k_dyna) = (7, 2), < 200 us at (7, 4).
//   - BM_BerlinJointStep: 1000 agents of Ours on Berlin_1_256 (from
//     PSHIELD_MAP_PATH): the decisions of one joint step, averaged over a
//     10-step episode, on 1 and 2 threads alternately (the same episodes:
//     the trace does not depend on the threads); Q^tr exact on the empty
//     map (walls 0: each agent plans with the walls at its first decision
//     without progress, OursSettings::walls_after) or with the walls (1:
//     what `--pretrain auto` trains on a map this large). Targets: < 100 ms
//     on one thread, >= 1.6x on two.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "bench_support.hpp"
#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/runtime/ours.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// Times every propose() of the wrapped controller.
class Timed final : public pshield::Controller {
 public:
  explicit Timed(pshield::OursController& inner) : inner_(inner) {}
  [[nodiscard]] std::string_view name() const override { return inner_.name(); }
  void reset(const pshield::Scenario& sc, std::uint64_t seed) override { inner_.reset(sc, seed); }
  [[nodiscard]] pshield::Action propose(std::size_t agent, const pshield::Observation& o) override {
    const std::uint64_t games = inner_.stats().dynamic_triggers + inner_.stats().static_triggers;
    const auto t0 = Clock::now();
    const pshield::Action a = inner_.propose(agent, o);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    all.push_back(us);
    if (inner_.stats().dynamic_triggers + inner_.stats().static_triggers != games) solved.push_back(us);
    return a;
  }
  std::vector<double> all;
  std::vector<double> solved;  // decisions that solved a static or dynamic game

 private:
  pshield::OursController& inner_;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

const char* const kScenarios[] = {"exp1-narrow-corridor.json", "exp2-symmetric.json", "exp3-crowded-passage.json"};

void BM_OursDecision(benchmark::State& state) {
  const pshield::Scenario sc =
      pshield::load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / kScenarios[state.range(0)], {});
  const pshield::Shield shield(sc);
  const pshield::PretrainedFleet fleet = pshield::pretrain_fleet(sc, pshield::PretrainMethod::q_learning, {});
  pshield::OursSettings os;
  os.stat.horizon = static_cast<int>(state.range(1));
  os.dyna.horizon = static_cast<int>(state.range(2));
  os.exact = state.range(3) != 0;
  pshield::OursController ours(shield, fleet, os);
  Timed timed(ours);
  int finished = 0;
  for (auto _ : state) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const auto e = pshield::run_episode(shield, timed, {.seed = seed, .record_trace = false});
      if (e.result.steps) ++finished;
    }
  }
  state.SetLabel(std::string(kScenarios[state.range(0)]) + (os.exact ? " exact" : " sampled"));
  state.counters["median_us"] = quantile(timed.all, 0.5);
  state.counters["p90_us"] = quantile(timed.all, 0.9);
  double sum = 0;
  for (double x : timed.all) sum += x;
  state.counters["mean_us"] = sum / static_cast<double>(std::max<std::size_t>(1, timed.all.size()));
  state.counters["solving_median_us"] = quantile(timed.solved, 0.5);
  state.counters["solving_share"] =
      static_cast<double>(timed.solved.size()) / static_cast<double>(std::max<std::size_t>(1, timed.all.size()));
  state.counters["decisions"] = static_cast<double>(timed.all.size());
  state.counters["finished_of_20"] = finished;
}
void OursArgs(benchmark::internal::Benchmark* b) {
  for (int s = 0; s < 3; ++s) {
    for (int kd : {2, 4}) {
      for (int exact : {0, 1}) b->Args({s, 7, kd, exact});
    }
  }
}
BENCHMARK(BM_OursDecision)->Apply(OursArgs)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_BerlinJointStep(benchmark::State& state) {
  const auto agents = static_cast<std::size_t>(state.range(0));
  const int steps = 10;
  const auto scenario = pshield::bench::berlin_scenario(state, agents, "runtime",
                                                        R"(, "episode": {"max_steps": )" + std::to_string(steps) + "}");
  if (!scenario) return;
  const pshield::Scenario& sc = *scenario;
  const pshield::Shield shield(sc);
  pshield::PretrainSettings pre;
  pre.with_obstacles = state.range(2) != 0;
  const pshield::PretrainedFleet fleet = pshield::pretrain_fleet(sc, pshield::PretrainMethod::exact, pre);
  pshield::OursSettings os;
  os.exact = state.range(1) != 0;
  pshield::OursController ours(shield, fleet, os);
  std::vector<double> one;
  std::vector<double> two;
  std::uint64_t collisions = 0;
  for (auto _ : state) {
    for (int threads : {1, 2}) {
      const auto e = pshield::run_episode(shield, ours, {.seed = 1, .record_trace = false, .threads = threads});
      (threads == 1 ? one : two).push_back(e.result.decision_seconds * 1e3 / steps);
      collisions += e.result.collisions;
    }
  }
  state.SetLabel(std::string(os.exact ? "exact" : "sampled") +
                 (pre.with_obstacles ? ", Q^tr with the walls" : ", Q^tr on the empty map"));
  const double m1 = quantile(one, 0.5);
  const double m2 = quantile(two, 0.5);
  state.counters["step_ms_1_thread"] = m1;
  state.counters["step_ms_2_threads"] = m2;
  state.counters["speedup"] = m2 > 0 ? m1 / m2 : 0;
  state.counters["collisions"] = static_cast<double>(collisions);
  state.counters["pretrain_s"] = fleet.seconds;
}
BENCHMARK(BM_BerlinJointStep)
    ->Args({1000, 0, 0})
    ->Args({1000, 1, 0})
    ->Args({1000, 0, 1})
    ->Args({1000, 1, 1})
    ->Iterations(5)
    ->Unit(benchmark::kSecond);

}  // namespace
