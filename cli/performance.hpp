#pragma once
// Performance evidence for certificates: a few seeded episodes of Ours on the
// certified scenario, with pretraining by exact dynamic programming (fast at
// fleet scale and deterministic), so that check-cert can re-run them and
// compare every figure but the timings.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pshield/runtime/simulator.hpp"
#include "pshield/synth/shield.hpp"

namespace pshield::cli {

struct PerformanceRequest {
  int episodes = 3;
  std::uint64_t seed = 1;
};

// The deterministic figures of one episode, as `run --json` and the
// certificate's evidence report them (no timings).
[[nodiscard]] nlohmann::ordered_json episode_figures(const EpisodeResult& r, std::uint64_t seed);

[[nodiscard]] nlohmann::ordered_json performance_evidence(const Shield& shield, const PerformanceRequest& request);

// Re-runs the evidence of a certificate and lists every difference (empty:
// it holds). Timings are not compared.
[[nodiscard]] std::vector<std::string> check_performance(const Shield& shield, const nlohmann::json& evidence,
                                                         const std::string& file);

}  // namespace pshield::cli
