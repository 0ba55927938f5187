#include "policy.hpp"

#include <array>
#include <cstring>

#include "pshield/models/error.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/verify/certificate.hpp"

namespace pshield::cli {

namespace {

constexpr std::string_view kFormat = "pshield-policy/1";
constexpr std::string_view kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64(std::string_view in) {
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < in.size(); i += 3) {
    std::uint32_t v = static_cast<std::uint8_t>(in[i]) << 16U;
    if (i + 1 < in.size()) v |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(in[i + 1])) << 8U;
    if (i + 2 < in.size()) v |= static_cast<std::uint8_t>(in[i + 2]);
    out += kAlphabet[v >> 18U & 63U];
    out += kAlphabet[v >> 12U & 63U];
    out += i + 1 < in.size() ? kAlphabet[v >> 6U & 63U] : '=';
    out += i + 2 < in.size() ? kAlphabet[v & 63U] : '=';
  }
  return out;
}

std::optional<std::string> unbase64(std::string_view in) {
  if (in.size() % 4 != 0) return std::nullopt;
  std::string out;
  out.reserve(in.size() / 4 * 3);
  for (std::size_t i = 0; i < in.size(); i += 4) {
    std::uint32_t v = 0;
    int pad = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const char c = in[i + k];
      std::uint32_t d = 0;
      if (c == '=' && i + 4 == in.size() && k >= 2) {
        ++pad;
      } else if (const auto p = kAlphabet.find(c); p != std::string_view::npos && pad == 0) {
        d = static_cast<std::uint32_t>(p);
      } else {
        return std::nullopt;
      }
      v = v << 6U | d;
    }
    out += static_cast<char>(v >> 16U & 255U);
    if (pad < 2) out += static_cast<char>(v >> 8U & 255U);
    if (pad < 1) out += static_cast<char>(v & 255U);
  }
  return out;
}

std::string floats_to_base64(std::span<const float> v) {
  static_assert(std::endian::native == std::endian::little, "policy files store little-endian floats");
  return base64({reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)});
}

std::string digest(const Scenario& sc) {
  return sha256_hex(canonical_scenario_text(sc));
}

[[noreturn]] void malformed(const std::string& file, const std::string& ptr, const std::string& what) {
  throw Error(errc::policy_malformed, {file, ptr, 0, 0}, what);
}

const nlohmann::json& need(const nlohmann::json& j, const char* key, const std::string& file, const std::string& ptr) {
  if (!j.is_object() || !j.contains(key)) malformed(file, ptr + "/" + key, "the required field is missing");
  return j.at(key);
}

template <typename T>
T get(const nlohmann::json& j, const char* key, const std::string& file, const std::string& ptr) {
  const nlohmann::json& v = need(j, key, file, ptr);
  try {
    return v.get<T>();
  } catch (const nlohmann::json::exception&) {
    malformed(file, ptr + "/" + key, "has the wrong type: " + brief_json(v));
  }
}

std::vector<float> floats(const nlohmann::json& j, const char* key, const std::string& file, const std::string& ptr) {
  const auto raw = unbase64(get<std::string>(j, key, file, ptr));
  if (!raw || raw->size() % sizeof(float) != 0) malformed(file, ptr + "/" + key, "is not base64 of float32 values");
  std::vector<float> v(raw->size() / sizeof(float));
  // An empty list has no buffer to copy into (memcpy to null is undefined).
  if (!v.empty()) std::memcpy(v.data(), raw->data(), raw->size());
  return v;
}

}  // namespace

TrainedPolicy train_policy(const Scenario& scenario, const PolicyRequest& request, const TrainProgress& progress) {
  TrainedPolicy out{request, std::nullopt, std::nullopt};
  if (request.method == "iql") {
    IqlSettings s;
    s.seed = request.seed;
    if (request.episodes > 0) s.episodes = request.episodes;
    out.iql = train_iql(Shield(scenario), s, [&](std::size_t d, std::size_t n) {
      if (progress) progress(d, n, "episodes");
    });
    return out;
  }
  // --pretrain auto: the paper's tabular Q-learning on the empty map for the
  // paper's small maps, exact dynamic programming with the walls on large
  // ones (docs/algorithms.md, "Pretraining"). The policy records the choice.
  if (out.request.pretrain == "auto") {
    const bool small = scenario.grid().cell_count() < kAutoPretrainCells;
    out.request.pretrain = small ? "q-learning" : "exact";
    if (!small) out.request.with_obstacles = true;
  }
  PretrainSettings s;
  s.seed = out.request.seed;
  s.with_obstacles = out.request.with_obstacles;
  if (out.request.episodes > 0) s.episodes = out.request.episodes;
  out.fleet =
      pretrain_fleet(scenario, out.request.pretrain == "exact" ? PretrainMethod::exact : PretrainMethod::q_learning, s,
                     out.request.threads, [&](std::size_t d, std::size_t n) {
                       if (progress) progress(d, n, "agents");
                     });
  return out;
}

nlohmann::ordered_json policy_to_json(const Scenario& scenario, const TrainedPolicy& policy) {
  nlohmann::ordered_json agents = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < scenario.agents().size(); ++i) {
    nlohmann::ordered_json a{{"name", scenario.agents()[i].name}};
    if (policy.fleet) {
      const Pretrained& p = policy.fleet->tables[i];
      a["episodes"] = p.episodes;
      a["converged"] = p.converged;
      if (p.q.dense()) {
        a["table"] = {{"kind", "dense"},
                      {"states", p.q.states()},
                      {"actions", p.q.actions()},
                      {"q_f32_base64", floats_to_base64(p.q.dense_entries())}};
      } else {
        a["table"] = {{"kind", "exact"}, {"states", p.q.states()}, {"actions", p.q.actions()}};
      }
    } else {
      nlohmann::ordered_json entries = nlohmann::ordered_json::array();
      std::vector<std::pair<std::string, const std::vector<float>*>> sorted;
      for (const auto& [k, q] : policy.iql->tables[i]) sorted.emplace_back(k, &q);
      std::sort(sorted.begin(), sorted.end());  // a deterministic file for a deterministic training
      for (const auto& [k, q] : sorted) entries.push_back({base64(k), floats_to_base64(*q)});
      a["observations"] = entries;
    }
    agents.push_back(a);
  }
  const PolicyRequest& r = policy.request;
  return {{"format", kFormat},
          {"method", r.method},
          {"scenario", scenario.name()},
          {"scenario_sha256", digest(scenario)},
          {"training",
           {{"pretrain", r.method == "iql" ? "iql" : r.pretrain},
            {"with_obstacles", r.with_obstacles},
            {"episodes", r.episodes},
            {"seed", r.seed},
            {"t_pre_s", policy.seconds()}}},
          {"agents", agents}};
}

TrainedPolicy load_policy(const std::string& file, const Scenario& scenario, int threads) {
  return parse_policy(read_input_file(file), file, scenario, threads);
}

TrainedPolicy parse_policy(std::string_view text, const std::string& file, const Scenario& scenario, int threads) {
  const nlohmann::json j = parse_json_text(text, file);
  if (!j.is_object()) malformed(file, "", "a policy is a JSON object");
  for (const auto& [key, value] : j.items()) {
    static const std::array<std::string_view, 6> known{"format",          "method",   "scenario",
                                                       "scenario_sha256", "training", "agents"};
    if (std::find(known.begin(), known.end(), key) == known.end()) malformed(file, "/" + key, "unknown field");
  }
  if (get<std::string>(j, "format", file, "") != kFormat) malformed(file, "/format", "not a pshield-policy/1");
  TrainedPolicy out;
  out.request.method = get<std::string>(j, "method", file, "");
  if (out.request.method != "ours" && out.request.method != "iql") {
    malformed(file, "/method", "is neither \"ours\" nor \"iql\"");
  }
  if (get<std::string>(j, "scenario_sha256", file, "") != digest(scenario)) {
    throw Error(errc::policy_mismatch, {file, "/scenario_sha256", 0, 0},
                "the policy was trained for another scenario (\"" + get<std::string>(j, "scenario", file, "") +
                    "\", or an edited version of it)");
  }
  const nlohmann::json& training = need(j, "training", file, "");
  out.request.pretrain = get<std::string>(training, "pretrain", file, "/training");
  out.request.with_obstacles = get<bool>(training, "with_obstacles", file, "/training");
  out.request.episodes = get<int>(training, "episodes", file, "/training");
  out.request.seed = get<std::uint64_t>(training, "seed", file, "/training");
  const double seconds = get<double>(training, "t_pre_s", file, "/training");
  const nlohmann::json& agents = need(j, "agents", file, "");
  if (!agents.is_array() || agents.size() != scenario.agents().size()) {
    malformed(file, "/agents", "needs one entry per agent of the scenario");
  }
  if (out.request.method == "ours") {
    if (out.request.pretrain != "q-learning" && out.request.pretrain != "exact") {
      malformed(file, "/training/pretrain", "is neither \"q-learning\" nor \"exact\"");
    }
    struct {
      std::vector<AgentMdp> mdps;
      std::vector<std::optional<Pretrained>> tables;
    } fleet;
    PretrainSettings settings;
    settings.with_obstacles = out.request.with_obstacles;
    for (std::size_t i = 0; i < agents.size(); ++i) {
      const std::string ptr = "/agents/" + std::to_string(i);
      fleet.mdps.emplace_back(scenario, i, out.request.with_obstacles);
      const AgentMdp& mdp = fleet.mdps.back();
      const nlohmann::json& t = need(agents[i], "table", file, ptr);
      const auto kind = get<std::string>(t, "kind", file, ptr + "/table");
      if (get<std::size_t>(t, "states", file, ptr + "/table") != mdp.state_count() ||
          get<std::size_t>(t, "actions", file, ptr + "/table") != mdp.action_count()) {
        malformed(file, ptr + "/table", "its size does not match the agent's states and moves");
      }
      if (kind == "exact") {
        fleet.tables.emplace_back(std::nullopt);
      } else if (kind == "dense") {
        const std::vector<float> q = floats(t, "q_f32_base64", file, ptr + "/table");
        if (q.size() != mdp.state_count() * mdp.action_count()) {
          malformed(file, ptr + "/table/q_f32_base64", "holds the wrong number of values");
        }
        Pretrained p{QTable(mdp.state_count(), mdp.action_count()), std::nullopt,
                     get<int>(agents[i], "episodes", file, ptr), get<bool>(agents[i], "converged", file, ptr)};
        for (std::size_t s = 0; s < mdp.state_count(); ++s) {
          for (std::size_t a = 0; a < mdp.action_count(); ++a) p.q.at(s, a) = q[s * mdp.action_count() + a];
        }
        fleet.tables.emplace_back(std::move(p));
      } else {
        malformed(file, ptr + "/table/kind", "is neither \"dense\" nor \"exact\"");
      }
    }
    // The exact tables are recomputed (deterministic: the same tables), in one go.
    bool any_exact = false;
    for (const auto& t : fleet.tables) any_exact = any_exact || !t;
    if (any_exact) {
      PretrainedFleet exact = pretrain_fleet(scenario, PretrainMethod::exact, settings, threads);
      for (std::size_t i = 0; i < fleet.tables.size(); ++i) {
        if (!fleet.tables[i]) fleet.tables[i] = std::move(exact.tables[i]);
      }
    }
    PretrainedFleet done;
    done.mdps = std::move(fleet.mdps);
    done.seconds = seconds;
    for (auto& t : fleet.tables) done.tables.push_back(std::move(*t));
    out.fleet = std::move(done);
    return out;
  }
  IqlPolicy iql;
  iql.seconds = seconds;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const std::string ptr = "/agents/" + std::to_string(i) + "/observations";
    const nlohmann::json& obs = need(agents[i], "observations", file, "/agents/" + std::to_string(i));
    if (!obs.is_array()) malformed(file, ptr, "is a list of [key, values] pairs");
    const std::size_t moves = scenario.policy_actions(i).size();
    auto& table = iql.tables.emplace_back();
    for (std::size_t k = 0; k < obs.size(); ++k) {
      const std::string at = ptr + "/" + std::to_string(k);
      if (!obs[k].is_array() || obs[k].size() != 2 || !obs[k][0].is_string() || !obs[k][1].is_string()) {
        malformed(file, at, "is not a [key, values] pair of strings");
      }
      const auto key = unbase64(obs[k][0].get<std::string>());
      const nlohmann::json wrap{{"v", obs[k][1]}};
      std::vector<float> q = floats(wrap, "v", file, at);
      if (!key || q.size() != moves) malformed(file, at, "has a bad key or the wrong number of values");
      table.emplace(*key, std::move(q));
    }
  }
  out.iql = std::move(iql);
  return out;
}

}  // namespace pshield::cli
