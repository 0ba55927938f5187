#pragma once
// Single-agent pretraining (the paper's "Training Phase"): each agent learns
// alone, on the map without other agents and, as for the paper's shielded
// baselines, without static obstacles unless asked. Two ways to get Q_i^tr:
// tabular Q-learning (Watkins; the settings of Jin et al. 2025: alpha 0.1,
// gamma 0.99), which also records the sample model M_i = {(s, a, r, s')};
// and exact value iteration on the known deterministic model.
//
// The agent's state is its cell and, for a collecting agent, which of its
// coins are left (bit k = its k-th coin). Actions are the motion model's
// moves (the paper's A_i, without stay).

#include <cstdint>
#include <optional>
#include <vector>

#include "pshield/models/scenario.hpp"

namespace pshield {

struct PretrainSettings {
  double alpha = 0.1;
  double gamma = 0.99;
  double epsilon_start = 1.0;  // exploration, decayed linearly over the episodes
  double epsilon_end = 0.05;
  int episodes = 3000;
  int max_steps = 0;        // per episode; 0: 4 x cells
  double tolerance = 1e-4;  // converged when no |dQ| exceeds it for `patience` episodes
  int patience = 50;
  bool with_obstacles = false;  // train on the real map instead of an empty one
  std::uint64_t seed = 1;
};

// The single-agent MDP of one agent of a scenario.
class AgentMdp {
 public:
  AgentMdp(const Scenario& scenario, std::size_t agent, bool with_obstacles);

  [[nodiscard]] std::size_t state_count() const noexcept { return cells_ * (std::size_t{1} << own_coins_.size()); }
  [[nodiscard]] std::size_t action_count() const noexcept { return moves_.size(); }
  [[nodiscard]] Action action(std::size_t k) const noexcept { return moves_[k]; }
  [[nodiscard]] std::size_t start() const noexcept;
  [[nodiscard]] std::size_t state(Cell cell, std::uint32_t coins_left) const noexcept {
    return static_cast<std::size_t>(coins_left) * cells_ + cell;
  }
  [[nodiscard]] Cell cell_of(std::size_t s) const noexcept { return static_cast<Cell>(s % cells_); }
  [[nodiscard]] bool terminal(std::size_t s) const noexcept;

  struct Outcome {
    std::size_t next;
    double reward;
  };
  [[nodiscard]] Outcome step(std::size_t s, std::size_t a) const noexcept;

 private:
  const Scenario* scenario_;
  std::size_t agent_;
  bool with_obstacles_;
  std::size_t cells_;
  std::vector<Action> moves_;
  std::vector<Cell> own_coins_;
  std::optional<Cell> goal_;
};

class QTable {
 public:
  QTable(std::size_t states, std::size_t actions) : actions_(actions), q_(states * actions, 0.0F) {}
  [[nodiscard]] float& at(std::size_t s, std::size_t a) noexcept { return q_[s * actions_ + a]; }
  [[nodiscard]] float at(std::size_t s, std::size_t a) const noexcept { return q_[s * actions_ + a]; }
  [[nodiscard]] float max(std::size_t s) const noexcept;
  [[nodiscard]] std::size_t argmax(std::size_t s) const noexcept;  // the first best action
  [[nodiscard]] std::size_t states() const noexcept { return q_.size() / actions_; }
  [[nodiscard]] std::size_t actions() const noexcept { return actions_; }

 private:
  std::size_t actions_;
  std::vector<float> q_;
};

// M_i: the transitions seen in training, queried as M(s, a).
class SampleModel {
 public:
  SampleModel(std::size_t states, std::size_t actions)
      : actions_(actions), seen_(states * actions, kUnseen), reward_(states * actions, 0) {}
  void record(std::size_t s, std::size_t a, double r, std::size_t next) {
    seen_[s * actions_ + a] = next;
    reward_[s * actions_ + a] = static_cast<float>(r);
  }
  struct Sample {
    double reward;
    std::size_t next;
  };
  [[nodiscard]] std::optional<Sample> query(std::size_t s, std::size_t a) const {
    const std::size_t k = s * actions_ + a;
    if (seen_[k] == kUnseen) return std::nullopt;
    return Sample{reward_[k], seen_[k]};
  }
  [[nodiscard]] std::size_t size() const;

 private:
  static constexpr std::size_t kUnseen = SIZE_MAX;
  std::size_t actions_;
  std::vector<std::size_t> seen_;
  std::vector<float> reward_;
};

struct Pretrained {
  QTable q;
  std::optional<SampleModel> model;  // Q-learning only
  int episodes = 0;                  // episodes (or sweeps) run
  bool converged = false;
};

[[nodiscard]] Pretrained pretrain_q_learning(const AgentMdp& mdp, const PretrainSettings& settings);
[[nodiscard]] Pretrained pretrain_exact(const AgentMdp& mdp, const PretrainSettings& settings);

}  // namespace pshield
