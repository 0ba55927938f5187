#include "pshield/runtime/static_shield.hpp"

#include <algorithm>
#include <cmath>

#include "pshield/models/world.hpp"

namespace pshield {

LocalReach local_reach(const Grid& g, MotionModel m, Cell start, int depth) {
  // Breadth-first search marked in the square of cells within `depth` of
  // start along each axis (clipped to the map), which holds every cell
  // within `depth` moves of it: a move changes each coordinate by at most
  // one. The square read row by row is in cell order, so no sort is needed.
  const Coord s = g.coord(start);
  const std::int64_t x0 = std::max<std::int64_t>(0, s.x - depth);
  const std::int64_t y0 = std::max<std::int64_t>(0, s.y - depth);
  const std::int64_t x1 = std::min<std::int64_t>(g.width() - 1, s.x + depth);
  const std::int64_t y1 = std::min<std::int64_t>(g.height() - 1, s.y + depth);
  const std::int64_t w = x1 - x0 + 1;
  auto slot = [&](Coord c) { return static_cast<std::size_t>((c.y - y0) * w + (c.x - x0)); };
  std::vector<std::int32_t> level(static_cast<std::size_t>(w * (y1 - y0 + 1)), -1);  // fewest moves; -1: not reached
  std::vector<Cell> queue{start};
  level[slot(s)] = 0;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const Cell c = queue[head];
    const std::int32_t d = level[slot(g.coord(c))];
    if (d >= depth) continue;
    for (Action a : m.moves()) {
      const auto t = m.step(g, c, a);
      if (!t) continue;
      std::int32_t& l = level[slot(g.coord(*t))];
      if (l >= 0) continue;
      l = d + 1;
      queue.push_back(*t);
    }
  }
  LocalReach out;
  out.cells.reserve(queue.size());
  out.depth.reserve(queue.size());
  for (std::int64_t y = y0; y <= y1; ++y) {
    for (std::int64_t x = x0; x <= x1; ++x) {
      const std::int32_t l = level[slot(Coord{x, y})];
      if (l < 0) continue;
      out.cells.push_back(g.index(Coord{x, y}));
      out.depth.push_back(static_cast<std::uint8_t>(l));
    }
  }
  return out;
}

std::size_t FrameQ::index(Cell c) const {
  return static_cast<std::size_t>(std::lower_bound(cells_.begin(), cells_.end(), c) - cells_.begin());
}

bool FrameQ::contains(Cell c) const {
  return std::binary_search(cells_.begin(), cells_.end(), c);
}

std::size_t FrameQ::argmax(Cell c) const {
  const auto b = q_.begin() + static_cast<std::ptrdiff_t>(index(c) * actions_);
  return static_cast<std::size_t>(std::max_element(b, b + static_cast<std::ptrdiff_t>(actions_)) - b);
}

StaticFrameProblem::StaticFrameProblem(const Scenario& scenario, std::size_t agent, const AgentMdp& mdp,
                                       const QTable& q_tr, std::size_t state, const Observation& observation,
                                       std::span<const Cell> blocked, const StaticShieldSettings& settings)
    // R_{i,k}(p) on the real map, by breadth-first search to depth k.
    : StaticFrameProblem(
          scenario, agent, mdp, q_tr, state, observation, blocked, settings,
          local_reach(scenario.grid(), scenario.agents()[agent].motion, mdp.cell_of(state), settings.horizon).cells) {}

StaticFrameProblem::StaticFrameProblem(const Scenario& scenario, std::size_t agent, const AgentMdp& mdp,
                                       const QTable& q_tr, std::size_t state, const Observation& observation,
                                       std::span<const Cell> blocked, const StaticShieldSettings& settings,
                                       std::span<const Cell> frame)
    : scenario_(scenario),
      agent_(agent),
      mdp_(mdp),
      q_tr_(q_tr),
      coins_left_(static_cast<std::uint32_t>(state / scenario.grid().cell_count())),
      start_(mdp.cell_of(state)),
      frame_(frame.begin(), frame.end()),
      blocked_(blocked.begin(), blocked.end()),
      hazard_believed_(observation.coin_believed.begin(), observation.coin_believed.end()),
      settings_(settings) {
  std::sort(blocked_.begin(), blocked_.end());
  // The hazards step() avoids, found once: coin_at(t) is the first coin on
  // t, so a later coin on the same cell does not count.
  const auto& coins = scenario.coins();
  for (std::size_t c = 0; c < coins.size(); ++c) {
    if (scenario.coin_at(coins[c].cell) != c) continue;
    if (c < hazard_believed_.size() && hazard_believed_[c] != 0 && coin_is_hazard_for(scenario, agent, c)) {
      hazard_cells_.push_back(coins[c].cell);
    }
  }
  std::sort(hazard_cells_.begin(), hazard_cells_.end());
}

StaticFrameProblem::Outcome StaticFrameProblem::step(Cell c, std::size_t a) const {
  const Grid& g = scenario_.grid();
  const Rewards& r = scenario_.rewards();
  const MotionModel m = scenario_.agents()[agent_].motion;
  const auto t = m.step(g, c, mdp_.action(a));
  if (!t || std::binary_search(hazard_cells_.begin(), hazard_cells_.end(), *t) ||
      std::binary_search(blocked_.begin(), blocked_.end(), *t)) {
    return {false, c, r.step + r.obstacle};  // a static constraint: the agent stays
  }
  // The move itself is possible on the real map, so the pretraining model
  // (with or without walls) agrees on where it lands and what it pays.
  const auto [next_state, reward] = mdp_.step(mdp_.state(c, coins_left_), a);
  const bool task_changed = next_state != mdp_.state(*t, coins_left_);
  if (mdp_.terminal(next_state)) return {true, *t, reward};
  if (task_changed || !std::binary_search(frame_.begin(), frame_.end(), *t)) {
    return {true, *t, reward + settings_.gamma * q_tr_.max(next_state)};
  }
  return {false, *t, reward};
}

FrameQ StaticFrameProblem::empty_table(bool from_q_tr) const {
  FrameQ q;
  q.cells_ = frame_;
  q.actions_ = mdp_.action_count();
  q.q_.assign(frame_.size() * q.actions_, 0.0F);
  if (from_q_tr) {
    for (std::size_t k = 0; k < frame_.size(); ++k) {
      for (std::size_t a = 0; a < q.actions_; ++a)
        q.q_[k * q.actions_ + a] = q_tr_.at(mdp_.state(frame_[k], coins_left_), a);
    }
  }
  return q;
}

FrameQ StaticFrameProblem::solve_exact() const {
  FrameQ q = empty_table(true);
  const std::size_t A = q.actions_;
  auto vmax = [&](std::size_t k) {
    return *std::max_element(q.q_.begin() + static_cast<std::ptrdiff_t>(k * A),
                             q.q_.begin() + static_cast<std::ptrdiff_t>((k + 1) * A));
  };
  // Each (cell, action) has one deterministic outcome: compute them once.
  std::vector<Outcome> outcome(frame_.size() * A);
  std::vector<std::size_t> next(frame_.size() * A);
  for (std::size_t k = 0; k < frame_.size(); ++k) {
    for (std::size_t a = 0; a < A; ++a) {
      outcome[k * A + a] = step(frame_[k], a);
      if (!outcome[k * A + a].terminal) next[k * A + a] = q.index(outcome[k * A + a].next);
    }
  }
  // Gauss-Seidel value iteration until no entry moves by more than float
  // resolution allows (values of order 100 have an ulp near 1e-5).
  const int max_sweeps = 100 + 20 * static_cast<int>(frame_.size());
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    double biggest = 0;
    for (std::size_t k = 0; k < frame_.size(); ++k) {
      for (std::size_t a = 0; a < A; ++a) {
        const Outcome& o = outcome[k * A + a];
        const double v = o.terminal ? o.value : o.value + settings_.gamma * vmax(next[k * A + a]);
        biggest = std::max(biggest, std::abs(v - q.q_[k * A + a]));
        q.q_[k * A + a] = static_cast<float>(v);
      }
    }
    if (biggest < 1e-4) break;
  }
  return q;
}

FrameQ StaticFrameProblem::solve_sampled(Rng& rng) const {
  FrameQ q = empty_table(true);
  const std::size_t A = q.actions_;
  const int max_len = 4 * settings_.horizon + 4;
  // The model is deterministic and step() draws no random number, so each
  // (cell, action) outcome is computed once up front (the sampled
  // transitions of M_i, without paying for the step function on every
  // sample), with the frame index of where it lands.
  struct Transition {
    double value;
    std::uint32_t next;  // frame index (valid when not terminal)
    bool terminal;
  };
  std::vector<Transition> model(frame_.size() * A);
  for (std::size_t k = 0; k < frame_.size(); ++k) {
    for (std::size_t a = 0; a < A; ++a) {
      const Outcome o = step(frame_[k], a);
      model[k * A + a] = {o.value, o.terminal ? UINT32_MAX : static_cast<std::uint32_t>(q.index(o.next)), o.terminal};
    }
  }
  // The first best action of every row (what std::max_element returns),
  // kept up to date as the row's entries change: only the updated row can
  // change, so the greedy choice and the target's max are lookups.
  auto row_max = [&](std::size_t k) {
    const auto b = q.q_.begin() + static_cast<std::ptrdiff_t>(k * A);
    return static_cast<std::size_t>(std::max_element(b, b + static_cast<std::ptrdiff_t>(A)) - b);
  };
  std::vector<std::size_t> best(frame_.size());
  for (std::size_t k = 0; k < frame_.size(); ++k) best[k] = row_max(k);
  const std::size_t start = q.index(start_);
  // The generator and the settings in locals, so that the loop keeps them
  // in registers (a reference parameter could alias the tables); the
  // caller's generator continues from where this one stops.
  Rng local = rng;
  const double epsilon = settings_.epsilon;
  const double alpha = settings_.alpha;
  const double gamma = settings_.gamma;
  float* const table = q.q_.data();
  int calm = 0;
  for (int e = 0; e < settings_.max_episodes && calm < settings_.patience; ++e) {
    std::size_t k = start;
    double biggest = 0;
    for (int t = 0; t < max_len; ++t) {
      const std::size_t a = local.unit() < epsilon ? local.below(A) : best[k];
      const std::size_t ka = k * A + a;
      const Transition& o = model[ka];
      const double target = o.terminal ? o.value : o.value + gamma * table[o.next * A + best[o.next]];
      const float old = table[ka];
      const double dq = alpha * (target - old);
      const float now = table[ka] += static_cast<float>(dq);
      // Row k's first best after the update: a when it rose above (or tied
      // from an earlier column) the best; a search again only when the best
      // itself fell.
      const std::size_t b = best[k];
      if (a == b) {
        if (now < old) best[k] = row_max(k);
      } else if (const float top = table[k * A + b]; now > top || (now == top && a < b)) {
        best[k] = a;
      }
      biggest = std::max(biggest, std::abs(dq));
      if (o.terminal) break;
      k = o.next;
    }
    calm = biggest < settings_.tolerance ? calm + 1 : 0;
  }
  rng = local;
  return q;
}

}  // namespace pshield
