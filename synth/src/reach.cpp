#include "pshield/synth/reach.hpp"

#include <algorithm>
#include <functional>
#include <limits>

#include "pshield/models/assert.hpp"
#include "pshield/models/error.hpp"
#include "reach_engines.hpp"

namespace pshield {

struct ReachAtlasBuilder {
  // Turns per-cell (cell, depth) lists into the atlas layout.
  static ReachAtlas build(const Grid& grid, MotionModel motion, int horizon,
                          const std::function<void(Cell, std::vector<std::pair<std::uint16_t, Cell>>&)>& ball) {
    ReachAtlas a;
    a.horizon_ = horizon;
    a.motion_ = motion;
    const auto k1 = static_cast<std::size_t>(horizon) + 1;
    a.begin_.assign(grid.cell_count() + 1, 0);
    a.count_.assign(grid.cell_count() * k1, 0);
    std::vector<std::pair<std::uint16_t, Cell>> entries;
    for (Cell p = 0; p < grid.cell_count(); ++p) {
      a.begin_[p] = a.cells_.size();
      if (!grid.is_free(p)) continue;
      entries.clear();
      ball(p, entries);
      std::sort(entries.begin(), entries.end());
      for (const auto& [d, c] : entries) {
        a.cells_.push_back(c);
        a.depth_.push_back(d);
      }
      std::size_t n = 0;
      for (std::size_t k = 0; k < k1; ++k) {
        while (n < entries.size() && entries[n].first <= k) ++n;
        a.count_[p * k1 + k] = static_cast<std::uint32_t>(n);
      }
    }
    a.begin_[grid.cell_count()] = a.cells_.size();
    return a;
  }
};

namespace {

void bfs_ball(const Grid& grid, MotionModel motion, int horizon, Cell p, std::vector<std::int32_t>& stamp,
              std::vector<Cell>& queue, std::vector<std::pair<std::uint16_t, Cell>>& out) {
  // stamp[c] holds the depth + 1 of c in the current search, 0 when unseen;
  // only the cells touched are reset.
  queue.assign(1, p);
  stamp[p] = 1;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const Cell c = queue[head];
    const int d = stamp[c] - 1;
    out.emplace_back(static_cast<std::uint16_t>(d), c);
    if (d == horizon) continue;
    for (Action a : motion.moves()) {
      const auto t = motion.step(grid, c, a);
      if (t && stamp[*t] == 0) {
        stamp[*t] = d + 2;
        queue.push_back(*t);
      }
    }
  }
  for (Cell c : queue) stamp[c] = 0;
}

}  // namespace

ReachAtlas::ReachAtlas(const Grid& grid, MotionModel motion, int horizon, Engine engine) {
  PSHIELD_ASSERT(horizon >= 0 && horizon <= std::numeric_limits<std::uint16_t>::max() - 1,
                 "reach horizon " + std::to_string(horizon) + " is out of range");
  switch (engine) {
    case Engine::bfs: {
      std::vector<std::int32_t> stamp(grid.cell_count(), 0);
      std::vector<Cell> queue;
      *this = ReachAtlasBuilder::build(
          grid, motion, horizon, [&](Cell p, auto& out) { bfs_ball(grid, motion, horizon, p, stamp, queue, out); });
      break;
    }
    case Engine::graphblas: {
      const auto balls = detail::graphblas_balls(grid, motion, horizon);
      *this = ReachAtlasBuilder::build(grid, motion, horizon, [&](Cell p, auto& out) { out = balls[p]; });
      break;
    }
    case Engine::boost_graph: {
      const auto balls = detail::boost_graph_balls(grid, motion, horizon);
      *this = ReachAtlasBuilder::build(grid, motion, horizon, [&](Cell p, auto& out) { out = balls[p]; });
      break;
    }
  }
}

std::span<const Cell> ReachAtlas::reach(Cell p, int k) const {
  const auto k1 = static_cast<std::size_t>(horizon_) + 1;
  const std::size_t kk = static_cast<std::size_t>(std::clamp(k, 0, horizon_));
  return {cells_.data() + begin_[p], count_[p * k1 + kk]};
}

std::span<const std::uint16_t> ReachAtlas::depths(Cell p, int k) const {
  const auto k1 = static_cast<std::size_t>(horizon_) + 1;
  const std::size_t kk = static_cast<std::size_t>(std::clamp(k, 0, horizon_));
  return {depth_.data() + begin_[p], count_[p * k1 + kk]};
}

std::uint64_t WorstCaseSet::cardinality() const noexcept {
  std::uint64_t n = 1;
  for (const auto& f : factors_) {
    if (f.empty()) return 0;
    if (n > std::numeric_limits<std::uint64_t>::max() / f.size()) return std::numeric_limits<std::uint64_t>::max();
    n *= f.size();
  }
  return n;
}

bool WorstCaseSet::may_be_occupied(Cell cell) const noexcept {
  return std::any_of(factors_.begin(), factors_.end(),
                     [&](std::span<const Cell> f) { return std::find(f.begin(), f.end(), cell) != f.end(); });
}

WorstCaseSet worst_case_set(const Scenario& scenario, const Observation& o, std::span<const ReachAtlas* const> atlases,
                            int k) {
  std::vector<std::span<const Cell>> factors;
  for (const Neighbour& n : o.neighbours) {
    const auto kind = static_cast<std::size_t>(scenario.agents()[n.agent].motion.kind());
    PSHIELD_ASSERT(kind < atlases.size() && atlases[kind] != nullptr, "no reach atlas for a neighbour's motion model");
    // A parked neighbour only stays: R_j(k | p_j) = {p_j} = R_j(0 | p_j).
    factors.push_back(atlases[kind]->reach(n.cell, n.parked ? 0 : k));
  }
  return WorstCaseSet(o.self, std::move(factors));
}

}  // namespace pshield
