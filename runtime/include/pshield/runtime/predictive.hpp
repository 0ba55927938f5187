#pragma once
// The predictive shield for dynamic obstacles (the paper, "Predictive shield
// for dynamic obstacles" and Algorithm 1, MB-FH-IQL): a finite-horizon game in
// which agent i plans k_d + 1 moves from its current cell against the
// worst-case evolution of the neighbours it observes.
//
// At prediction step k the neighbours may stand anywhere in the product
// tilde R_{i,k} (eq. worst_case_set) of their k-step reach sets R_j(k | p_j).
// A move that the deployed shield phi_i (Shield::is_safe, the one
// implementation) would replace by stay in some configuration of that set is
// "shielded" in the game: the agent stays and is paid r_shield. Static
// constraints (walls, believed hazards) and the frame's boundary come from
// the static frame problem (static_shield.hpp); the value after the last step
// is max_a Q^st (eq. dynamicProblem). Solved two ways:
//   - exact: backward induction over k = k_d .. 0 on the deterministic model;
//   - sampled: Algorithm 1, epsilon-greedy rollouts of k_d + 1 steps from the
//     current cell with the forward update
//       Q^k(s, a) += alpha [r + gamma max_a' Q^{k+1}(s', a') - Q^k(s, a)],
//     until ||Q^0 - Q^0_prev||^2 stays under a threshold.
// docs/algorithms.md records every choice the paper leaves open.
//
// The same game with the dynamic constraint paid like a static one and
// Q^tr as terminal value is the local planner of the DMPS baseline.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>
#include "pshield/models/rng.hpp"

#include "pshield/runtime/static_shield.hpp"
#include "pshield/synth/reach.hpp"

namespace pshield {

// Q^st(c, a) for the agent's current task state: the solved static frame
// where it has one, Q^tr outside it (or everywhere, with no frame).
class StaticValues {
 public:
  StaticValues(const AgentMdp& mdp, const QTable& q_tr, std::uint32_t coins_left, const FrameQ* frame)
      : mdp_(&mdp), q_tr_(&q_tr), coins_left_(coins_left), frame_(frame) {}
  [[nodiscard]] float at(Cell c, std::size_t a) const;
  [[nodiscard]] float max(Cell c) const;
  [[nodiscard]] std::size_t argmax(Cell c) const;  // the first best action
  [[nodiscard]] std::size_t actions() const noexcept { return mdp_->action_count(); }

 private:
  const AgentMdp* mdp_;
  const QTable* q_tr_;
  std::uint32_t coins_left_;
  const FrameQ* frame_;
};

struct DynamicGameSettings {
  int horizon = 2;  // k_d: the game plans moves k = 0 .. k_d
  double gamma = 0.99;
  double alpha = 0.5;    // Algorithm 1's learning rate
  double epsilon = 0.3;  // its exploration
  int min_iterations = 30;
  int max_iterations = 3000;
  double threshold = 1e-6;  // on ||Q^0 - Q^0_prev||^2
  int patience = 30;        // consecutive iterations under the threshold
  // How a move the worst case forbids is paid (docs/algorithms.md, r_shield):
  // paper (Ours' default: the shield makes it a stay, so it earns what
  // staying earns, r_step, the paper's definition read literally), collision
  // (r_step + r_collision, what the attempted move would cause) or obstacle
  // (DMPS: like a static obstacle, r_step + r_obstacle).
  enum class Penalty : std::uint8_t { paper, collision, obstacle } penalty = Penalty::paper;
};

// Q^0 .. Q^{k_d} over the game's cells (those within k_d + 1 moves of the
// start on the real map); Q^{k_d + 1} is the terminal StaticValues.
class TimedQTables {
 public:
  [[nodiscard]] int horizon() const noexcept { return horizon_; }
  [[nodiscard]] std::span<const Cell> cells() const noexcept { return cells_; }
  [[nodiscard]] bool contains(Cell c) const;
  [[nodiscard]] float at(int k, Cell c, std::size_t a) const { return q_[slot(k, c) + a]; }
  [[nodiscard]] std::size_t argmax(int k, Cell c) const;
  [[nodiscard]] float max(int k, Cell c) const { return at(k, c, argmax(k, c)); }
  [[nodiscard]] std::size_t actions() const noexcept { return actions_; }
  int iterations = 0;  // Algorithm 1's repeat loop (sweeps for exact)

 private:
  friend class DynamicGame;
  [[nodiscard]] std::size_t index(Cell c) const;
  [[nodiscard]] std::size_t slot(int k, Cell c) const {
    return (static_cast<std::size_t>(k) * cells_.size() + index(c)) * actions_;
  }
  int horizon_ = 0;
  std::size_t actions_ = 0;
  std::vector<Cell> cells_;  // sorted
  std::vector<float> q_;     // [k][cell][action]
};

class DynamicGame {
 public:
  // `atlases` give R_j(k | p) per motion kind (horizon >= settings.horizon);
  // `frame` gives the static model, `terminal` the value after the horizon.
  DynamicGame(const Shield& shield, const StaticFrameProblem& frame, const StaticValues& terminal,
              const Observation& observation, std::span<const ReachAtlas* const> atlases,
              const DynamicGameSettings& settings);

  struct Outcome {
    bool terminal;  // left the frame, changed task state, or reached the goal
    bool shielded;  // a worst-case configuration made the shield replace the move
    Cell next;      // the cell after the move (valid when not terminal)
    double reward;  // including the discounted frame value when terminal
  };
  // The move a at prediction step k from cell c. \pre c within k moves of the start.
  [[nodiscard]] Outcome step(int k, Cell c, std::size_t a) const;

  // Whether phi_i replaces action a of an agent on c at prediction step k in
  // some configuration of tilde R_{i,k}. The reference definition, looping
  // over every neighbour position with Shield::is_safe; step() uses an
  // indexed version of the same loop, and a test holds the two equal.
  [[nodiscard]] bool shielded_reference(int k, Cell c, std::size_t a) const;

  // r_shield (see docs/algorithms.md): the least reward the attempted move
  // earns over tilde R_{i,k}, which is the collision it would cause.
  [[nodiscard]] double shield_penalty() const noexcept { return shield_penalty_; }

  // Does the greedy rollout of the terminal values hit a worst-case shield
  // intervention within the horizon (Ours' dynamic trigger), or, with
  // `static_too`, also a static constraint (DMPS's trigger)?
  [[nodiscard]] bool greedy_rollout_violates(bool static_too = false) const;

  [[nodiscard]] TimedQTables solve_exact() const;
  [[nodiscard]] TimedQTables solve_sampled(Rng& rng) const;

 private:
  [[nodiscard]] TimedQTables empty_tables() const;
  [[nodiscard]] bool shielded_fast(int k, Cell c, std::size_t a, Cell target) const;
  [[nodiscard]] std::size_t depth_of(Cell c) const;

  const Shield& shield_;
  const StaticFrameProblem& frame_;
  const StaticValues& terminal_;
  Observation observation_;
  DynamicGameSettings settings_;
  std::size_t agent_;
  Cell start_;
  std::vector<Cell> cells_;                                // within horizon + 1 moves, sorted
  std::vector<std::uint8_t> depth_;                        // aligned with cells_
  std::vector<std::vector<std::span<const Cell>>> reach_;  // [k][neighbour]: R_j(k | p_j)
  struct Threat {
    Cell target;
    std::uint32_t neighbour;  // index into observation_.neighbours
    Cell from;                // a position of that neighbour whose assumed reach holds target
    friend bool operator<(const Threat& a, const Threat& b) { return a.target < b.target; }
  };
  std::vector<std::vector<Threat>> threats_;  // [k], sorted by target
  double shield_penalty_;
};

}  // namespace pshield
