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

namespace {

using Transition = SampledModel::Transition;

// unit() < epsilon, on the draw itself: unit() is (r >> 11) 2^-53 exactly,
// so it is below epsilon exactly when r >> 11 is below ceil(epsilon 2^53)
// (none when epsilon <= 0 or NaN, all when epsilon >= 1).
std::uint64_t unit_threshold(double epsilon) {
  const double x = epsilon * 0x1p53;
  if (!(x > 0)) return 0;
  if (x >= 0x1p53) return std::uint64_t{1} << 53U;
  return static_cast<std::uint64_t>(std::ceil(x));
}

// The epsilon-greedy episodes of solve_sampled on the frame's model, with
// kA the action count when it is a compile-time constant (0: `actions`).
// Each row keeps its first best action (what std::max_element returns) and
// that entry's value, kept up to date as the row's entries change: only the
// updated row can change, so the greedy choice and the target's max are
// lookups. The draws, the float arithmetic and the order of the updates are
// those of the plain loop, so the table and the generator come out the same.
template <std::size_t kA>
void sample_episodes(const Transition* model, float* table, std::size_t cells, std::size_t actions, std::size_t start,
                     int max_len, const StaticShieldSettings& settings, Rng& rng) {
  const std::size_t A = kA != 0 ? kA : actions;
  struct Row {
    float top;           // table[k A + best]
    std::uint32_t best;  // the first best action
  };
  auto row_max = [&](std::size_t k) {
    const float* b = table + k * A;
    return static_cast<std::uint32_t>(std::max_element(b, b + A) - b);
  };
  std::vector<Row> rows(cells + 1, Row{0.0F, 0});  // rows[cells]: the terminal row, never read but for its 0
  for (std::size_t k = 0; k < cells; ++k) {
    const std::uint32_t b = row_max(k);
    rows[k] = {table[k * A + b], b};
  }
  // The generator and the settings in locals, so that the loop keeps them
  // in registers (a reference parameter could alias the tables); the
  // caller's generator continues from where this one stops.
  Rng local = rng;
  const std::uint64_t explore = unit_threshold(settings.epsilon);
  const double alpha = settings.alpha;
  const double gamma = settings.gamma;
  const double tolerance = settings.tolerance;
  int calm = 0;
  for (int e = 0; e < settings.max_episodes && calm < settings.patience; ++e) {
    std::size_t k = start;
    double biggest = 0;
    for (int t = 0; t < max_len; ++t) {
      Row& row = rows[k];
      const std::size_t b = row.best;
      // unit() < epsilon ? below(A) : the greedy action, the same draws.
      const std::size_t a = (local() >> 11U) < explore ? local.below(A) : b;
      float* const cell = table + k * A + a;
      const Transition& o = model[k * A + a];
      const double target = o.terminal != 0 ? o.value : o.value + gamma * rows[o.next].top;
      const float old = *cell;
      const double dq = alpha * (target - old);
      const float now = *cell = old + static_cast<float>(dq);
      // Row k's first best after the update: a when it rose above (or tied
      // from an earlier column) the best; a search again only when the best
      // itself fell.
      if (a == b) {
        if (now < old) {
          const std::uint32_t nb = row_max(k);
          row = {table[k * A + nb], nb};
        } else {
          row.top = now;
        }
      } else if (const float top = row.top; now > top || (now == top && a < b)) {
        row = {now, static_cast<std::uint32_t>(a)};
      }
      biggest = std::max(biggest, std::abs(dq));
      if (o.terminal != 0) break;
      k = o.next;
    }
    calm = biggest < tolerance ? calm + 1 : 0;
  }
  rng = local;
}

}  // namespace

SampledModel StaticFrameProblem::sampled_model() const {
  // The table starts from Q^tr on the frame; the model is deterministic and
  // step() draws no random number, so each (cell, action) outcome is
  // computed once up front (the sampled transitions of M_i, without paying
  // for the step function on every sample), with the frame index of where
  // it lands.
  FrameQ q = empty_table(true);
  const std::size_t A = q.actions_;
  const auto dead = static_cast<std::uint32_t>(frame_.size());
  SampledModel m;
  m.transitions.resize(frame_.size() * A);
  for (std::size_t k = 0; k < frame_.size(); ++k) {
    for (std::size_t a = 0; a < A; ++a) {
      const Outcome o = step(frame_[k], a);
      m.transitions[k * A + a] = {o.value, o.terminal ? dead : static_cast<std::uint32_t>(q.index(o.next)),
                                  o.terminal ? 1U : 0U};
    }
  }
  m.start = static_cast<std::uint32_t>(q.index(start_));
  m.initial = std::move(q.q_);
  return m;
}

FrameQ StaticFrameProblem::solve_sampled(Rng& rng) const {
  return solve_sampled(rng, sampled_model());
}

FrameQ StaticFrameProblem::solve_sampled(Rng& rng, const SampledModel& model) const {
  FrameQ q = empty_table(false);
  q.q_ = model.initial;
  const std::size_t A = q.actions_;
  const int max_len = 4 * settings_.horizon + 4;
  const Transition* const m = model.transitions.data();
  float* const table = q.q_.data();
  const std::size_t n = frame_.size();
  switch (A) {
    case 4:
      sample_episodes<4>(m, table, n, A, model.start, max_len, settings_, rng);
      break;
    case 5:
      sample_episodes<5>(m, table, n, A, model.start, max_len, settings_, rng);
      break;
    case 8:
      sample_episodes<8>(m, table, n, A, model.start, max_len, settings_, rng);
      break;
    case 9:
      sample_episodes<9>(m, table, n, A, model.start, max_len, settings_, rng);
      break;
    default:
      sample_episodes<0>(m, table, n, A, model.start, max_len, settings_, rng);
      break;
  }
  return q;
}

}  // namespace pshield
