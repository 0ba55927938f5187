#include "pshield/runtime/iql.hpp"

#include <algorithm>
#include <chrono>
#include "pshield/models/rng.hpp"

namespace pshield {

std::string iql_key(const Scenario& scenario, const Observation& o, std::size_t state) {
  const Grid& g = scenario.grid();
  const Coord me = g.coord(o.self);
  std::vector<std::pair<std::int32_t, std::int32_t>> rel;
  rel.reserve(o.neighbours.size());
  for (const Neighbour& n : o.neighbours) {
    const Coord p = g.coord(n.cell);
    rel.emplace_back(static_cast<std::int32_t>(p.x - me.x), static_cast<std::int32_t>(p.y - me.y));
  }
  std::sort(rel.begin(), rel.end());
  std::string key(sizeof(std::uint64_t) + rel.size() * 2 * sizeof(std::int32_t), '\0');
  const auto s = static_cast<std::uint64_t>(state);
  std::copy_n(reinterpret_cast<const char*>(&s), sizeof s, key.data());
  for (std::size_t k = 0; k < rel.size(); ++k) {
    std::copy_n(reinterpret_cast<const char*>(&rel[k].first), sizeof(std::int32_t),
                key.data() + sizeof s + k * 2 * sizeof(std::int32_t));
    std::copy_n(reinterpret_cast<const char*>(&rel[k].second), sizeof(std::int32_t),
                key.data() + sizeof s + (k * 2 + 1) * sizeof(std::int32_t));
  }
  return key;
}

namespace {

// The agent's MDP state from the joint state (it knows its own coins).
std::size_t own_state(const Scenario& sc, const AgentMdp& mdp, const JointState& s, std::size_t i) {
  std::uint32_t coins = 0;
  if (const auto* task = std::get_if<CoinTask>(&sc.agents()[i].task)) {
    std::size_t k = 0;
    for (std::size_t c = 0; c < sc.coins().size(); ++c) {
      if (sc.coins()[c].colour != task->colour) continue;
      if (s.coin_present[c] != 0) coins |= 1U << k;
      ++k;
    }
  }
  return mdp.state(s.positions[i], coins);
}

}  // namespace

IqlPolicy train_iql(const Shield& shield, const IqlSettings& settings,
                    const std::function<void(std::size_t, std::size_t)>& progress) {
  const Scenario& sc = shield.scenario();
  const std::size_t n = sc.agents().size();
  IqlPolicy policy;
  policy.tables.resize(n);
  std::vector<AgentMdp> mdps;
  for (std::size_t i = 0; i < n; ++i) mdps.emplace_back(sc, i, true);
  const auto t0 = std::chrono::steady_clock::now();
  Rng rng(settings.seed);
  const int max_steps = settings.max_steps > 0 ? settings.max_steps : sc.episode().max_steps;
  ObservationBuffer buf;
  std::vector<std::string> keys(n);
  std::vector<std::size_t> chosen(n);
  std::vector<Action> actions(n);
  std::vector<std::uint8_t> active(n);
  auto table_of = [&](std::size_t i, const std::string& key) -> std::vector<float>& {
    auto [it, fresh] = policy.tables[i].try_emplace(key);
    if (fresh) it->second.assign(mdps[i].action_count(), 0.0F);
    return it->second;
  };
  for (int e = 0; e < settings.episodes; ++e) {
    const double frac = settings.episodes > 1 ? static_cast<double>(e) / (settings.episodes - 1) : 1.0;
    const double eps = settings.epsilon_start + (settings.epsilon_end - settings.epsilon_start) * frac;
    JointState s = initial_state(sc);
    for (int t = 0; t < max_steps; ++t) {
      bool any = false;
      for (std::size_t i = 0; i < n; ++i) {
        actions[i] = Action::stay;
        active[i] = static_cast<std::uint8_t>(s.on_grid[i] != 0 && !agent_done(sc, s, i));
        if (active[i] == 0) continue;
        any = true;
        const Observation o = shield.observe(i, s, buf);
        keys[i] = iql_key(sc, o, own_state(sc, mdps[i], s, i));
        const std::vector<float>& q = table_of(i, keys[i]);
        chosen[i] = rng.unit() < eps ? rng.below(q.size())
                                     : static_cast<std::size_t>(std::max_element(q.begin(), q.end()) - q.begin());
        actions[i] = mdps[i].action(chosen[i]);
      }
      if (!any) break;
      const StepResult r = step(sc, s, actions);  // no shield: collisions are penalised, not prevented
      policy.training_collisions += r.conflicts.size();
      for (std::size_t i = 0; i < n; ++i) {
        if (active[i] == 0) continue;
        double next = 0;
        if (r.next.on_grid[i] != 0 && !agent_done(sc, r.next, i)) {
          const Observation o = shield.observe(i, r.next, buf);
          const std::vector<float>& q = table_of(i, iql_key(sc, o, own_state(sc, mdps[i], r.next, i)));
          next = *std::max_element(q.begin(), q.end());
        }
        float& q = table_of(i, keys[i])[chosen[i]];
        q += static_cast<float>(settings.alpha * (r.rewards[i] + settings.gamma * next - q));
      }
      s = r.next;
    }
    policy.episodes = e + 1;
    if (progress) progress(static_cast<std::size_t>(e + 1), static_cast<std::size_t>(settings.episodes));
  }
  policy.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return policy;
}

IqlController::IqlController(const Shield& shield, const IqlPolicy& policy) : shield_(shield), policy_(policy) {
  for (std::size_t i = 0; i < shield.scenario().agents().size(); ++i) {
    mdps_only_.mdps.emplace_back(shield.scenario(), i, true);
  }
}

void IqlController::reset(const Scenario& scenario, std::uint64_t seed) {
  known_.reset(scenario, seed);
  unseen_ = 0;
}

Action IqlController::propose(std::size_t agent, const Observation& o) {
  const Scenario& sc = shield_.scenario();
  const std::size_t state = known_.known_state(agent, o);
  const auto& table = policy_.tables[agent];
  const auto it = table.find(iql_key(sc, o, state));
  const AgentMdp& mdp = mdps_only_.mdps[agent];
  if (it == table.end()) {
    ++unseen_;
    return mdp.action(0);  // an observation never met in training: the table's default, its first move
  }
  const auto& q = it->second;
  return mdp.action(static_cast<std::size_t>(std::max_element(q.begin(), q.end()) - q.begin()));
}

}  // namespace pshield
