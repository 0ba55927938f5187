#pragma once
// The IQL baseline (Tan 1993; the paper's eq. IQlearningUpdate): every agent
// learns its own table Q_i(o_i(s), a_i) while all of them act at once in the
// shared map, with collision penalties and without any shield. Its
// observation key is the agent's own state (cell and coins left) and the
// positions of the neighbours it senses, relative to it. Deployed greedily and
// unshielded (IqlController::shielded() is false), so its collisions are
// reported, not prevented.

#include <cstdint>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "pshield/runtime/baselines.hpp"

namespace pshield {

struct IqlSettings {
  double alpha = 0.1;
  double gamma = 0.99;
  double epsilon_start = 1.0;  // decayed linearly over the episodes
  double epsilon_end = 0.05;
  int episodes = 2000;
  int max_steps = 0;  // per episode; 0: the scenario's max_steps
  std::uint64_t seed = 1;
};

struct IqlPolicy {
  // Per agent: observation key -> Q over the agent's moves.
  std::vector<std::unordered_map<std::string, std::vector<float>>> tables;
  double seconds = 0;  // T_pre
  int episodes = 0;
  std::uint64_t training_collisions = 0;
};

// The observation key of o for agent o.agent in state `state` of its MDP.
[[nodiscard]] std::string iql_key(const Scenario& scenario, const Observation& o, std::size_t state);

// `progress`, when given, is called with (episodes done, episodes).
[[nodiscard]] IqlPolicy train_iql(const Shield& shield, const IqlSettings& settings,
                                  const std::function<void(std::size_t, std::size_t)>& progress = {});

class IqlController final : public Controller {
 public:
  IqlController(const Shield& shield, const IqlPolicy& policy);
  [[nodiscard]] std::string_view name() const override { return "iql"; }
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  [[nodiscard]] Action propose(std::size_t agent, const Observation& observation) override;
  [[nodiscard]] bool shielded() const override { return false; }
  [[nodiscard]] std::uint64_t unseen_observations() const noexcept { return unseen_; }

 private:
  const Shield& shield_;
  const IqlPolicy& policy_;
  PretrainedFleet mdps_only_;  // the agents' MDPs, for their task states
  MisController known_{mdps_only_};
  std::uint64_t unseen_ = 0;
};

}  // namespace pshield
