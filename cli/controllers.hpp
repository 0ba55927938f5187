#pragma once
// The methods `pshield run` deploys, built one way for every subcommand that
// runs episodes (run, optimal --compare).

#include <memory>
#include <string>

#include "policy.hpp"
#include "pshield/runtime/ours.hpp"
#include "pshield/runtime/simulator.hpp"

namespace pshield::cli {

struct MethodSettings {
  int k_stat = 1;
  int k_dyna = 0;
  bool exact = false;                                   // ours: exact dynamic programming for the games
  bool protocol = true;                                 // ours: the conflict protocol
  ProtocolKind protocol_kind = ProtocolKind::priority;  // ours: how it breaks symmetry
  DynamicGameSettings::Penalty penalty = DynamicGameSettings::Penalty::paper;  // ours: r_shield
  bool passage_first = true;                                                   // ours: OursSettings::passage_first
};

// Whether the method needs a trained policy (everything but greedy and random).
[[nodiscard]] bool method_is_learned(const std::string& method);

// The controller of one method: ours, mis, dynaq, dmps, iql (with a policy
// of the matching kind), greedy or random. The controller refers to shield
// and policy, which must outlive it.
[[nodiscard]] std::unique_ptr<Controller> make_controller(const std::string& method, const Shield& shield,
                                                          const TrainedPolicy* policy, const MethodSettings& settings);

}  // namespace pshield::cli
