#pragma once
// Controllers built on pretrained tables.
//
// MIS, the minimal interference shield (ElSayed-Aly et al. 2021): follow
// argmax Q_i^tr, and let the shield replace an unsafe action by stay (k = 1).
// The shield itself is applied by the simulator, as for every method.

#include <chrono>
#include <vector>

#include "pshield/runtime/pretrain.hpp"
#include "pshield/runtime/simulator.hpp"

namespace pshield {

// Q_i^tr for every agent of a scenario, with the time it took (T_pre).
struct PretrainedFleet {
  std::vector<AgentMdp> mdps;
  std::vector<Pretrained> tables;
  double seconds = 0;
};

enum class PretrainMethod : std::uint8_t { q_learning, exact };

[[nodiscard]] PretrainedFleet pretrain_fleet(const Scenario& scenario, PretrainMethod method,
                                             const PretrainSettings& settings);

class MisController final : public Controller {
 public:
  explicit MisController(const PretrainedFleet& fleet) : fleet_(fleet) {}
  [[nodiscard]] std::string_view name() const override { return "mis"; }
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  [[nodiscard]] Action propose(std::size_t agent, const Observation& observation) override;

 private:
  const PretrainedFleet& fleet_;
  const Scenario* scenario_ = nullptr;
  std::vector<std::uint32_t> coins_left_;  // per agent: what it knows of its own coins
};

}  // namespace pshield
