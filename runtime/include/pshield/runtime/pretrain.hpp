#pragma once
// Single-agent pretraining (the paper's "Training Phase"): each agent learns
// alone, on the map without other agents and, as for the paper's shielded
// baselines, without static obstacles unless asked. Two ways to get Q_i^tr:
// tabular Q-learning (Watkins; the settings of Jin et al. 2025: alpha 0.1,
// gamma 0.99), which also records the sample model M_i = {(s, a, r, s')};
// and exact value iteration on the known deterministic model.
//
// The agent's state is its cell and, for a collecting agent, which of its
// coins are left (bit k = its k-th coin). Actions are the scenario's policy
// actions: the motion model's moves (the paper's A_i), then stay under
// episode.actions "with_stay".

#include <cstdint>
#include <optional>
#include <span>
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
  // Where move a takes the agent from cell p on the training map (the empty
  // map stops only at the border); nullopt when it bumps.
  [[nodiscard]] std::optional<Cell> move(Cell p, std::size_t a) const noexcept;
  // The same from p's coordinates c (\pre c is p's): loops over every move
  // of one cell convert it once.
  [[nodiscard]] std::optional<Cell> move(Coord c, std::size_t a) const noexcept {
    const Grid& g = scenario_->grid();
    if (with_obstacles_) return motion_.step(g, c, moves_[a]);
    const Delta d = delta(moves_[a]);
    const Coord n{c.x + d.dx, c.y + d.dy};
    if (!g.on_map(n)) return std::nullopt;
    return g.index(n);
  }

  [[nodiscard]] const Scenario& scenario() const noexcept { return *scenario_; }
  [[nodiscard]] std::size_t agent() const noexcept { return agent_; }
  [[nodiscard]] bool with_obstacles() const noexcept { return with_obstacles_; }
  [[nodiscard]] std::size_t cells() const noexcept { return cells_; }
  [[nodiscard]] const std::optional<Cell>& goal() const noexcept { return goal_; }
  [[nodiscard]] std::uint32_t coins_of(std::size_t s) const noexcept { return static_cast<std::uint32_t>(s / cells_); }

 private:
  const Scenario* scenario_;
  std::size_t agent_;
  bool with_obstacles_;
  std::size_t cells_;
  MotionModel motion_;  // the agent's, kept for move()
  std::vector<Action> moves_;
  std::vector<Cell> own_coins_;
  std::optional<Cell> goal_;
};

// Q_i(s, a). Two representations with one interface:
//   - dense: a float per state and action (what Q-learning learns);
//   - value-backed: a float V(s) per state, with Q(s, a) = r(s, a) +
//     gamma V(s') computed from the agent's own deterministic model. Exact
//     dynamic programming produces this form; it is 1/|A| of the memory
//     (a 256 x 256 map: 256 KiB per agent instead of 1 MiB), which is what
//     keeps a fleet of hundreds of agents practical;
//   - metric-backed: for a goal agent trained on the empty map V depends on
//     the step metric's distance to the goal alone, so the table keeps V per
//     distance (a few hundred floats on a 256 x 256 map) and no per-cell data.
class QTable {
 public:
  QTable(std::size_t states, std::size_t actions) : actions_(actions), q_(states * actions, 0.0F) {}
  QTable(const AgentMdp& mdp, std::vector<float> values, double gamma);
  QTable(const AgentMdp& mdp, Cell goal, std::vector<float> by_distance, double gamma);

  // \pre dense().
  [[nodiscard]] float& at(std::size_t s, std::size_t a) noexcept { return q_[s * actions_ + a]; }
  [[nodiscard]] float at(std::size_t s, std::size_t a) const noexcept;
  [[nodiscard]] float max(std::size_t s) const noexcept;
  [[nodiscard]] std::size_t argmax(std::size_t s) const noexcept;  // the first best action
  [[nodiscard]] std::size_t states() const noexcept { return mdp_ ? mdp_->state_count() : q_.size() / actions_; }
  [[nodiscard]] std::size_t actions() const noexcept { return actions_; }
  [[nodiscard]] bool dense() const noexcept { return !mdp_; }
  // V(s) of a value-backed table. \pre !dense().
  [[nodiscard]] std::span<const float> values() const noexcept { return values_; }
  [[nodiscard]] std::span<const float> dense_entries() const noexcept { return q_; }
  [[nodiscard]] std::size_t bytes() const noexcept {
    return (q_.size() + values_.size() + by_distance_.size()) * sizeof(float);
  }

 private:
  std::size_t actions_;
  std::vector<float> q_;
  std::optional<AgentMdp> mdp_;  // value-backed only
  [[nodiscard]] float value(std::size_t s) const noexcept;
  std::vector<float> values_;
  std::optional<Cell> goal_;        // metric-backed only
  std::vector<float> by_distance_;  // metric-backed only
  double gamma_ = 0;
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
// Exact dynamic programming on the known deterministic model; the table is
// value-backed. For a goal task whose rewards make the shortest path optimal
// (step <= 0, goal >= 0, obstacle <= 0) it is one breadth-first search from
// the goal with V in closed form (exact_values_by_distance); otherwise value
// iteration to the tolerance (exact_values_by_iteration).
[[nodiscard]] Pretrained pretrain_exact(const AgentMdp& mdp, const PretrainSettings& settings);
// V(s) by value iteration, and the number of sweeps.
[[nodiscard]] std::vector<float> exact_values_by_iteration(const AgentMdp& mdp, const PretrainSettings& settings,
                                                           int* sweeps = nullptr, bool* converged = nullptr);
// V(s) from the BFS distance to the goal, when it applies (nullopt otherwise).
// `blocked` cells are taken out of the map (their value is that of staying
// away for ever); `distances`, when given, receives the BFS distances (-1:
// the goal is not reachable).
[[nodiscard]] std::optional<std::vector<float>> exact_values_by_distance(
    const AgentMdp& mdp, const PretrainSettings& settings, std::span<const Cell> blocked = {},
    std::vector<std::int32_t>* distances = nullptr);

}  // namespace pshield
