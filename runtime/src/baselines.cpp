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

std::size_t argmax_random_ties(std::span<const float> values, Rng& rng, float tolerance) {
  const float best = *std::max_element(values.begin(), values.end());
  std::size_t ties = 0;
  for (float v : values) ties += v >= best - tolerance ? 1 : 0;
  std::size_t pick = ties > 1 ? rng.below(ties) : 0;
  for (std::size_t a = 0; a < values.size(); ++a) {
    if (values[a] >= best - tolerance && pick-- == 0) return a;
  }
  return 0;
}

void DynaQController::reset(const Scenario& scenario, std::uint64_t seed) {
  scenario_ = &scenario;
  mis_.reset(scenario, seed);
  rngs_.clear();
  for (std::size_t i = 0; i < scenario.agents().size(); ++i) rngs_.emplace_back(stream_seed(seed, i));
  replans_ = 0;
}

Action DynaQController::propose(std::size_t agent, const Observation& o) {
  const AgentMdp& mdp = fleet_.mdps[agent];
  const QTable& q = fleet_.tables[agent].q;
  Rng& rng = rngs_[agent];
  const std::size_t s = mis_.known_state(agent, o);
  const Grid& g = scenario_->grid();
  // The shield's own worst case: every cell within one step of a neighbour
  // that the deployed shield forbids because of it.
  std::vector<Cell> others;
  for (const Neighbour& n : o.neighbours) {
    const Coord p = g.coord(n.cell);
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const Coord c{p.x + dx, p.y + dy};
        if (g.is_free(c) && shield_.forbids(n, g.index(c))) others.push_back(g.index(c));
      }
    }
  }
  std::sort(others.begin(), others.end());
  others.erase(std::unique(others.begin(), others.end()), others.end());
  const StaticFrameProblem problem(*scenario_, agent, mdp, q, s, o, others, settings_);
  std::vector<float> row(mdp.action_count());
  auto greedy = [&](std::size_t state) {
    for (std::size_t a = 0; a < row.size(); ++a) row[a] = q.at(state, a);
    return argmax_random_ties(row, rng);
  };
  // Is the greedy rollout of Q^tr safe for k steps under the static model?
  Cell c = o.self;
  bool safe = true;
  const std::size_t first = greedy(s);
  std::size_t a = first;
  for (int t = 0; t < settings_.horizon && safe; ++t) {
    const auto out = problem.step(c, a);
    if (!out.terminal && out.next == c) safe = false;  // a static constraint stopped it
    if (out.terminal) break;
    c = out.next;
    a = q.argmax(mdp.state(c, static_cast<std::uint32_t>(s / g.cell_count())));
  }
  if (safe) return mdp.action(first);
  ++replans_;
  const FrameQ local = problem.solve_sampled(rng);
  if (explore_ > 0 && rng.unit() < explore_) return mdp.action(rng.below(row.size()));
  for (std::size_t b = 0; b < row.size(); ++b) row[b] = local.at(o.self, b);
  return mdp.action(argmax_random_ties(row, rng));
}

}  // namespace pshield
