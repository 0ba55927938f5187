#include "pshield/runtime/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <variant>

namespace pshield {

void RandomController::reset(const Scenario& scenario, std::uint64_t seed) {
  motion_.clear();
  for (const auto& a : scenario.agents()) motion_.push_back(a.motion);
  rng_.seed(seed);
}

Action RandomController::propose(std::size_t agent, const Observation& /*observation*/) {
  const auto moves = motion_[agent].moves();
  const std::size_t k = rng_.below(moves.size() + 1);
  return k == moves.size() ? Action::stay : moves[k];
}

void GreedyController::reset(const Scenario& scenario, std::uint64_t seed) {
  scenario_ = &scenario;
  rng_.seed(seed);
  distance_.assign(scenario.agents().size(), {});
  targets_.assign(scenario.agents().size(), {});
  for (std::size_t i = 0; i < scenario.agents().size(); ++i) {
    const AgentSpec& a = scenario.agents()[i];
    if (const auto* g = std::get_if<GoalTask>(&a.task)) {
      targets_[i].push_back(g->goal);
    } else {
      for (const auto& c : scenario.coins()) {
        if (c.colour == std::get<CoinTask>(a.task).colour) targets_[i].push_back(c.cell);
      }
    }
    for (Cell t : targets_[i]) distance_[i].push_back(bfs_distances(scenario.grid(), a.motion, t));
  }
}

Action GreedyController::propose(std::size_t agent, const Observation& o) {
  const AgentSpec& a = scenario_->agents()[agent];
  // The nearest target the agent still believes there (a goal always is).
  std::size_t best_target = 0;
  std::int32_t best = INT32_MAX;
  for (std::size_t k = 0; k < targets_[agent].size(); ++k) {
    if (std::holds_alternative<CoinTask>(a.task)) {
      const auto coin = scenario_->coin_at(targets_[agent][k]);
      if (coin && o.coin_believed[*coin] == 0) continue;
    }
    const std::int32_t d = distance_[agent][k][o.self];
    if (d >= 0 && d < best) {
      best = d;
      best_target = k;
    }
  }
  if (best == INT32_MAX || best == 0) return Action::stay;
  std::vector<Action> downhill;
  for (Action m : a.motion.moves()) {
    const auto t = a.motion.step(scenario_->grid(), o.self, m);
    if (t && distance_[agent][best_target][*t] == best - 1) downhill.push_back(m);
  }
  if (downhill.empty()) return Action::stay;
  return downhill[rng_.below(downhill.size())];
}

namespace {

nlohmann::ordered_json xy(const Grid& g, Cell c) {
  const Coord p = g.coord(c);
  return nlohmann::ordered_json::array({p.x, p.y});
}

}  // namespace

bool agent_active(const Scenario& scenario, const JointState& s, std::size_t i) {
  return s.on_grid[i] != 0 && !agent_done(scenario, s, i);
}

Action deployed_action(const Shield& shield, const Observation& o, Action proposal, bool shielded_controller) {
  return shielded_controller && shield.scenario().agents()[o.agent].shielded ? shield.filter(o, proposal) : proposal;
}

namespace {

template <typename Observe>
ShieldedStep shielded_step_with(const Shield& shield, const JointState& s, std::span<const Action> proposals,
                                bool shielded_controller, Observe&& observe) {
  const Scenario& sc = shield.scenario();
  const std::size_t n = sc.agents().size();
  ShieldedStep out;
  out.actions.assign(n, Action::stay);
  out.active.assign(n, 0);
  out.intervened.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!agent_active(sc, s, i)) continue;
    out.active[i] = 1;
    out.actions[i] = deployed_action(shield, observe(i), proposals[i], shielded_controller);
    out.intervened[i] = out.actions[i] != proposals[i] ? 1 : 0;
  }
  out.world = step(sc, s, out.actions);
  return out;
}

}  // namespace

ShieldedStep shielded_step(const Shield& shield, const JointState& s, std::span<const Action> proposals,
                           ObservationBuffer& buf, bool shielded_controller) {
  return shielded_step_with(shield, s, proposals, shielded_controller,
                            [&](std::size_t i) { return shield.observe(i, s, buf); });
}

ShieldedStep shielded_step(const Shield& shield, const JointState& s, std::span<const Action> proposals,
                           std::span<const Observation> observations, bool shielded_controller) {
  return shielded_step_with(shield, s, proposals, shielded_controller, [&](std::size_t i) {
    if (observations[i].agent != i) throw std::logic_error("shielded_step: an observation of another agent");
    return observations[i];
  });
}

Episode run_episode(const Shield& shield, Controller& controller, const EpisodeOptions& options) {
  const Scenario& sc = shield.scenario();
  const Grid& g = sc.grid();
  const std::size_t n = sc.agents().size();
  controller.reset(sc, options.seed);
  Episode ep;
  EpisodeResult& res = ep.result;
  JointState s = initial_state(sc);
  ObservationBuffer buf;
  nlohmann::ordered_json steps = nlohmann::ordered_json::array();
  std::vector<Action> proposals(n);
  std::vector<Action> actions(n);
  int t = 0;
  auto all_done = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      if (agent_active(sc, s, i)) return false;
    }
    return true;
  };
  const bool shielded = controller.shielded();
  res.shielded = shielded;
  const int threads = controller.concurrent() ? std::clamp(options.threads, 1, 256) : 1;
  std::vector<std::uint8_t> activated(n, 0);
  // The decisions of agents [lo, hi): each one's observation, proposal and
  // shielded action, with per-range counters summed afterwards.
  struct Counts {
    std::uint64_t agent_steps = 0, interventions = 0, activations = 0;
  };
  auto decide = [&](std::size_t lo, std::size_t hi, ObservationBuffer& b) {
    Counts k;
    for (std::size_t i = lo; i < hi; ++i) {
      proposals[i] = actions[i] = Action::stay;
      activated[i] = 0;
      if (!agent_active(sc, s, i)) continue;
      ++k.agent_steps;
      const Observation o = shield.observe(i, s, b);
      proposals[i] = controller.propose(i, o);
      actions[i] = deployed_action(shield, o, proposals[i], shielded);
      if (actions[i] != proposals[i]) ++k.interventions;
      if (controller.protocol_activated(i)) {
        activated[i] = 1;
        ++k.activations;
      }
    }
    return k;
  };
  std::vector<ObservationBuffer> buffers(static_cast<std::size_t>(threads));
  for (; t < sc.episode().max_steps && !all_done(); ++t) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Counts> counts(static_cast<std::size_t>(threads));
    if (threads == 1) {
      counts[0] = decide(0, n, buf);
    } else {
      std::vector<std::thread> pool;
      const std::size_t chunk = (n + static_cast<std::size_t>(threads) - 1) / static_cast<std::size_t>(threads);
      for (std::size_t w = 1; w < static_cast<std::size_t>(threads); ++w) {
        pool.emplace_back(
            [&, w] { counts[w] = decide(std::min(n, w * chunk), std::min(n, (w + 1) * chunk), buffers[w]); });
      }
      counts[0] = decide(0, std::min(n, chunk), buffers[0]);
      for (auto& th : pool) th.join();
    }
    for (const Counts& k : counts) {
      res.agent_steps += k.agent_steps;
      res.interventions += k.interventions;
      res.protocol_activations += k.activations;
    }
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.decision_seconds += dt;
    res.max_step_seconds = std::max(res.max_step_seconds, dt);
    const StepResult r = step(sc, s, actions);
    res.collisions += r.conflicts.size();
    for (const auto& e : r.events) {
      if (e.kind == StepEvent::Kind::obstacle || e.kind == StepEvent::Kind::wrong_coin) ++res.unsafe_moves;
    }
    for (double x : r.rewards) res.total_return += x;
    if (options.record_trace) {
      nlohmann::ordered_json step;
      step["t"] = t;
      nlohmann::ordered_json pos = nlohmann::ordered_json::array();
      for (Cell c : s.positions) pos.push_back(xy(g, c));
      step["positions"] = pos;
      nlohmann::ordered_json props = nlohmann::ordered_json::array();
      nlohmann::ordered_json acts = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < n; ++i) {
        props.push_back(to_string(proposals[i]));
        acts.push_back(to_string(actions[i]));
      }
      step["proposals"] = props;
      step["actions"] = acts;
      step["rewards"] = r.rewards;
      nlohmann::ordered_json events = nlohmann::ordered_json::array();
      for (const auto& e : r.events) {
        events.push_back({{"kind", to_string(e.kind)}, {"agent", sc.agents()[e.agent].name}, {"cell", xy(g, e.cell)}});
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (actions[i] != proposals[i]) {
          events.push_back(
              {{"kind", "shield_intervention"}, {"agent", sc.agents()[i].name}, {"cell", xy(g, s.positions[i])}});
        }
        if (activated[i] != 0) {
          events.push_back(
              {{"kind", "protocol_activation"}, {"agent", sc.agents()[i].name}, {"cell", xy(g, s.positions[i])}});
        }
      }
      step["events"] = events;
      steps.push_back(step);
    }
    s = r.next;
  }
  if (all_done()) res.steps = t;
  res.success.resize(n);
  for (std::size_t i = 0; i < n; ++i) res.success[i] = agent_done(sc, s, i);
  res.final_cells = s.positions;
  res.sealed = sealed_off(sc, res.final_cells, res.success);
  if (options.record_trace) {
    nlohmann::ordered_json final_pos = nlohmann::ordered_json::array();
    for (Cell c : s.positions) final_pos.push_back(xy(g, c));
    nlohmann::ordered_json names = nlohmann::ordered_json::array();
    for (const auto& a : sc.agents()) names.push_back(a.name);
    ep.trace = {{"format", "pshield-trace/1"},
                {"scenario", sc.name()},
                {"controller", controller.name()},
                {"shielded", shielded},
                {"seed", options.seed},
                {"agents", names},
                {"steps", steps},
                {"final_positions", final_pos},
                {"return", res.total_return},
                {"episode_steps", res.steps ? nlohmann::ordered_json(*res.steps) : nlohmann::ordered_json(nullptr)}};
  }
  return ep;
}

std::vector<bool> sealed_off(const Scenario& scenario, std::span<const Cell> final_cells,
                             const std::vector<bool>& done) {
  const std::size_t n = scenario.agents().size();
  std::vector<bool> sealed(n, false);
  if (scenario.episode().on_done != OnDone::stay || final_cells.size() != n || done.size() != n) return sealed;
  const Grid& g = scenario.grid();
  std::vector<std::uint8_t> parked(g.cell_count(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (done[i]) parked[final_cells[i]] = 1;
  }
  // The components of the map without the parked cells, per motion model
  // (moves are reversible, so reachability is symmetric).
  std::vector<std::pair<MotionModel, Components>> components;
  for (std::size_t i = 0; i < n; ++i) {
    const auto* goal = std::get_if<GoalTask>(&scenario.agents()[i].task);
    if (done[i] || goal == nullptr) continue;
    const MotionModel m = scenario.agents()[i].motion;
    auto at = std::find_if(components.begin(), components.end(), [&](const auto& c) { return c.first == m; });
    if (at == components.end()) at = components.emplace(at, m, connected_components(g, m, parked));
    sealed[i] = !at->second.connected(final_cells[i], goal->goal);
  }
  return sealed;
}

}  // namespace pshield
