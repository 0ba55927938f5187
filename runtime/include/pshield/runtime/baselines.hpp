#pragma once
// Controllers built on pretrained tables.
//
// MIS, the minimal interference shield (ElSayed-Aly et al. 2021): follow
// argmax Q_i^tr, and let the shield replace an unsafe action by stay (k = 1).
// The shield itself is applied by the simulator, as for every method.

#include <chrono>
#include <functional>
#include <vector>

#include "pshield/runtime/pretrain.hpp"
#include "pshield/runtime/simulator.hpp"
#include "pshield/runtime/static_shield.hpp"

namespace pshield {

// Q_i^tr for every agent of a scenario, with the time it took (T_pre).
struct PretrainedFleet {
  std::vector<AgentMdp> mdps;
  std::vector<Pretrained> tables;
  double seconds = 0;
};

enum class PretrainMethod : std::uint8_t { q_learning, exact };

// Q^tr for every agent, on `threads` threads (the tables do not depend on
// it). `progress`, when given, is called with (agents done, agents) from the
// calling thread only.
[[nodiscard]] PretrainedFleet pretrain_fleet(const Scenario& scenario, PretrainMethod method,
                                             const PretrainSettings& settings, int threads = 1,
                                             const std::function<void(std::size_t, std::size_t)>& progress = {});

// The index of the largest of `values`, ties (within `tolerance`) broken
// uniformly with `rng`: the baselines' tie-breaking, so that two agents in a
// mirror-symmetric meeting do not mirror each other for ever.
[[nodiscard]] std::size_t argmax_random_ties(std::span<const float> values, Rng& rng, float tolerance = 1e-4F);

class MisController final : public Controller {
 public:
  explicit MisController(const PretrainedFleet& fleet) : fleet_(fleet) {}
  [[nodiscard]] std::string_view name() const override { return "mis"; }
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  [[nodiscard]] Action propose(std::size_t agent, const Observation& observation) override;

  // The agent's MDP state as it knows it (its cell and its coins left),
  // updated from the observation.
  [[nodiscard]] std::size_t known_state(std::size_t agent, const Observation& observation);

 private:
  const PretrainedFleet& fleet_;
  const Scenario* scenario_ = nullptr;
  std::vector<std::uint32_t> coins_left_;  // per agent: what it knows of its own coins
};

// The Dyna-Q shield (Jin, Krasowski, Vanneaux 2025): follow argmax Q_i^tr
// while its greedy rollout is safe for k steps on the real map (walls,
// believed hazards, and every cell the deployed shield forbids because of an
// observed agent, Shield::forbids: a mobile neighbour's one-step reach, a
// parked one's cell), treated as static obstacles; otherwise re-plan on the
// local frame R_{i,k} with sampled model-based Q-learning
// (StaticFrameProblem::solve_sampled) and act on it, epsilon-greedily: Dyna-Q
// is an online learner whose behaviour policy explores (Sutton and Barto's
// Dyna-Q acts epsilon-greedily), and without it two agents in a
// mirror-symmetric meeting re-plan the same way for ever (measured:
// docs/benchmarks.md). Ties between equally valued moves, and exploration,
// draw from the agent's own seeded generator.
class DynaQController final : public Controller {
 public:
  // explore: the probability of a uniformly drawn move in a re-planned step.
  DynaQController(const Shield& shield, const PretrainedFleet& fleet, StaticShieldSettings settings,
                  double explore = kDefaultExplore)
      : shield_(shield), fleet_(fleet), settings_(settings), explore_(explore) {}
  static constexpr double kDefaultExplore = 0.1;
  [[nodiscard]] std::string_view name() const override { return "dynaq"; }
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  [[nodiscard]] Action propose(std::size_t agent, const Observation& observation) override;

  [[nodiscard]] std::uint64_t replans() const noexcept { return replans_; }

 private:
  const Shield& shield_;
  const PretrainedFleet& fleet_;
  StaticShieldSettings settings_;
  double explore_;
  MisController mis_{fleet_};
  const Scenario* scenario_ = nullptr;
  std::vector<Rng> rngs_;  // per agent
  std::uint64_t replans_ = 0;
};

}  // namespace pshield
