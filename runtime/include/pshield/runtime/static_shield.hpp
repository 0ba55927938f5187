#pragma once
// The static predictive shield (the paper, "Predictive shield for static
// obstacles", after the Dyna-Q shield of Jin, Krasowski and Vanneaux 2025):
// re-plan on the local frame R_{i,k}(p) of the agent's current cell, on the
// real map, with the static constraints the pretrained table never saw
// (walls, hazards believed present, and for the Dyna-Q baseline the cells of
// observed agents as if they were static). A move that breaks a constraint
// leaves the agent in place with the obstacle reward; a move out of the frame,
// or one that changes the agent's task state (a coin taken), ends the local
// problem with value max_a Q^tr of where it lands. Solved two ways:
//   - exact: value iteration on the frame's deterministic model;
//   - sampled: model-based Q-learning, epsilon-greedy episodes from the
//     current cell, initialised from Q^tr, until the updates fall under a
//     tolerance (the paper's Q^st).

#include <cstdint>
#include <span>
#include <vector>

#include "pshield/models/rng.hpp"
#include "pshield/runtime/pretrain.hpp"
#include "pshield/synth/shield.hpp"

namespace pshield {

struct StaticShieldSettings {
  int horizon = 7;  // k_stat
  double gamma = 0.99;
  double alpha = 0.1;
  double epsilon = 0.2;
  int max_episodes = 400;
  double tolerance = 1e-3;
  int patience = 20;
};

// The cells within `depth` moves of `start` on the real map, sorted, and the
// fewest moves to each: R_i(depth | start) by a search bounded to it, so its
// cost does not grow with the map.
struct LocalReach {
  std::vector<Cell> cells;
  std::vector<std::uint8_t> depth;  // aligned with cells
};
[[nodiscard]] LocalReach local_reach(const Grid& grid, MotionModel motion, Cell start, int depth);

// Q^st over the frame's cells (the task state is the agent's current one).
class FrameQ {
 public:
  [[nodiscard]] std::span<const Cell> cells() const noexcept { return cells_; }
  [[nodiscard]] std::size_t index(Cell c) const;  // \pre c in the frame
  [[nodiscard]] bool contains(Cell c) const;
  [[nodiscard]] float at(Cell c, std::size_t a) const { return q_[index(c) * actions_ + a]; }
  [[nodiscard]] std::size_t argmax(Cell c) const;
  [[nodiscard]] std::size_t actions() const noexcept { return actions_; }

 private:
  friend class StaticFrameProblem;
  std::vector<Cell> cells_;  // sorted
  std::size_t actions_ = 0;
  std::vector<float> q_;
};

// The deterministic model solve_sampled learns on: each (frame cell,
// action) outcome with the frame index of where it lands, and the table it
// starts from (Q^tr on the frame). It depends on the problem's inputs alone
// (the frame, the blocked and hazard cells, the task state and Q^tr), not
// on any draw, so a caller may keep it for as long as those stay the same.
struct SampledModel {
  struct Transition {
    double value;
    std::uint32_t next;      // frame index; frame size (a row of value 0) when terminal
    std::uint32_t terminal;  // 0 or 1
  };
  std::vector<Transition> transitions;  // [k * actions + a]
  std::vector<float> initial;           // Q^tr on the frame, [k * actions + a]
  std::uint32_t start = 0;              // the agent's cell's frame index
};

// The local problem of one agent at one moment.
class StaticFrameProblem {
 public:
  // `state` is the agent's MDP state (cell and coins left); `blocked` are
  // extra cells to treat as static obstacles (observed agents, for Dyna-Q).
  StaticFrameProblem(const Scenario& scenario, std::size_t agent, const AgentMdp& mdp, const QTable& q_tr,
                     std::size_t state, const Observation& observation, std::span<const Cell> blocked,
                     const StaticShieldSettings& settings);
  // The same with the frame given: `frame` must be local_reach(grid, the
  // agent's motion, its cell, settings.horizon).cells, which depends on the
  // map alone, so a caller may compute it once per cell.
  StaticFrameProblem(const Scenario& scenario, std::size_t agent, const AgentMdp& mdp, const QTable& q_tr,
                     std::size_t state, const Observation& observation, std::span<const Cell> blocked,
                     const StaticShieldSettings& settings, std::span<const Cell> frame);

  [[nodiscard]] FrameQ solve_exact() const;
  [[nodiscard]] FrameQ solve_sampled(Rng& rng) const;
  // The same on a model made by sampled_model() of a problem with the same
  // inputs: the same table and the same draws.
  [[nodiscard]] SampledModel sampled_model() const;
  [[nodiscard]] FrameQ solve_sampled(Rng& rng, const SampledModel& model) const;

  struct Outcome {
    bool terminal;  // left the frame, changed task state, or reached the goal
    Cell next;      // next cell (valid when not terminal)
    double value;   // reward, plus the discounted terminal value when terminal
  };
  [[nodiscard]] Outcome step(Cell c, std::size_t a) const;
  [[nodiscard]] Action action(std::size_t a) const { return mdp_.action(a); }
  [[nodiscard]] std::span<const Cell> frame() const noexcept { return frame_; }
  [[nodiscard]] std::span<const Cell> blocked() const noexcept { return blocked_; }  // sorted

 private:
  [[nodiscard]] FrameQ empty_table(bool from_q_tr) const;

  const Scenario& scenario_;
  std::size_t agent_;
  const AgentMdp& mdp_;
  const QTable& q_tr_;
  std::uint32_t coins_left_;
  Cell start_;
  std::vector<Cell> frame_;  // sorted
  std::vector<Cell> blocked_;
  std::vector<std::uint8_t> hazard_believed_;  // per coin
  // Sorted: the cells whose coin (Scenario::coin_at's, the first on the
  // cell) is believed present and a hazard for the agent.
  std::vector<Cell> hazard_cells_;
  StaticShieldSettings settings_;
};

}  // namespace pshield
