#include "pshield/runtime/pretrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include "pshield/models/rng.hpp"

#include "pshield/models/error.hpp"

namespace pshield {

AgentMdp::AgentMdp(const Scenario& scenario, std::size_t agent, bool with_obstacles)
    : scenario_(&scenario),
      agent_(agent),
      with_obstacles_(with_obstacles),
      cells_(scenario.grid().cell_count()),
      motion_(scenario.agents()[agent].motion) {
  const AgentSpec& a = scenario.agents()[agent];
  const auto actions = scenario.policy_actions(agent);  // under "with_stay", stay is the last
  moves_.assign(actions.begin(), actions.end());
  if (const auto* g = std::get_if<GoalTask>(&a.task)) {
    goal_ = g->goal;
  } else {
    for (const auto& c : scenario.coins()) {
      if (c.colour == std::get<CoinTask>(a.task).colour) own_coins_.push_back(c.cell);
    }
    if (own_coins_.size() > 16) {
      throw Error(errc::out_of_range, {},
                  "agent \"" + a.name + "\" has more than 16 coins; tabular pretraining keeps a bit per coin");
    }
  }
}

std::size_t AgentMdp::start() const noexcept {
  return state(scenario_->agents()[agent_].start, static_cast<std::uint32_t>((1U << own_coins_.size()) - 1));
}

bool AgentMdp::terminal(std::size_t s) const noexcept {
  if (goal_) return cell_of(s) == *goal_;
  return s / cells_ == 0;
}

std::optional<Cell> AgentMdp::move(Cell p, std::size_t a) const noexcept {
  return move(scenario_->grid().coord(p), a);
}

AgentMdp::Outcome AgentMdp::step(std::size_t s, std::size_t a) const noexcept {
  const Rewards& r = scenario_->rewards();
  const Cell p = cell_of(s);
  auto coins = static_cast<std::uint32_t>(s / cells_);
  // On the empty training map only the border stops a move; with obstacles
  // the motion model's own rule applies.
  const std::optional<Cell> t = move(p, a);
  double reward = r.step;
  if (!t) return {s, reward + r.obstacle};
  if (goal_ && *t == *goal_) reward += r.goal;
  for (std::size_t k = 0; k < own_coins_.size(); ++k) {
    if (own_coins_[k] == *t && (coins >> k & 1U) != 0) {
      coins &= ~(1U << k);
      reward += r.coin;
    }
  }
  return {state(*t, coins), reward};
}

QTable::QTable(const AgentMdp& mdp, std::vector<float> values, double gamma)
    : actions_(mdp.action_count()), mdp_(mdp), values_(std::move(values)), gamma_(gamma) {}

QTable::QTable(const AgentMdp& mdp, Cell goal, std::vector<float> by_distance, double gamma)
    : actions_(mdp.action_count()), mdp_(mdp), goal_(goal), by_distance_(std::move(by_distance)), gamma_(gamma) {}

float QTable::value(std::size_t s) const noexcept {
  if (!goal_) return values_[s];
  const Grid& g = mdp_->scenario().grid();
  const MotionModel m = mdp_->scenario().agents()[mdp_->agent()].motion;
  return by_distance_[static_cast<std::size_t>(m.distance(g.coord(mdp_->cell_of(s)), g.coord(*goal_)))];
}

float QTable::at(std::size_t s, std::size_t a) const noexcept {
  if (!mdp_) return q_[s * actions_ + a];
  const auto [next, reward] = mdp_->step(s, a);
  return static_cast<float>(reward + (mdp_->terminal(next) ? 0.0 : gamma_ * value(next)));
}

float QTable::max(std::size_t s) const noexcept {
  if (mdp_) {
    float best = at(s, 0);
    for (std::size_t a = 1; a < actions_; ++a) best = std::max(best, at(s, a));
    return best;
  }
  return *std::max_element(q_.begin() + static_cast<std::ptrdiff_t>(s * actions_),
                           q_.begin() + static_cast<std::ptrdiff_t>((s + 1) * actions_));
}

std::size_t QTable::argmax(std::size_t s) const noexcept {
  if (mdp_) {
    std::size_t best = 0;
    float v = at(s, 0);
    for (std::size_t a = 1; a < actions_; ++a) {
      const float w = at(s, a);
      if (w > v) {
        v = w;
        best = a;
      }
    }
    return best;
  }
  const auto b = q_.begin() + static_cast<std::ptrdiff_t>(s * actions_);
  return static_cast<std::size_t>(std::max_element(b, b + static_cast<std::ptrdiff_t>(actions_)) - b);
}

std::size_t SampleModel::size() const {
  return static_cast<std::size_t>(
      std::count_if(seen_.begin(), seen_.end(), [](std::size_t v) { return v != kUnseen; }));
}

Pretrained pretrain_q_learning(const AgentMdp& mdp, const PretrainSettings& settings) {
  Pretrained out{QTable(mdp.state_count(), mdp.action_count()), SampleModel(mdp.state_count(), mdp.action_count()), 0,
                 false};
  Rng rng(settings.seed);
  const int max_steps = settings.max_steps > 0 ? settings.max_steps : static_cast<int>(4 * mdp.state_count());
  const std::size_t S = mdp.state_count();
  const std::size_t A = mdp.action_count();
  // The MDP is deterministic: every transition and every state's
  // terminality is computed once up front rather than on every step (the
  // same function, so the same values), unless the table would be large
  // (then they are computed as they are needed).
  const bool tabulated = S * A <= (std::size_t{1} << 22);
  std::vector<AgentMdp::Outcome> transitions;
  std::vector<std::uint8_t> terminal;
  if (tabulated) {
    transitions.resize(S * A);
    terminal.resize(S);
    for (std::size_t s = 0; s < S; ++s) {
      terminal[s] = mdp.terminal(s) ? 1 : 0;
      for (std::size_t a = 0; a < A; ++a) transitions[s * A + a] = mdp.step(s, a);
    }
  }
  auto step = [&](std::size_t s, std::size_t a) { return tabulated ? transitions[s * A + a] : mdp.step(s, a); };
  auto is_terminal = [&](std::size_t s) { return tabulated ? terminal[s] != 0 : mdp.terminal(s); };
  // Each state's first best action (QTable::argmax), kept up to date as its
  // row changes: only the updated row can change, so the greedy choice and
  // the target's max are lookups. The table starts at zero: action 0 first.
  std::vector<std::size_t> best(S, 0);
  auto row_argmax = [&](std::size_t s) { return out.q.argmax(s); };
  int calm = 0;
  for (int e = 0; e < settings.episodes; ++e) {
    const double frac = settings.episodes > 1 ? static_cast<double>(e) / (settings.episodes - 1) : 1.0;
    const double eps = settings.epsilon_start + (settings.epsilon_end - settings.epsilon_start) * frac;
    std::size_t s = mdp.start();
    double biggest = 0;
    for (int t = 0; t < max_steps && !is_terminal(s); ++t) {
      const std::size_t a = rng.unit() < eps ? rng.below(A) : best[s];
      const auto [next, reward] = step(s, a);
      out.model->record(s, a, reward, next);
      const double target = reward + (is_terminal(next) ? 0.0 : settings.gamma * out.q.at(next, best[next]));
      float& q = out.q.at(s, a);
      const float old = q;
      const double dq = settings.alpha * (target - old);
      q += static_cast<float>(dq);
      // Row s's first best after the update: a when it rose above (or tied
      // from an earlier column) the best; a search again only when the best
      // itself fell.
      const std::size_t b = best[s];
      if (a == b) {
        if (q < old) best[s] = row_argmax(s);
      } else if (const float top = out.q.at(s, b); q > top || (q == top && a < b)) {
        best[s] = a;
      }
      biggest = std::max(biggest, std::abs(dq));
      s = next;
    }
    out.episodes = e + 1;
    calm = biggest < settings.tolerance ? calm + 1 : 0;
    if (calm >= settings.patience) {
      out.converged = true;
      break;
    }
  }
  return out;
}

std::vector<float> exact_values_by_iteration(const AgentMdp& mdp, const PretrainSettings& settings, int* sweeps,
                                             bool* converged) {
  std::vector<float> v(mdp.state_count(), 0.0F);
  if (converged) *converged = false;
  for (int sweep = 0; sweep < 100000; ++sweep) {
    double biggest = 0;
    for (std::size_t s = 0; s < mdp.state_count(); ++s) {
      if (mdp.terminal(s)) continue;
      double best = -std::numeric_limits<double>::infinity();
      for (std::size_t a = 0; a < mdp.action_count(); ++a) {
        const auto [next, reward] = mdp.step(s, a);
        best = std::max(best, reward + (mdp.terminal(next) ? 0.0 : settings.gamma * v[next]));
      }
      biggest = std::max(biggest, std::abs(best - v[s]));
      v[s] = static_cast<float>(best);  // Gauss-Seidel: later states see it this sweep
    }
    if (sweeps) *sweeps = sweep + 1;
    if (biggest < settings.tolerance) {
      if (converged) *converged = true;
      break;
    }
  }
  return v;
}

std::optional<std::vector<float>> exact_values_by_distance(const AgentMdp& mdp, const PretrainSettings& settings,
                                                           std::span<const Cell> blocked,
                                                           std::vector<std::int32_t>* distances) {
  const Rewards& r = mdp.scenario().rewards();
  if (!mdp.goal() || r.step > 0 || r.goal < 0 || r.obstacle > 0 || settings.gamma >= 1.0 || settings.gamma <= 0.0) {
    return std::nullopt;
  }
  // Every move is reversible (motion.hpp), so the distance to the goal is a
  // breadth-first search from it over the training map's own moves.
  const std::size_t n = mdp.cells();
  const Cell goal = *mdp.goal();
  std::vector<std::int32_t> dist(n, -1);
  std::vector<std::uint8_t> out(n, 0);
  for (const Cell c : blocked) {
    if (c < n && c != goal) out[c] = 1;
  }
  std::vector<Cell> queue{goal};
  dist[goal] = 0;
  std::int32_t farthest = 0;
  const Grid& grid = mdp.scenario().grid();
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const Cell c = queue[head];
    const Coord at = grid.coord(c);
    for (std::size_t a = 0; a < mdp.action_count(); ++a) {
      if (const auto t = mdp.move(at, a); t && dist[*t] < 0 && out[*t] == 0) {
        dist[*t] = dist[c] + 1;
        farthest = dist[*t];
        queue.push_back(*t);
      }
    }
  }
  const double g = settings.gamma;
  // A path of d >= 1 moves to the goal: r.step (1 - g^d) / (1 - g) + g^(d-1)
  // r.goal, decreasing in d under the rewards' signs, and never below staying
  // away forever (r.step / (1 - g), or with r.obstacle added where every
  // move bumps).
  std::vector<float> by_distance(static_cast<std::size_t>(farthest) + 1, 0.0F);
  double gd = 1;  // g^d
  for (std::int32_t d = 1; d <= farthest; ++d) {
    gd *= g;
    by_distance[static_cast<std::size_t>(d)] = static_cast<float>(r.step * (1 - gd) / (1 - g) + gd / g * r.goal);
  }
  std::vector<float> v(n, 0.0F);
  for (Cell c = 0; c < n; ++c) {
    if (dist[c] >= 0) {
      v[c] = by_distance[static_cast<std::size_t>(dist[c])];
      continue;
    }
    bool can_move = false;
    const Coord at = grid.coord(c);
    for (std::size_t a = 0; a < mdp.action_count() && !can_move; ++a) can_move = mdp.move(at, a).has_value();
    v[c] = static_cast<float>((r.step + (can_move ? 0.0 : r.obstacle)) / (1 - g));
  }
  if (distances) *distances = std::move(dist);
  return v;
}

Pretrained pretrain_exact(const AgentMdp& mdp, const PretrainSettings& settings) {
  const Rewards& r = mdp.scenario().rewards();
  if (mdp.goal() && !mdp.with_obstacles() && r.step <= 0 && r.goal >= 0 && r.obstacle <= 0 && settings.gamma < 1.0 &&
      settings.gamma > 0.0) {
    // The empty map: the BFS distance is the step metric's distance (no
    // walls, so no corner to cut), and V a function of it.
    const Grid& g = mdp.scenario().grid();
    const auto far = static_cast<std::size_t>(g.width() + g.height());
    std::vector<float> by_distance(far + 1, 0.0F);
    double gd = 1;
    for (std::size_t d = 1; d <= far; ++d) {
      gd *= settings.gamma;
      by_distance[d] = static_cast<float>(r.step * (1 - gd) / (1 - settings.gamma) + gd / settings.gamma * r.goal);
    }
    return Pretrained{QTable(mdp, *mdp.goal(), std::move(by_distance), settings.gamma), std::nullopt, 1, true};
  }
  if (auto v = exact_values_by_distance(mdp, settings)) {
    return Pretrained{QTable(mdp, std::move(*v), settings.gamma), std::nullopt, 1, true};
  }
  int sweeps = 0;
  bool converged = false;
  std::vector<float> v = exact_values_by_iteration(mdp, settings, &sweeps, &converged);
  return Pretrained{QTable(mdp, std::move(v), settings.gamma), std::nullopt, sweeps, converged};
}

}  // namespace pshield
