#include "performance.hpp"

#include "format.hpp"

#include <algorithm>

#include "pshield/models/error.hpp"
#include "pshield/runtime/ours.hpp"

namespace pshield::cli {

nlohmann::ordered_json episode_figures(const EpisodeResult& r, std::uint64_t seed) {
  return {{"seed", seed},
          {"return", r.total_return},
          {"steps", r.steps ? nlohmann::ordered_json(*r.steps) : nlohmann::ordered_json(nullptr)},
          {"success", r.success_share()},
          {"collisions", r.collisions},
          {"interventions", r.interventions},
          {"protocol_activations", r.protocol_activations}};
}

nlohmann::ordered_json performance_evidence(const Shield& shield, const PerformanceRequest& request) {
  const Scenario& sc = shield.scenario();
  const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::exact, {});
  OursSettings os;
  os.stat.horizon = sc.horizons().stat;
  os.dyna.horizon = sc.horizons().dyna;
  OursController ours(shield, fleet, os);
  nlohmann::ordered_json episodes = nlohmann::ordered_json::array();
  double sum_return = 0;
  double sum_success = 0;
  double t_dep = 0;
  std::uint64_t collisions = 0;
  for (int e = 0; e < request.episodes; ++e) {
    const std::uint64_t seed = request.seed + static_cast<std::uint64_t>(e);
    const Episode ep = run_episode(shield, ours, {.seed = seed, .record_trace = false});
    const EpisodeResult& r = ep.result;
    const double success = r.success_share();
    episodes.push_back(episode_figures(r, seed));
    sum_return += r.total_return;
    sum_success += success;
    t_dep += r.decision_seconds;
    collisions += r.collisions;
  }
  const double n = std::max(1, request.episodes);
  return {{"method", "ours"},
          {"pretrain", "exact"},
          {"k_stat", sc.horizons().stat},
          {"k_dyna", sc.horizons().dyna},
          {"seed", request.seed},
          {"episodes", episodes},
          {"mean_return", sum_return / n},
          {"mean_success", sum_success / n},
          {"collisions", collisions},
          {"t_pre_s", fleet.seconds},
          {"t_dep_s", t_dep / n}};
}

std::vector<std::string> check_performance(const Shield& shield, const nlohmann::json& evidence,
                                           const std::string& file) {
  auto fail = [&](const std::string& ptr, const std::string& what) {
    throw Error(errc::cert_malformed, {file, "/performance" + ptr, 0, 0}, what);
  };
  if (!evidence.is_object()) fail("", "is an object");
  // value() would throw nlohmann's type_error for a field that is not a string.
  const auto text = [&](const char* key) {
    return evidence.contains(key) && evidence[key].is_string() ? evidence[key].get<std::string>() : std::string();
  };
  if (text("method") != "ours" || text("pretrain") != "exact") {
    fail("/method", "only method ours with exact pretraining is re-checkable");
  }
  if (!evidence.contains("seed") || !evidence["seed"].is_number_unsigned()) fail("/seed", "an unsigned integer");
  if (!evidence.contains("episodes") || !evidence["episodes"].is_array()) fail("/episodes", "a list");
  PerformanceRequest request;
  request.seed = evidence["seed"].get<std::uint64_t>();
  request.episodes = static_cast<int>(std::min<std::size_t>(evidence["episodes"].size(), 1000));
  nlohmann::json again = nlohmann::json::parse(performance_evidence(shield, request).dump());
  nlohmann::json given = evidence;
  std::vector<std::string> problems;
  for (nlohmann::json* j : {&again, &given}) {
    j->erase("t_pre_s");
    j->erase("t_dep_s");
    // certify writes reals tidied (cli/format.hpp); older files may not be.
    tidy_numbers(*j);
  }
  if (again != given) {
    for (const auto& [key, value] : again.items()) {
      if (!given.contains(key) || given[key] != value) {
        problems.push_back("performance evidence: /performance/" + key + " is " +
                           (given.contains(key) ? given[key].dump() : std::string("missing")) + ", re-running gives " +
                           value.dump());
      }
    }
    for (const auto& [key, value] : given.items()) {
      if (!again.contains(key)) problems.push_back("performance evidence: unknown field /performance/" + key);
    }
  }
  return problems;
}

}  // namespace pshield::cli
