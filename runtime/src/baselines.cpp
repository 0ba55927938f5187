#include "pshield/runtime/baselines.hpp"

#include <algorithm>
#include <atomic>
#include <thread>

namespace pshield {

PretrainedFleet pretrain_fleet(const Scenario& scenario, PretrainMethod method, const PretrainSettings& settings,
                               int threads, const std::function<void(std::size_t, std::size_t)>& progress) {
  PretrainedFleet fleet;
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = scenario.agents().size();
  for (std::size_t i = 0; i < n; ++i) fleet.mdps.emplace_back(scenario, i, settings.with_obstacles);
  // Agents learn alone, so they train independently: any number of threads
  // gives the same tables (each agent's stream comes from the user's seed).
  std::vector<std::optional<Pretrained>> tables(n);
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  const auto caller = std::this_thread::get_id();
  auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      PretrainSettings s = settings;
      s.seed = settings.seed + i;
      tables[i] =
          method == PretrainMethod::exact ? pretrain_exact(fleet.mdps[i], s) : pretrain_q_learning(fleet.mdps[i], s);
      ++done;
      if (progress && std::this_thread::get_id() == caller) progress(done.load(), n);
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < std::clamp(threads, 1, 256); ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (auto& t : tables) fleet.tables.push_back(std::move(*t));
  fleet.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return fleet;
}

void MisController::reset(const Scenario& scenario, std::uint64_t /*seed*/) {
  scenario_ = &scenario;
  coins_left_.assign(scenario.agents().size(), 0);
  for (std::size_t i = 0; i < scenario.agents().size(); ++i) {
    const std::size_t s = fleet_.mdps[i].start();
    coins_left_[i] = static_cast<std::uint32_t>(s / scenario.grid().cell_count());
  }
}

std::size_t MisController::known_state(std::size_t agent, const Observation& o) {
  const AgentMdp& mdp = fleet_.mdps[agent];
  // An agent knows which of its coins it has taken: the ones on cells it has
  // stood on, and the ones it sees gone.
  if (const auto* task = std::get_if<CoinTask>(&scenario_->agents()[agent].task)) {
    std::size_t k = 0;
    for (std::size_t c = 0; c < scenario_->coins().size(); ++c) {
      if (scenario_->coins()[c].colour != task->colour) continue;
      if (scenario_->coins()[c].cell == o.self || o.coin_believed[c] == 0) coins_left_[agent] &= ~(1U << k);
      ++k;
    }
  }
  return mdp.state(o.self, coins_left_[agent]);
}

Action MisController::propose(std::size_t agent, const Observation& o) {
  const std::size_t s = known_state(agent, o);
  return fleet_.mdps[agent].action(fleet_.tables[agent].q.argmax(s));
}

void DynaQController::reset(const Scenario& scenario, std::uint64_t seed) {
  scenario_ = &scenario;
  mis_.reset(scenario, seed);
  rng_.seed(seed);
  replans_ = 0;
}

Action DynaQController::propose(std::size_t agent, const Observation& o) {
  const AgentMdp& mdp = fleet_.mdps[agent];
  const QTable& q = fleet_.tables[agent].q;
  const std::size_t s = mis_.known_state(agent, o);
  std::vector<Cell> others;
  for (const Neighbour& n : o.neighbours) others.push_back(n.cell);
  const StaticFrameProblem problem(*scenario_, agent, mdp, q, s, o, others, settings_);
  // Is the greedy rollout of Q^tr safe for k steps under the static model?
  Cell c = o.self;
  bool safe = true;
  for (int t = 0; t < settings_.horizon && safe; ++t) {
    const std::size_t a = q.argmax(mdp.state(c, static_cast<std::uint32_t>(s / scenario_->grid().cell_count())));
    const auto out = problem.step(c, a);
    if (!out.terminal && out.next == c) safe = false;  // a static constraint stopped it
    if (out.terminal) break;
    c = out.next;
  }
  if (safe) return mdp.action(q.argmax(s));
  ++replans_;
  const FrameQ local = problem.solve_sampled(rng_);
  return mdp.action(local.argmax(o.self));
}

}  // namespace pshield
