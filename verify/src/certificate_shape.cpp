// The shape of a pshield-certificate/1 (docs/formats/certificate.md): one
// walk over the certificate, by JSON pointer, that `pshield explain` (alone)
// and check_certificate (check 1) both run.

#include <cmath>
#include <limits>

#include "pshield/models/error.hpp"
#include "pshield/models/motion.hpp"
#include "pshield/verify/certificate.hpp"

namespace pshield {

using nlohmann::json;

namespace {

constexpr std::uint64_t kMaxAgents = std::uint64_t{1} << 26;  // a map has at most 2^26 cells
constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();

// A non-negative integer: what the parser reads as unsigned, or a
// certificate built in memory holds as a signed integer.
bool is_count(const json& v) {
  return v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0);
}

// Reads a certificate by JSON pointer, throwing pshield.cert.E001 for a field
// of the wrong shape. Messages say what was expected, never what was found.
// With a `claims` list, the checks of claims (claim_* below) add check-cert's
// problem there instead of throwing.
class Shape {
 public:
  Shape(std::string file, std::vector<std::string>* claims) : file_(std::move(file)), claims_(claims) {}

  [[nodiscard]] bool claims_mode() const { return claims_ != nullptr; }

  [[noreturn]] void fail(const std::string& ptr, const std::string& what) const {
    throw Error(errc::cert_malformed, {file_, ptr, 0, 0}, what);
  }
  const json& get(const json& j, const std::string& ptr, const char* key) const {
    if (!j.is_object()) fail(ptr, "expected an object");
    const auto it = j.find(key);
    if (it == j.end()) fail(ptr + "/" + key, "the required field is missing");
    return *it;
  }
  const json& object(const json& j, const std::string& ptr, const char* key) const {
    const json& v = get(j, ptr, key);
    if (!v.is_object()) fail(ptr + "/" + key, "expected an object");
    return v;
  }
  const json& array(const json& j, const std::string& ptr, const char* key) const {
    const json& v = get(j, ptr, key);
    if (!v.is_array()) fail(ptr + "/" + key, "expected an array");
    return v;
  }
  void string(const json& j, const std::string& ptr, const char* key) const {
    if (!get(j, ptr, key).is_string()) fail(ptr + "/" + key, "expected a string");
  }
  void one_of(const json& j, const std::string& ptr, const char* key, std::initializer_list<const char*> values) const {
    const json& v = get(j, ptr, key);
    std::string list;
    for (const char* x : values) {
      if (v.is_string() && v.get<std::string>() == x) return;
      list += (list.empty() ? "" : ", ") + std::string(x);
    }
    fail(ptr + "/" + key, "expected one of " + list);
  }
  void unsigned_int(const json& j, const std::string& ptr, const char* key, std::uint64_t max = kMax) const {
    const json& v = get(j, ptr, key);
    if (!is_count(v) || v.get<std::uint64_t>() > max) {
      fail(ptr + "/" + key, "expected an integer from 0 to " + std::to_string(max));
    }
  }
  void real(const json& j, const std::string& ptr, const char* key, bool non_negative = false) const {
    const json& v = get(j, ptr, key);
    if (!v.is_number() || !std::isfinite(v.get<double>()) || (non_negative && v.get<double>() < 0)) {
      fail(ptr + "/" + key, non_negative ? "expected a number >= 0" : "expected a number");
    }
  }
  void boolean(const json& j, const std::string& ptr, const char* key) const {
    if (!get(j, ptr, key).is_boolean()) fail(ptr + "/" + key, "expected true or false");
  }
  void cell(const json& v, const std::string& ptr) const {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer()) {
      fail(ptr, "expected a cell [x, y] of two integers");
    }
  }
  void strings(const json& v, const std::string& ptr) const {
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_string()) fail(ptr + "/" + std::to_string(i), "expected a string");
    }
  }
  void actions(const json& v, const std::string& ptr) const {
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_string() || !action_from_string(v[i].get<std::string>())) {
        fail(ptr + "/" + std::to_string(i), "expected an action name");
      }
    }
  }

  // The claims: what certify could have written, but check-cert refutes
  // (exit 1) rather than refuses. A figure of stats that re-checking does not
  // re-derive: an integer in lo..hi.
  void claim_figure(const json& stats, const char* key, std::uint64_t lo, std::uint64_t hi) const {
    if (!stats.contains(key)) {
      claim("/stats/" + std::string(key), "the required field is missing", "stats." + std::string(key) + " is missing");
    } else if (!certificate_figure(stats, key, lo, hi)) {
      claim("/stats/" + std::string(key),
            "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi),
            "stats." + std::string(key) + " must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
    }
  }
  void claim_seconds(const json& stats) const {
    const bool ok = stats.contains("seconds") && stats["seconds"].is_number() && stats["seconds"].get<double>() >= 0 &&
                    std::isfinite(stats["seconds"].get<double>());
    if (!ok) claim("/stats/seconds", "expected a number >= 0", "stats.seconds must be a number of seconds >= 0");
  }
  void claim_absent(const json& stats, const char* key) const {
    if (stats.contains(key)) {
      claim("/stats/" + std::string(key), "only the exhaustive method writes it",
            "stats." + std::string(key) + " without an exhaustive check");
    }
  }

 private:
  void claim(const std::string& ptr, const std::string& what, std::string problem) const {
    if (claims_ == nullptr) fail(ptr, what);
    claims_->push_back(std::move(problem));
  }

  std::string file_;
  std::vector<std::string>* claims_;
};

void check_semantics(const Shape& s, const json& c) {
  const json& sem = s.object(c, "", "semantics");
  s.string(sem, "/semantics", "id");
  const json& opt = s.object(sem, "/semantics", "options");
  s.one_of(opt, "/semantics/options", "on_done", {"stay", "vanish"});
  s.one_of(opt, "/semantics/options", "parked", {"static", "mobile"});
  s.one_of(opt, "/semantics/options", "rule", {"paper", "precedence"});
  s.string(opt, "/semantics/options", "assumed_neighbour_model");
  s.boolean(opt, "/semantics/options", "diagonal_corner_cutting");
  s.boolean(opt, "/semantics/options", "attempted_unsafe_moves_are_violations");
}

void check_stats(const Shape& s, const json& c, bool exhaustive) {
  const json& st = s.object(c, "", "stats");
  s.claim_seconds(st);
  s.claim_figure(st, "peak_memory_bytes", 0, kMax);
  s.claim_figure(st, "max_states", 0, kMax);
  if (exhaustive) {
    for (const char* k : {"states", "transitions", "index_space", "depth"}) s.unsigned_int(st, "/stats", k);
    s.claim_figure(st, "threads", 1, 256);  // the CLI's range for --threads
    s.claim_figure(st, "enumerated_successors", 0, kMax);
    const json& levels = s.array(st, "/stats", "level_sizes");
    for (std::size_t i = 0; i < levels.size(); ++i) {
      if (!is_count(levels[i])) s.fail("/stats/level_sizes/" + std::to_string(i), "expected an integer >= 0");
    }
  } else {
    s.claim_absent(st, "threads");
    s.claim_absent(st, "enumerated_successors");
  }
}

void check_compositional(const Shape& s, const json& c) {
  s.unsigned_int(c["stats"], "/stats", "configurations");
  const json& comp = s.object(c, "", "compositional");
  s.one_of(comp, "/compositional", "verdict", {"certified", "inconclusive"});
  if (comp.contains("reason")) s.string(comp, "/compositional", "reason");
  const json& kinds = s.array(comp, "/compositional", "kinds");
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    const std::string p = "/compositional/kinds/" + std::to_string(k);
    s.string(kinds[k], p, "motion");
    s.unsigned_int(kinds[k], p, "sensing_range", 1U << 15);
    s.strings(s.array(kinds[k], p, "agents"), p + "/agents");
  }
  for (const char* list : {"pairs", "singles"}) {
    const json& items = s.array(comp, "/compositional", list);
    for (std::size_t k = 0; k < items.size(); ++k) {
      const std::string p = std::string("/compositional/") + list + "/" + std::to_string(k);
      s.unsigned_int(items[k], p, "configurations");
      s.one_of(items[k], p, "result", {"holds", "fails"});
    }
  }
}

void check_counterexample(const Shape& s, const json& c, std::size_t n) {
  const json& cex = s.object(c, "", "counterexample");
  const json& steps = s.array(cex, "/counterexample", "steps");
  if (steps.empty()) s.fail("/counterexample/steps", "expected a non-empty array");
  for (std::size_t t = 0; t < steps.size(); ++t) {
    const std::string p = "/counterexample/steps/" + std::to_string(t);
    const json& pos = s.array(steps[t], p, "positions");
    if (pos.size() != n) s.fail(p + "/positions", "expected one [x, y] per agent (/scenario/agents)");
    for (std::size_t i = 0; i < n; ++i) s.cell(pos[i], p + "/positions/" + std::to_string(i));
    if (t + 1 < steps.size()) {
      for (const char* key : {"proposals", "actions"}) {
        const json& a = s.array(steps[t], p, key);
        if (a.size() != n) s.fail(p + "/" + key, "expected one action per agent");
        s.actions(a, p + "/" + key);
      }
    }
  }
  const json& v = s.object(cex, "/counterexample", "violation");
  s.one_of(v, "/counterexample/violation", "kind", {"blocked_cell", "hazard", "vertex_conflict", "swap"});
  s.unsigned_int(v, "/counterexample/violation", "step", steps.size() - 1);
  s.strings(s.array(v, "/counterexample/violation", "agents"), "/counterexample/violation/agents");
  s.cell(s.get(v, "/counterexample/violation", "cell"), "/counterexample/violation/cell");
  s.string(v, "/counterexample/violation", "message");
}

void check_performance(const Shape& s, const json& c) {
  const json& perf = s.object(c, "", "performance");
  s.string(perf, "/performance", "method");
  s.string(perf, "/performance", "pretrain");
  s.unsigned_int(perf, "/performance", "seed");
  s.unsigned_int(perf, "/performance", "k_stat");
  s.unsigned_int(perf, "/performance", "k_dyna");
  const json& eps = s.array(perf, "/performance", "episodes");
  for (std::size_t k = 0; k < eps.size(); ++k) {
    const std::string p = "/performance/episodes/" + std::to_string(k);
    const json& steps = s.get(eps[k], p, "steps");
    if (!steps.is_null() && !is_count(steps)) s.fail(p + "/steps", "expected an integer or null");
  }
  s.real(perf, "/performance", "mean_return");
  s.real(perf, "/performance", "mean_success", true);
  s.unsigned_int(perf, "/performance", "collisions");
  s.real(perf, "/performance", "t_pre_s", true);
  s.real(perf, "/performance", "t_dep_s", true);
}

}  // namespace

std::optional<std::uint64_t> certificate_figure(const json& stats, const char* key, std::uint64_t lo,
                                                std::uint64_t hi) {
  if (!stats.is_object() || !stats.contains(key)) return std::nullopt;
  const json& v = stats[key];
  if (!is_count(v) || v.get<std::uint64_t>() < lo || v.get<std::uint64_t>() > hi) return std::nullopt;
  return v.get<std::uint64_t>();
}

void check_certificate_shape(const json& c, const std::string& file, std::vector<std::string>* claims) {
  const Shape s(file, claims);
  if (!c.is_object()) s.fail("", "a certificate is a JSON object");
  if (!c.contains("format") || !c["format"].is_string() || c["format"] != kCertificateFormat) {
    s.fail("/format", "expected \"pshield-certificate/1\"");
  }
  if (!s.claims_mode()) {  // check-cert's check 3 (check_tool) wants exactly this tool
    const json& tool = s.object(c, "", "tool");
    s.string(tool, "/tool", "name");
    s.string(tool, "/tool", "version");
    if (tool.size() != 2) s.fail("/tool", "expected only name and version");
  }
  check_semantics(s, c);
  const json& sc = s.object(c, "", "scenario");
  s.string(sc, "/scenario", "name");
  s.string(sc, "/scenario", "sha256");
  s.string(sc, "/scenario", "map_sha256");
  s.unsigned_int(sc, "/scenario", "agents", kMaxAgents);
  s.unsigned_int(sc, "/scenario", "coins", kMaxAgents);
  const json& prop = s.object(c, "", "property");
  s.string(prop, "/property", "statement");
  s.strings(s.array(prop, "/property", "clauses"), "/property/clauses");
  s.one_of(c, "", "initial", {"given", "all"});
  s.one_of(c, "", "method", {"exhaustive", "compositional"});
  if (c.contains("method_requested")) s.one_of(c, "", "method_requested", {"auto", "exhaustive", "compositional"});
  s.one_of(c, "", "verdict", {"certified", "violated", "inconclusive"});
  if (c.contains("fallback_reason")) s.string(c, "", "fallback_reason");
  const bool exhaustive = c["method"] == "exhaustive";
  check_stats(s, c, exhaustive);
  if (c.contains("compositional") || !exhaustive) check_compositional(s, c);
  // A violated verdict without a counterexample is a claim check-cert
  // refutes (check 7); explain needs the counterexample.
  if (c.contains("counterexample") || (c["verdict"] == "violated" && !s.claims_mode())) {
    check_counterexample(s, c, c["scenario"]["agents"].get<std::size_t>());
  }
  if (c.contains("performance")) check_performance(s, c);
}

}  // namespace pshield
