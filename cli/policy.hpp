#pragma once
// Policies on disk, pshield-policy/1 (docs/formats/policy.md): what
// `pshield train` writes and `pshield run --policy` reads.
//   - method "ours": the single-agent tables Q_i^tr that Ours, MIS, the
//     Dyna-Q shield and DMPS deploy. A Q-learning table is stored densely
//     (float32, little-endian, base64); an exact one is not stored at all but
//     recomputed on load by the same deterministic dynamic programming, which
//     is what keeps a fleet's file small.
//   - method "iql": each agent's table over observation keys.
// A policy names the SHA-256 of its scenario's canonical text; loading it for
// another scenario is an error (pshield.policy.E002).

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "pshield/runtime/baselines.hpp"
#include "pshield/runtime/iql.hpp"

namespace pshield::cli {

// --pretrain auto trains by Q-learning below this many cells, exactly (with the
// walls) from it on: the paper's maps have 81 and 169 cells, MovingAI's 1024 and more.
inline constexpr std::size_t kAutoPretrainCells = 1024;

struct PolicyRequest {
  std::string method = "ours";    // ours | iql
  std::string pretrain = "auto";  // ours: auto | q-learning | exact (auto is resolved by train_policy)
  bool with_obstacles = false;
  int episodes = 0;  // 0: the method's default
  std::uint64_t seed = 1;
  int threads = 1;  // ours: agents train independently, on this many threads
};

struct TrainedPolicy {
  PolicyRequest request;
  std::optional<PretrainedFleet> fleet;  // ours
  std::optional<IqlPolicy> iql;          // iql
  [[nodiscard]] double seconds() const { return fleet ? fleet->seconds : iql->seconds; }
};

// `progress`: (units done, units, unit name), for a progress bar.
using TrainProgress = std::function<void(std::size_t, std::size_t, const char*)>;
[[nodiscard]] TrainedPolicy train_policy(const Scenario& scenario, const PolicyRequest& request,
                                         const TrainProgress& progress = {});
[[nodiscard]] nlohmann::ordered_json policy_to_json(const Scenario& scenario, const TrainedPolicy& policy);
// \throws Error (pshield.policy.E001 / E002, json errors) naming the file.
[[nodiscard]] TrainedPolicy load_policy(const std::string& file, const Scenario& scenario, int threads = 1);
// The same from the file's text (`file` names it in errors).
[[nodiscard]] TrainedPolicy parse_policy(std::string_view text, const std::string& file, const Scenario& scenario,
                                         int threads = 1);

}  // namespace pshield::cli
