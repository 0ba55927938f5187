#include "pshield/verify/certificate.hpp"

#include <openssl/evp.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>

#include "pshield/models/error.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield_verify_version.hpp"

namespace pshield {

using nlohmann::json;
using ojson = nlohmann::ordered_json;

std::string_view to_string(Method m) noexcept {
  return m == Method::compositional ? "compositional" : "exhaustive";
}

std::string sha256_hex(std::string_view data) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(data.data(), data.size(), digest, &len, EVP_sha256(), nullptr);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < len; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 15];
  }
  return out;
}

std::string scenario_digest(const Scenario& scenario) {
  return sha256_hex(canonical_scenario_text(scenario));
}

std::string map_digest(const Grid& grid) {
  std::string text = std::to_string(grid.width()) + "x" + std::to_string(grid.height()) + "\n";
  for (const auto& row : grid.to_rows()) text += row + "\n";
  return sha256_hex(text);
}

std::uint64_t peak_memory_bytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  }
  return 0;
}

CertifyRun certify(const Shield& shield, const CertifyOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  CertifyRun run;
  using Choice = CertifyOptions::Choice;
  if (options.method != Choice::exhaustive) {
    run.method = Method::compositional;
    run.compositional = check_compositional(shield);
    run.verdict = run.compositional->verdict;
  }
  if (options.method == Choice::exhaustive ||
      (options.method == Choice::automatic && run.verdict == Verdict::inconclusive)) {
    if (options.method == Choice::automatic) run.fallback_reason = run.compositional->reason;
    const detail::StateCodec codec(shield.scenario());
    if (options.method == Choice::exhaustive ||
        codec.space() <= static_cast<long double>(options.exhaustive.max_states)) {
      run.method = Method::exhaustive;
      run.exhaustive = check_exhaustive(shield, options.exhaustive);
      run.verdict = run.exhaustive->verdict;
    }
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.peak_memory_bytes = peak_memory_bytes();
  return run;
}

namespace {

ojson xy(const Grid& g, Cell c) {
  const Coord p = g.coord(c);
  return ojson::array({p.x, p.y});
}

ojson trace_json(const Scenario& sc, const Counterexample& cex) {
  const Grid& g = sc.grid();
  ojson steps = ojson::array();
  for (std::size_t t = 0; t < cex.states.size(); ++t) {
    const JointState& s = cex.states[t];
    ojson step;
    ojson pos = ojson::array();
    for (Cell c : s.positions) pos.push_back(xy(g, c));
    step["positions"] = pos;
    if (!s.coin_present.empty()) step["coins_present"] = s.coin_present;
    if (sc.episode().on_done == OnDone::vanish) step["on_grid"] = s.on_grid;
    if (t < cex.actions.size()) {
      ojson props = ojson::array();
      ojson acts = ojson::array();
      for (Action a : cex.proposals[t]) props.push_back(to_string(a));
      for (Action a : cex.actions[t]) acts.push_back(to_string(a));
      step["proposals"] = props;
      step["actions"] = acts;
    }
    steps.push_back(step);
  }
  const Violation& v = cex.violation;
  ojson agents = ojson::array({sc.agents()[v.agent].name});
  if (v.other != v.agent) agents.push_back(sc.agents()[v.other].name);
  ojson out;
  out["steps"] = steps;
  out["violation"] = {{"kind", to_string(v.kind)},
                      {"step", cex.actions.empty() ? 0 : cex.actions.size() - 1},
                      {"agents", agents},
                      {"cell", xy(g, v.cell)},
                      {"message", describe(sc, v)}};
  return out;
}

Action parse_action(const json& j, const std::string& file, const std::string& ptr) {
  if (j.is_string()) {
    if (auto a = action_from_string(j.get<std::string>())) return *a;
  }
  throw Error(errc::cert_malformed, {file, ptr, 0, 0}, "expected an action name, found " + brief_json(j));
}

const json& field(const json& j, std::string_view key, const std::string& file, const std::string& ptr) {
  if (!j.is_object() || !j.contains(key)) {
    throw Error(errc::cert_malformed, {file, ptr + "/" + std::string(key), 0, 0}, "the required field is missing");
  }
  return j.at(key);
}

}  // namespace

ojson make_certificate(const Shield& shield, const CertifyOptions& options, const CertifyRun& run) {
  const Scenario& sc = shield.scenario();
  ojson c;
  c["format"] = kCertificateFormat;
  c["tool"] = {{"name", "pshield"}, {"version", PSHIELD_VERIFY_VERSION}};
  c["semantics"] = {{"id", kSemanticsId},
                    {"options",
                     {{"on_done", to_string(sc.episode().on_done)},
                      {"parked", to_string(sc.shield().parked)},
                      {"rule", to_string(sc.shield().rule)},
                      {"assumed_neighbour_model", shield.options().assumed_neighbour_model
                                                      ? std::string(shield.options().assumed_neighbour_model->name())
                                                      : std::string("declared")},
                      {"diagonal_corner_cutting", false},
                      {"attempted_unsafe_moves_are_violations", true}}}};
  c["scenario"] = {{"name", sc.name()},
                   {"sha256", scenario_digest(sc)},
                   {"map_sha256", map_digest(sc.grid())},
                   {"agents", sc.agents().size()},
                   {"coins", sc.coins().size()}};
  c["property"] = {
      {"statement",
       "for every t and every proposal of every agent, every joint state in W_t is safe and every transition taken is "
       "conflict-free"},
      {"clauses", {"no_blocked_cell", "no_hazard", "no_vertex_conflict", "no_swap"}}};
  c["initial"] = to_string(options.exhaustive.initial);
  c["method"] = to_string(run.method);
  c["method_requested"] = options.method == CertifyOptions::Choice::automatic    ? "auto"
                          : options.method == CertifyOptions::Choice::exhaustive ? "exhaustive"
                                                                                 : "compositional";
  c["verdict"] = to_string(run.verdict);
  if (!run.fallback_reason.empty()) c["fallback_reason"] = run.fallback_reason;
  ojson stats;
  stats["seconds"] = run.seconds;
  stats["peak_memory_bytes"] = run.peak_memory_bytes;
  stats["max_states"] = options.exhaustive.max_states;
  if (run.exhaustive) {
    const ExhaustiveResult& e = *run.exhaustive;
    stats["states"] = e.states;
    stats["transitions"] = e.transitions;
    stats["index_space"] = e.index_space;
    stats["depth"] = e.depth;
    stats["level_sizes"] = e.level_sizes;
    stats["enumerated_successors"] = e.enumerated;
    stats["threads"] = std::max(1U, options.exhaustive.threads);
  }
  if (run.compositional) {
    const CompositionalResult& r = *run.compositional;
    stats["configurations"] = r.configurations;
    ojson kinds = ojson::array();
    for (const auto& k : r.kinds) {
      ojson names = ojson::array();
      for (std::size_t i : k.agents) names.push_back(sc.agents()[i].name);
      kinds.push_back({{"motion", k.motion.name()}, {"sensing_range", k.sensing_range}, {"agents", names}});
    }
    ojson pairs = ojson::array();
    for (const auto& p : r.pairs) {
      ojson j = {{"kinds", {p.first_kind, p.second_kind}},
                 {"configurations", p.configurations},
                 {"parked_configurations", p.parked_configurations},
                 {"result", p.witness ? "fails" : "holds"}};
      if (p.witness) {
        j["witness"] = {{"cells", {xy(sc.grid(), p.witness->first_cell), xy(sc.grid(), p.witness->second_cell)}},
                        {"actions", {to_string(p.witness->first_action), to_string(p.witness->second_action)}},
                        {"kind", to_string(p.witness->kind)},
                        {"parked", {p.witness->first_parked, p.witness->second_parked}}};
      }
      pairs.push_back(j);
    }
    ojson singles = ojson::array();
    for (const auto& s : r.singles) {
      ojson j = {{"agent", sc.agents()[s.agent].name},
                 {"configurations", s.configurations},
                 {"result", s.witness ? "fails" : "holds"}};
      if (s.witness) j["witness"] = {{"cell", xy(sc.grid(), s.cell)}, {"message", describe(sc, *s.witness)}};
      singles.push_back(j);
    }
    c["compositional"] = {{"verdict", to_string(r.verdict)}, {"kinds", kinds}, {"pairs", pairs}, {"singles", singles}};
    if (!r.reason.empty()) c["compositional"]["reason"] = r.reason;
  }
  c["stats"] = stats;
  if (run.exhaustive && run.exhaustive->counterexample) {
    c["counterexample"] = trace_json(sc, *run.exhaustive->counterexample);
  }
  return c;
}

namespace {

// The phases of check_certificate, in the order it runs them; the numbers
// are those of docs/formats/certificate.md, "What check-cert checks". Each
// phase adds what it finds wrong to `out` and throws Error
// (pshield.cert.E001) for a certificate that is not well-formed, so the first
// malformed field reported and the order of the problems are those of one
// pass over the certificate.

void add_problem(CertificateCheck& out, std::string p) {
  out.ok = false;
  out.problems.push_back(std::move(p));
}

std::string string_at(const json& j, const std::string& file, const std::string& ptr) {
  if (!j.is_string()) throw Error(errc::cert_malformed, {file, ptr, 0, 0}, "expected a string, found " + brief_json(j));
  return j.get<std::string>();
}

// Check 2, then the map digest of check 5: the certificate is about this
// scenario. False when its digest names another scenario: such a certificate
// is wrong as a whole, so the one problem says so and nothing else is checked.
bool check_digests(const json& cert, const Scenario& sc, CertificateCheck& out) {
  const json& scen = cert["scenario"];
  const std::string claimed_digest = scen["sha256"].get<std::string>();
  const std::string digest = scenario_digest(sc);
  if (claimed_digest != digest) {
    const std::string name_a = scen["name"].get<std::string>();
    add_problem(out, "this certificate is for scenario \"" + escape_control(name_a.substr(0, 80)) + "\" (digest " +
                         escape_control(claimed_digest.substr(0, 64)) + "), not \"" + sc.name() + "\" (digest " +
                         digest +
                         "); certify this scenario, or give the scenario the certificate is for (with the same "
                         "--parked and --rule)");
    out.other_scenario = true;
    return false;
  }
  if (scen["map_sha256"].get<std::string>() != map_digest(sc.grid())) {
    add_problem(out, "the map digest differs");
  }
  return true;
}

// Check 3: who wrote it: this pshield, exactly; a certificate of another
// version is re-certified, not re-checked under semantics it may not share.
void check_tool(const json& cert, CertificateCheck& out) {
  const json tool = cert.contains("tool") ? cert["tool"] : json();
  if (!tool.is_object() || tool.size() != 2 || !tool.contains("name") || !tool.contains("version") ||
      tool["name"] != "pshield" || tool["version"] != PSHIELD_VERIFY_VERSION) {
    add_problem(out, std::string("the certificate was not written by this tool: tool must be {\"name\": \"pshield\", "
                                 "\"version\": \"") +
                         PSHIELD_VERIFY_VERSION + "\"}; re-certify with this version");
  }
}

// What the certificate claims, as read by read_claims.
struct Claims {
  std::string initial;  // "given" or "all"
  std::string method;   // "exhaustive" or "compositional"
  std::string verdict;  // as written: compared with the re-check's
  const json& stats;    // an object
};

// Checks 4 and 5, the semantics: the semantics id, W_0 and the method, and
// the options certify uses for this scenario: each neighbour's declared
// model, and the scenario's own shield.parked (semantics.md, "Parked
// neighbours") and shield.rule (semantics.md, "The precedence rule").
// The certificate has the shape check_certificate_shape checks.
Claims read_claims(const json& cert, const Scenario& sc, CertificateCheck& out) {
  const json& semantics = cert["semantics"];
  if (semantics["id"] != kSemanticsId) {
    add_problem(out, "semantics " + brief_json(semantics.at("id")) + " is not " + std::string(kSemanticsId));
  }
  std::string initial = cert["initial"].get<std::string>();
  std::string method = cert["method"].get<std::string>();
  std::string verdict = cert["verdict"].get<std::string>();
  const json& stats = cert["stats"];
  const json& opts = semantics["options"];
  // certify always uses the shields as the scenario declares them; a
  // certificate that names another neighbour model claims a proof about a
  // shield the scenario does not have.
  const std::string assumed = opts["assumed_neighbour_model"].get<std::string>();
  if (assumed != "declared") {
    add_problem(out, "the certificate says assumed_neighbour_model " + escape_control(assumed.substr(0, 40)) +
                         ", but certify checks the shields with each neighbour's declared model");
  }
  // The parked option is part of the scenario (and so of its digest); a
  // certificate that records another value than the scenario has is wrong.
  const std::string parked = opts["parked"].get<std::string>();
  if (parked != to_string(sc.shield().parked)) {
    add_problem(out, "the certificate says parked " + parked + ", the scenario says " +
                         std::string(to_string(sc.shield().parked)));
  }
  // So is the monitor rule (paper or precedence).
  const std::string rule = opts["rule"].get<std::string>();
  if (rule != to_string(sc.shield().rule)) {
    add_problem(
        out, "the certificate says rule " + rule + ", the scenario says " + std::string(to_string(sc.shield().rule)));
  }
  return Claims{std::move(initial), std::move(method), std::move(verdict), stats};
}

// Check 4, the figures not compared, and the options of the re-check: the
// check is re-run as the certificate says it was run (the method asked for,
// W_0, the budget; threads within the CLI's range, a budget no larger than
// the caller allows). The figures that are not compared (they depend on the
// machine or the schedule) must still be what certify could have written: of
// their type and in their range; check_certificate_shape found those that
// are not (`figures`), and they are reported here.
CertifyOptions rerun_options(const json& cert, const Claims& claims, const CheckLimits& limits,
                             std::vector<std::string> figures, CertificateCheck& out) {
  const json& stats = claims.stats;
  CertifyOptions options;
  const std::string requested = cert.value("method_requested", claims.method);
  options.method = requested == "auto"         ? CertifyOptions::Choice::automatic
                   : requested == "exhaustive" ? CertifyOptions::Choice::exhaustive
                                               : CertifyOptions::Choice::compositional;
  options.exhaustive.initial = claims.initial == "all" ? Initial::all : Initial::given;
  for (std::string& p : figures) add_problem(out, std::move(p));
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  if (const auto m = certificate_figure(stats, "max_states", 0, kMax)) {
    options.exhaustive.max_states = std::min(*m, limits.max_states);
  }
  if (const auto t = certificate_figure(stats, "threads", 1, 256))
    options.exhaustive.threads = static_cast<unsigned>(*t);
  return options;
}

// Check 6: re-running the check (the exhaustive search of verification.md,
// "Exhaustive method", or the pair checks of THEOREM.md, Lemma 4) gives the
// verdict claimed, and the certificate rebuilt from the re-run equals this
// one in every field but the ones that depend on the machine or the thread
// schedule.
void recheck(const json& cert, const Shield& shield, const CertifyOptions& options, const std::string& verdict,
             CertificateCheck& out) {
  const CertifyRun run = certify(shield, options);
  if (std::string(to_string(run.verdict)) != verdict) {
    add_problem(out, "the verdict is " + brief_text(verdict) + ", but re-checking gives " +
                         std::string(to_string(run.verdict)));
  }
  json expected = json::parse(make_certificate(shield, options, run).dump());
  json given = cert;
  for (json* c : {&expected, &given}) {
    c->erase("tool");
    c->erase("performance");  // runtime evidence, re-run by the CLI's check-cert
    if (c->contains("stats") && (*c)["stats"].is_object()) {
      for (const char* k : {"seconds", "peak_memory_bytes", "enumerated_successors", "max_states", "threads"}) {
        (*c)["stats"].erase(k);
      }
    }
  }
  const json diff = json::diff(given, expected);
  std::size_t shown = 0;
  for (const auto& d : diff) {
    if (shown++ == 8) {
      add_problem(out, "... and " + std::to_string(diff.size() - 8) + " more differences");
      break;
    }
    add_problem(out, "the certificate says " + std::string(d.value("op", "")) + " at " + d.value("path", "") +
                         (d.contains("value") ? "; re-checking gives " + d["value"].dump().substr(0, 120) : ""));
  }
}

// The positions of a counterexample's step t, one cell of the map per agent.
std::vector<Cell> step_positions(const json& steps, std::size_t t, const Scenario& sc, const std::string& file) {
  const Grid& g = sc.grid();
  const std::size_t n = sc.agents().size();
  const std::string ptr = "/counterexample/steps/" + std::to_string(t) + "/positions";
  const json& ps = field(steps[t], "positions", file, "/counterexample/steps/" + std::to_string(t));
  if (!ps.is_array() || ps.size() != n) throw Error(errc::cert_malformed, {file, ptr, 0, 0}, "one [x, y] per agent");
  std::vector<Cell> cells;
  for (std::size_t i = 0; i < n; ++i) {
    const json& p = ps[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number_integer() || !p[1].is_number_integer() ||
        !g.on_map({p[0].get<std::int64_t>(), p[1].get<std::int64_t>()})) {
      throw Error(errc::cert_malformed, {file, ptr + "/" + std::to_string(i), 0, 0}, "not a cell of the map");
    }
    cells.push_back(g.index({p[0].get<std::int64_t>(), p[1].get<std::int64_t>()}));
  }
  return cells;
}

// Check 7, the start: the counterexample's first state is in W_0
// (semantics.md, "Safety property": the given start, or, under initial
// "all", a safe state with every coin present and no agent on a coin).
JointState replay_start(const json& steps, const Scenario& sc, const std::string& initial, const std::string& file,
                        CertificateCheck& out) {
  const std::size_t n = sc.agents().size();
  JointState s = initial_state(sc);
  s.positions = step_positions(steps, 0, sc, file);
  if (initial == "given" && s != initial_state(sc))
    add_problem(out, "the counterexample does not start at the given start");
  if (initial == "all") {
    for (std::size_t i = 0; i < n; ++i) {
      if (sc.coin_at(s.positions[i])) add_problem(out, "the counterexample starts with an agent on a coin");
      if (sc.episode().on_done == OnDone::vanish) s.on_grid[i] = agent_done(sc, s, i) ? 0 : 1;
    }
    if (check_state(sc, s)) add_problem(out, "the counterexample starts in an unsafe state");
  }
  return s;
}

// Check 7, the steps: replayed through the step function T (semantics.md,
// "One step"), each agent's action is what its shield makes of its proposal
// (THEOREM.md, Remark 1s; only stay for an agent that is done or off the
// grid, semantics.md, "Safety property", and Lemma 3a), each step leads to
// the next positions, and the first violating transition breaks the clause
// named.
void replay_counterexample(const json& cert, const Scenario& sc, const Shield& shield, const Claims& claims,
                           const std::string& file, CertificateCheck& out) {
  const std::string& verdict = claims.verdict;
  if (!cert.contains("counterexample")) {
    if (verdict == "violated") add_problem(out, "the verdict is violated but there is no counterexample");
    return;
  }
  const json& cex = cert["counterexample"];
  const json& steps = field(cex, "steps", file, "/counterexample");
  if (!steps.is_array() || steps.empty()) {
    throw Error(errc::cert_malformed, {file, "/counterexample/steps", 0, 0}, "expected a non-empty array");
  }
  const std::size_t n = sc.agents().size();
  JointState s = replay_start(steps, sc, claims.initial, file, out);
  ObservationBuffer buf;
  std::optional<Violation> seen;
  for (std::size_t t = 0; t + 1 < steps.size() && !seen; ++t) {
    const std::string ptr = "/counterexample/steps/" + std::to_string(t);
    const json& props = field(steps[t], "proposals", file, ptr);
    const json& acts = field(steps[t], "actions", file, ptr);
    if (!props.is_array() || props.size() != n || !acts.is_array() || acts.size() != n) {
      throw Error(errc::cert_malformed, {file, ptr, 0, 0}, "one proposal and one action per agent");
    }
    std::vector<Action> actions;
    for (std::size_t i = 0; i < n; ++i) {
      const Action proposal = parse_action(props[i], file, ptr + "/proposals/" + std::to_string(i));
      const Action action = parse_action(acts[i], file, ptr + "/actions/" + std::to_string(i));
      const bool active = s.on_grid[i] != 0 && !agent_done(sc, s, i);
      Action expected = proposal;
      if (!active) {
        expected = Action::stay;
      } else if (sc.agents()[i].shielded) {
        expected = shield.filter(shield.observe(i, s, buf), proposal);
      }
      if (action != expected && active) {
        add_problem(out, "step " + std::to_string(t) + ": agent \"" + sc.agents()[i].name + "\" proposes " +
                             std::string(to_string(proposal)) + ", the shield makes it " +
                             std::string(to_string(expected)) + ", the certificate says " +
                             std::string(to_string(action)));
      }
      actions.push_back(action);
    }
    seen = transition_violation(sc, s, actions);
    const JointState next = step(sc, s, actions).next;
    if (step_positions(steps, t + 1, sc, file) != next.positions) {
      add_problem(out,
                  "step " + std::to_string(t) + " does not lead to the positions of step " + std::to_string(t + 1));
    }
    s = next;
  }
  if (!seen) {
    add_problem(out, "replaying the counterexample shows no violation");
  } else {
    const json& v = field(cex, "violation", file, "/counterexample");
    if (string_at(field(v, "kind", file, "/counterexample/violation"), file, "/counterexample/violation/kind") !=
        to_string(seen->kind)) {
      add_problem(out, "the replay breaks " + std::string(to_string(seen->kind)) + ", the certificate says " +
                           brief_json(v.at("kind")));
    }
  }
  if (verdict != "violated")
    add_problem(out, "a counterexample in a certificate whose verdict is " + brief_text(verdict));
}

}  // namespace

// The checks of docs/formats/certificate.md, "What check-cert checks", one
// phase each (above), in this order.
CertificateCheck check_certificate(const json& cert, const Scenario& sc, const std::string& file,
                                   const CheckLimits& limits) {
  CertificateCheck out;
  // Check 1: the shape; the figures out of their range it finds are reported
  // by check 4.
  std::vector<std::string> figures;
  check_certificate_shape(cert, file, &figures);
  if (!check_digests(cert, sc, out)) return out;
  check_tool(cert, out);
  const Claims claims = read_claims(cert, sc, out);
  // Exactly the shield certify builds for this scenario, whatever the
  // certificate claims (the claims are compared by recheck).
  const Shield shield(sc);
  const CertifyOptions options = rerun_options(cert, claims, limits, std::move(figures), out);
  recheck(cert, shield, options, claims.verdict, out);
  replay_counterexample(cert, sc, shield, claims, file, out);
  return out;
}

}  // namespace pshield
