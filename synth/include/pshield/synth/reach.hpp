#pragma once
// Reach sets R_i(k | p) of the paper (eq. reachSets): the cells an agent with
// motion model m can occupy k steps after standing on p, for every free cell
// p and every k <= K, as an explicit graph (each cell's ball of radius K,
// ordered by depth). Memory is proportional to cells x ball size, not
// cells squared. Three engines compute the same atlas: truncated BFS (the
// default), SuiteSparse:GraphBLAS (k-step operators (I + A)^k over the
// boolean semiring) and Boost.Graph (breadth-first visits of the map graph);
// a test holds them against each other.
//
// And the worst-case products tilde R_{i,k} (eq. worst_case_set): for the
// neighbours an agent observes, the product of their k-step reach sets,
// with the agent's own cell in its own slot. A parked neighbour
// (Neighbour::parked) only stays, so its factor is R_j(0 | p_j) = {p_j}.

#include <cstdint>
#include <span>
#include <vector>

#include "pshield/models/grid.hpp"
#include "pshield/models/motion.hpp"
#include "pshield/synth/shield.hpp"

namespace pshield {

class ReachAtlas {
 public:
  enum class Engine : std::uint8_t { bfs, graphblas, boost_graph };

  ReachAtlas(const Grid& grid, MotionModel motion, int horizon, Engine engine = Engine::bfs);

  [[nodiscard]] int horizon() const noexcept { return horizon_; }
  [[nodiscard]] MotionModel motion() const noexcept { return motion_; }

  // R(k | p) for a free cell p and 0 <= k <= horizon(): p first, then the
  // cells at one step, two steps, ... (by index within a depth).
  [[nodiscard]] std::span<const Cell> reach(Cell p, int k) const;

  // The depth of the first appearance of each entry, aligned with reach().
  [[nodiscard]] std::span<const std::uint16_t> depths(Cell p, int k) const;

  [[nodiscard]] std::size_t stored_cells() const noexcept { return cells_.size(); }

  friend bool operator==(const ReachAtlas&, const ReachAtlas&) = default;

 private:
  friend struct ReachAtlasBuilder;
  ReachAtlas() = default;

  int horizon_ = 0;
  MotionModel motion_;
  std::vector<std::uint64_t> begin_;  // per cell: first entry
  std::vector<std::uint32_t> count_;  // per cell and k: entries within depth k
  std::vector<Cell> cells_;
  std::vector<std::uint16_t> depth_;
};

// tilde R_{i,k}: the product over the observed neighbours of R_j(k | p_j)
// (each under its own motion model; {p_j} for a parked one), times {p_i}.
// Views into the atlases.
class WorstCaseSet {
 public:
  WorstCaseSet(Cell self, std::vector<std::span<const Cell>> factors) : self_(self), factors_(std::move(factors)) {}

  [[nodiscard]] Cell self() const noexcept { return self_; }
  [[nodiscard]] std::span<const std::span<const Cell>> factors() const noexcept { return factors_; }
  // Number of joint configurations in the product (saturating at 2^64 - 1).
  [[nodiscard]] std::uint64_t cardinality() const noexcept;
  // Whether some configuration of the product puts a neighbour on `cell`.
  [[nodiscard]] bool may_be_occupied(Cell cell) const noexcept;

 private:
  Cell self_;
  std::vector<std::span<const Cell>> factors_;
};

// Builds tilde R_{i,k} for an observation, with one atlas per motion model
// (index by MotionModel::Kind; an atlas may be absent for an unused model).
[[nodiscard]] WorstCaseSet worst_case_set(const Scenario& scenario, const Observation& o,
                                          std::span<const ReachAtlas* const> atlases, int k);

}  // namespace pshield
