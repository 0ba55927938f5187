#include "pshield/verify/certificate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <tuple>

#include "pshield/models/scenario_io.hpp"
#include "test_support.hpp"
#include "verify_support.hpp"

namespace pshield {
namespace {

using test::good;

nlohmann::json certificate_for(const Scenario& sc, CertifyOptions::Choice method, Initial initial = Initial::given) {
  const Shield shield(sc);
  CertifyOptions o;
  o.method = method;
  o.exhaustive.initial = initial;
  return nlohmann::json::parse(make_certificate(shield, o, certify(shield, o)).dump());
}

TEST(Sha256, KnownVector) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Certificate, CertifiedRoundTrips) {
  const Scenario sc = good("two_agents_see_each_other.json");
  for (auto m :
       {CertifyOptions::Choice::exhaustive, CertifyOptions::Choice::compositional, CertifyOptions::Choice::automatic}) {
    const auto cert = certificate_for(sc, m, Initial::all);
    EXPECT_EQ(cert["verdict"], "certified");
    EXPECT_EQ(cert["scenario"]["sha256"], scenario_digest(sc));
    const auto check = check_certificate(cert, sc, "c.json");
    EXPECT_TRUE(check.ok) << (check.problems.empty() ? "" : check.problems[0]);
  }
}

TEST(Certificate, ViolatedCarriesAReplayingTrace) {
  const Scenario sc = good("blind_agents_two_apart_collide.json");
  const auto cert = certificate_for(sc, CertifyOptions::Choice::automatic);
  EXPECT_EQ(cert["verdict"], "violated");
  EXPECT_EQ(cert["method"], "exhaustive");  // auto fell back
  ASSERT_TRUE(cert.contains("counterexample"));
  const auto& steps = cert["counterexample"]["steps"];
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0]["positions"], nlohmann::json::parse("[[1, 1], [3, 1]]"));
  EXPECT_EQ(steps[0]["actions"], nlohmann::json::parse(R"(["right", "left"])"));
  EXPECT_EQ(cert["counterexample"]["violation"]["kind"], "vertex_conflict");
  EXPECT_TRUE(check_certificate(cert, sc, "c.json").ok);
}

TEST(Certificate, TamperingIsDetected) {
  const Scenario sc = good("blind_agents_two_apart_collide.json");
  const auto cert = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  auto expect_rejected = [&](nlohmann::json c, const char* what) {
    const auto check = check_certificate(c, sc, "c.json");
    EXPECT_FALSE(check.ok) << what;
    EXPECT_FALSE(check.problems.empty()) << what;
  };
  auto c1 = cert;
  c1["verdict"] = "certified";
  expect_rejected(c1, "wrong verdict");
  auto c2 = cert;
  c2["counterexample"]["steps"][0]["actions"][0] = "stay";
  expect_rejected(c2, "an action the trace does not take");
  auto c3 = cert;
  c3["counterexample"]["steps"][1]["positions"][0] = nlohmann::json::parse("[2, 1]");
  expect_rejected(c3, "positions that do not follow");
  auto c4 = cert;
  c4["stats"]["states"] = 7;
  expect_rejected(c4, "wrong state count");
  auto c5 = cert;
  c5["counterexample"]["violation"]["kind"] = "swap";
  expect_rejected(c5, "wrong clause");
  auto c6 = cert;
  c6.erase("counterexample");
  expect_rejected(c6, "violated without a trace");
  auto c7 = cert;
  c7["semantics"]["options"]["attempted_unsafe_moves_are_violations"] = false;
  expect_rejected(c7, "an edited semantics option");
  auto c8 = cert;
  c8["property"]["clauses"] = nlohmann::json::parse(R"(["no_blocked_cell"])");
  expect_rejected(c8, "a weaker property");
  auto c9 = cert;
  c9["counterexample"]["violation"]["cell"] = nlohmann::json::parse("[1, 1]");
  expect_rejected(c9, "a violation somewhere else");
  // (auto fell back: the certificate has the compositional check's results)
  auto c10 = certificate_for(sc, CertifyOptions::Choice::automatic);
  ASSERT_TRUE(c10.contains("compositional"));
  ASSERT_TRUE(check_certificate(c10, sc, "c.json").ok);
  c10["compositional"]["pairs"][0]["result"] = "holds";
  expect_rejected(c10, "an edited pair result");
  // A certificate for another scenario is stale.
  const Scenario other = good("two_agents_see_each_other.json");
  EXPECT_FALSE(check_certificate(cert, other, "c.json").ok);
}

TEST(Certificate, RecordsAndChecksTheParkedOption) {
  const Scenario sc = good("goal_beside_parked_agent.json");
  const Scenario mob = sc.with_shield(ShieldSpec{Parked::mobile});
  const auto cs = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  const auto cm = certificate_for(mob, CertifyOptions::Choice::exhaustive);
  EXPECT_EQ(cs["semantics"]["options"]["parked"], "static");
  EXPECT_EQ(cm["semantics"]["options"]["parked"], "mobile");
  EXPECT_EQ(cs["stats"]["states"], 7);
  EXPECT_EQ(cm["stats"]["states"], 3);
  EXPECT_TRUE(check_certificate(cs, sc, "s.json").ok);
  EXPECT_TRUE(check_certificate(cm, mob, "m.json").ok);
  // A certificate for the other option is for another scenario (the digest),
  // and an edited option is caught by itself too.
  EXPECT_FALSE(check_certificate(cm, sc, "m.json").ok);
  auto edited = cs;
  edited["semantics"]["options"]["parked"] = "mobile";
  const auto check = check_certificate(edited, sc, "e.json");
  EXPECT_FALSE(check.ok);
  EXPECT_NE(std::find(check.problems.begin(), check.problems.end(),
                      "the certificate says parked mobile, the scenario says static"),
            check.problems.end());
  auto junk = cs;
  junk["semantics"]["options"]["parked"] = "frozen";
  EXPECT_THROW((void)check_certificate(junk, sc, "j.json"), Error);
  // The compositional part reports the parked configurations.
  const auto comp = certificate_for(sc, CertifyOptions::Choice::compositional);
  ASSERT_EQ(comp["compositional"]["pairs"].size(), 1u);
  EXPECT_GT(comp["compositional"]["pairs"][0]["parked_configurations"].get<std::uint64_t>(), 0u);
  auto comp_edited = comp;
  comp_edited["compositional"]["pairs"][0]["parked_configurations"] = 0;
  EXPECT_FALSE(check_certificate(comp_edited, sc, "c.json").ok);
}

TEST(Certificate, RecordsAndChecksTheRuleOption) {
  const Scenario prec = good("bay_corridor_precedence.json");
  ShieldSpec spec = prec.shield();
  spec.rule = Rule::paper;
  const Scenario paper = prec.with_shield(spec);
  const auto cp = certificate_for(prec, CertifyOptions::Choice::exhaustive);
  const auto cq = certificate_for(paper, CertifyOptions::Choice::exhaustive);
  EXPECT_EQ(cp["semantics"]["options"]["rule"], "precedence");
  EXPECT_EQ(cq["semantics"]["options"]["rule"], "paper");
  EXPECT_EQ(cp["verdict"], "certified");
  EXPECT_EQ(cq["verdict"], "certified");
  EXPECT_GT(cp["stats"]["states"].get<std::uint64_t>(), cq["stats"]["states"].get<std::uint64_t>());
  EXPECT_TRUE(check_certificate(cp, prec, "p.json").ok);
  EXPECT_TRUE(check_certificate(cq, paper, "q.json").ok);
  EXPECT_FALSE(check_certificate(cq, prec, "q.json").ok);  // another digest
  auto edited = cp;
  edited["semantics"]["options"]["rule"] = "paper";
  const auto check = check_certificate(edited, prec, "e.json");
  EXPECT_FALSE(check.ok);
  EXPECT_NE(std::find(check.problems.begin(), check.problems.end(),
                      "the certificate says rule paper, the scenario says precedence"),
            check.problems.end());
  auto junk = cp;
  junk["semantics"]["options"]["rule"] = "polite";
  EXPECT_THROW((void)check_certificate(junk, prec, "j.json"), Error);
  auto missing = cp;
  missing["semantics"]["options"].erase("rule");
  EXPECT_THROW((void)check_certificate(missing, prec, "m.json"), Error);
  EXPECT_TRUE(check_certificate(certificate_for(prec, CertifyOptions::Choice::compositional), prec, "c.json").ok);
}

TEST(Certificate, ResourceSettingsInTheFileAreBounded) {
  const Scenario sc = good("two_agents_see_each_other.json");
  auto cert = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  auto forged = cert;
  forged["stats"]["threads"] = 100000;  // beyond --threads' range: a forgery, and never 100000 threads
  EXPECT_FALSE(check_certificate(forged, sc, "c.json").ok);
  cert["stats"]["max_states"] = std::uint64_t{1} << 62;  // bounded by the caller's limit
  EXPECT_TRUE(check_certificate(cert, sc, "c.json", {.max_states = std::uint64_t{1} << 20}).ok);
  test::expect_error([&] { (void)check_certificate(cert, sc, "c.json", {.max_states = 10}); }, errc::verify_budget);
}

// Every claim a certificate makes is what certify would have written for
// this scenario: an edited tool, option or figure is wrong (not malformed),
// and the shield re-checked is the scenario's, not the one the file names.
TEST(Certificate, ForgeriesAreWrong) {
  const Scenario sc = good("two_agents_see_each_other.json");
  const auto genuine = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  ASSERT_TRUE(check_certificate(genuine, sc, "c.json").ok);
  const std::vector<std::pair<std::string, std::function<void(nlohmann::json&)>>> forgeries{
      {"tool.version", [](auto& c) { c["tool"]["version"] = "99.0.0"; }},
      {"tool.name", [](auto& c) { c["tool"]["name"] = "other"; }},
      {"no tool", [](auto& c) { c.erase("tool"); }},
      {"threads 0", [](auto& c) { c["stats"]["threads"] = 0; }},
      {"max_states -1", [](auto& c) { c["stats"]["max_states"] = -1; }},
      {"peak_memory_bytes lots", [](auto& c) { c["stats"]["peak_memory_bytes"] = "lots"; }},
      {"seconds -1", [](auto& c) { c["stats"]["seconds"] = -1.0; }},
      {"enumerated_successors 1.5", [](auto& c) { c["stats"]["enumerated_successors"] = 1.5; }},
      {"assumed model", [](auto& c) { c["semantics"]["options"]["assumed_neighbour_model"] = "8-connected"; }},
      {"corner cutting", [](auto& c) { c["semantics"]["options"]["diagonal_corner_cutting"] = true; }},
      {"extra option", [](auto& c) { c["semantics"]["options"]["lenient"] = true; }},
  };
  for (const auto& [what, edit] : forgeries) {
    auto cert = genuine;
    edit(cert);
    const auto check = check_certificate(cert, sc, "c.json");
    EXPECT_FALSE(check.ok) << what;
    EXPECT_FALSE(check.problems.empty()) << what;
  }
}

// A certificate for another scenario: one problem that names both, and
// nothing re-checked.
TEST(Certificate, AnotherScenarioIsOneProblem) {
  const Scenario a = good("two_agents_see_each_other.json");
  const Scenario b = good("two_agents_precedence.json");
  const auto check = check_certificate(certificate_for(a, CertifyOptions::Choice::exhaustive), b, "a.cert");
  EXPECT_FALSE(check.ok);
  EXPECT_TRUE(check.other_scenario);
  ASSERT_EQ(check.problems.size(), 1U);
  EXPECT_EQ(check.problems[0].rfind("this certificate is for scenario \"two-agents-see-each-other\" (digest " +
                                        scenario_digest(a) + "), not \"" + b.name() + "\" (digest " +
                                        scenario_digest(b) + ")",
                                    0),
            0U)
      << check.problems[0];
}

TEST(Certificate, ProposalsTheShieldWouldOverrideAreCaught) {
  const Scenario sc = good("blind_agents_two_apart_collide.json");
  auto cert = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  // Claim agent a proposed "left" (into the wall): the shield makes that
  // stay, not the recorded "right".
  cert["counterexample"]["steps"][0]["proposals"][0] = "left";
  EXPECT_FALSE(check_certificate(cert, sc, "c.json").ok);
}

TEST(Certificate, MalformedCertificatesAreBadInput) {
  const Scenario sc = good("two_agents_see_each_other.json");
  test::expect_error([&] { (void)check_certificate(nlohmann::json::array(), sc, "c.json"); }, errc::cert_malformed);
  auto cert = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  cert.erase("scenario");
  test::expect_error([&] { (void)check_certificate(cert, sc, "c.json"); }, errc::cert_malformed);
  auto c2 = certificate_for(good("blind_agents_two_apart_collide.json"), CertifyOptions::Choice::exhaustive);
  c2["counterexample"]["steps"][0]["actions"][0] = "jump";
  test::expect_error([&] { (void)check_certificate(c2, good("blind_agents_two_apart_collide.json"), "c.json"); },
                     errc::cert_malformed);
}

// The shape check (check_certificate_shape), which explain runs alone and
// check_certificate first: every certificate certify writes passes it.
TEST(CertificateShape, GenuineCertificatesPass) {
  for (const char* file : {"two_agents_see_each_other.json", "blind_agents_two_apart_collide.json",
                           "two_agents_precedence.json", "coin_hazard_passage.json"}) {
    const Scenario sc = good(file);
    for (auto m : {CertifyOptions::Choice::exhaustive, CertifyOptions::Choice::compositional,
                   CertifyOptions::Choice::automatic}) {
      for (auto init : {Initial::given, Initial::all}) {
        const auto cert = certificate_for(sc, m, init);
        EXPECT_NO_THROW(check_certificate_shape(cert, "c.json")) << file << " " << cert["method"];
        std::vector<std::string> claims;
        EXPECT_NO_THROW(check_certificate_shape(cert, "c.json", &claims)) << file;
        EXPECT_TRUE(claims.empty()) << file;
      }
    }
  }
}

// A valid performance object (check_certificate leaves it to the CLI's
// check_performance, so any well-formed one passes the library's check).
nlohmann::json performance_evidence() {
  return nlohmann::json::parse(R"({"method": "ours", "pretrain": "exact", "k_stat": 7, "k_dyna": 2, "seed": 1,
    "episodes": [{"seed": 1, "return": 90.0, "steps": 5, "success": 1.0, "collisions": 0, "interventions": 0,
                  "protocol_activations": 0}, {"seed": 2, "return": 0.0, "steps": null, "success": 0.5,
                  "collisions": 0, "interventions": 1, "protocol_activations": 0}],
    "mean_return": 45.0, "mean_success": 0.75, "collisions": 0, "t_pre_s": 0.01, "t_dep_s": 0.002})");
}

// Mutants of valid certificates (a violated exhaustive one with performance
// evidence, a compositional one): each is refused with pshield.cert.E001 by
// the shape check, at the pointer named.
TEST(CertificateShape, MutantsAreRefused) {
  auto violated = certificate_for(good("blind_agents_two_apart_collide.json"), CertifyOptions::Choice::exhaustive);
  violated["performance"] = performance_evidence();
  ASSERT_NO_THROW(check_certificate_shape(violated, "v.json"));
  const auto comp = certificate_for(good("two_agents_see_each_other.json"), CertifyOptions::Choice::compositional);
  ASSERT_EQ(comp["method"], "compositional");
  ASSERT_NO_THROW(check_certificate_shape(comp, "c.json"));
  using J = nlohmann::json;
  using Edit = std::function<void(J&)>;
  const auto set = [](const char* ptr, J v) -> Edit { return [=](J& c) { c[J::json_pointer(ptr)] = v; }; };
  const auto del = [](const char* ptr) -> Edit {
    return [=](J& c) {
      const J::json_pointer p(ptr);
      c[p.parent_pointer()].erase(p.back());
    };
  };
  const std::vector<std::tuple<const J*, const char*, Edit>> mutants = {
      {&violated, "", [](J& c) { c = J::array(); }},
      {&violated, "/format", set("/format", "pshield-certificate/2")},
      {&violated, "/format", del("/format")},
      {&violated, "/tool", del("/tool")},
      {&violated, "/tool/version", set("/tool/version", 1)},
      {&violated, "/tool", set("/tool/extra", "x")},
      {&violated, "/semantics/id", set("/semantics/id", J())},
      {&violated, "/semantics/options/on_done", set("/semantics/options/on_done", "explode")},
      {&violated, "/semantics/options/parked", set("/semantics/options/parked", "frozen")},
      {&violated, "/semantics/options/rule", del("/semantics/options/rule")},
      {&violated, "/semantics/options/assumed_neighbour_model", set("/semantics/options/assumed_neighbour_model", 4)},
      {&violated, "/semantics/options/diagonal_corner_cutting",
       set("/semantics/options/diagonal_corner_cutting", "no")},
      {&violated, "/scenario/sha256", set("/scenario/sha256", 12)},
      {&violated, "/scenario/agents", set("/scenario/agents", -1)},
      {&violated, "/scenario/coins", set("/scenario/coins", 1.5)},
      {&violated, "/property/clauses", set("/property/clauses", 3)},
      {&violated, "/property/clauses/0", set("/property/clauses/0", 3)},
      {&violated, "/initial", set("/initial", "some")},
      {&violated, "/method", set("/method", "guess")},
      {&violated, "/method_requested", set("/method_requested", 3)},
      {&violated, "/verdict", set("/verdict", "maybe")},
      {&violated, "/fallback_reason", set("/fallback_reason", J::array())},
      {&violated, "/stats", set("/stats", J::array())},
      {&violated, "/stats/seconds", set("/stats/seconds", -3)},
      {&violated, "/stats/peak_memory_bytes", set("/stats/peak_memory_bytes", "lots")},
      {&violated, "/stats/max_states", set("/stats/max_states", -1)},
      {&violated, "/stats/threads", set("/stats/threads", 0)},
      {&violated, "/stats/threads", set("/stats/threads", 257)},
      {&violated, "/stats/threads", del("/stats/threads")},
      {&violated, "/stats/enumerated_successors", set("/stats/enumerated_successors", -2)},
      {&violated, "/stats/states", set("/stats/states", "x")},
      {&violated, "/stats/depth", del("/stats/depth")},
      {&violated, "/stats/level_sizes/0", set("/stats/level_sizes/0", -1)},
      {&violated, "/counterexample", del("/counterexample")},
      {&violated, "/counterexample/steps", set("/counterexample/steps", J::array())},
      {&violated, "/counterexample/steps/0/positions", set("/counterexample/steps/0/positions", J::array())},
      {&violated, "/counterexample/steps/0/positions/1", set("/counterexample/steps/0/positions/1", J::array({1}))},
      {&violated, "/counterexample/steps/0/proposals/0", set("/counterexample/steps/0/proposals/0", "fly")},
      {&violated, "/counterexample/steps/0/actions", del("/counterexample/steps/0/actions")},
      {&violated, "/counterexample/violation/kind", set("/counterexample/violation/kind", "teleport")},
      {&violated, "/counterexample/violation/step", set("/counterexample/violation/step", 9)},
      {&violated, "/counterexample/violation/cell", set("/counterexample/violation/cell", "here")},
      {&violated, "/counterexample/violation/message", del("/counterexample/violation/message")},
      {&violated, "/performance/seed", set("/performance/seed", -1)},
      {&violated, "/performance/episodes/1/steps", set("/performance/episodes/1/steps", "x")},
      {&violated, "/performance/mean_success", set("/performance/mean_success", -0.5)},
      {&violated, "/performance/t_pre_s", del("/performance/t_pre_s")},
      {&violated, "/performance/t_dep_s", set("/performance/t_dep_s", -1)},
      {&comp, "/stats/configurations", del("/stats/configurations")},
      {&comp, "/stats/threads", set("/stats/threads", 1)},
      {&comp, "/compositional/verdict", set("/compositional/verdict", "violated")},
      {&comp, "/compositional/kinds/0/sensing_range", set("/compositional/kinds/0/sensing_range", 40000)},
      {&comp, "/compositional/pairs/0/result", set("/compositional/pairs/0/result", "maybe")},
      {&comp, "/compositional/singles", del("/compositional/singles")},
  };
  for (const auto& [base, ptr, edit] : mutants) {
    J c = *base;
    edit(c);
    const std::string what = test::expect_error([&] { check_certificate_shape(c, "m.json"); }, errc::cert_malformed);
    const std::string where = *ptr == 0 ? std::string("m.json: a certificate") : std::string("m.json: ") + ptr + ":";
    EXPECT_NE(what.find(where), std::string::npos) << ptr << ": " << what;
  }
}

// Where explain's check and check_certificate's differed before they were
// one (docs/formats/certificate.md, "What check-cert checks"), the stricter
// of the two, one test each.

// 1. The performance timings, not compared, were not checked by
// check-cert at all: now they are numbers >= 0 for it too.
TEST(CertificateShape, PerformanceTimingsAreBadInputForCheckCert) {
  const Scenario sc = good("two_agents_see_each_other.json");
  auto cert = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  cert["performance"] = performance_evidence();
  EXPECT_TRUE(check_certificate(cert, sc, "c.json").ok);
  cert["performance"].erase("t_pre_s");
  test::expect_error([&] { (void)check_certificate(cert, sc, "c.json"); }, errc::cert_malformed);
  cert["performance"] = performance_evidence();
  cert["performance"]["t_dep_s"] = "fast";
  test::expect_error([&] { (void)check_certificate(cert, sc, "c.json"); }, errc::cert_malformed);
}

// The certificate is malformed for the shape check (explain refuses it),
// and check-cert, which lists wrong claims instead, refutes it: its problems.
std::vector<std::string> refused_and_refuted(const nlohmann::json& cert, const Scenario& sc) {
  test::expect_error([&] { check_certificate_shape(cert, "c.json"); }, errc::cert_malformed);
  const auto check = check_certificate(cert, sc, "c.json");
  EXPECT_FALSE(check.ok);
  return check.problems;
}

// 2. threads 0 passed explain (0..256), check-cert refuted it: 1..256 for
// both (explain refuses, check-cert still lists it as a wrong claim).
TEST(CertificateShape, ThreadsZeroIsRefusedByBoth) {
  const Scenario sc = good("two_agents_see_each_other.json");
  auto cert = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  cert["stats"]["threads"] = 0;
  const auto problems = refused_and_refuted(cert, sc);
  ASSERT_EQ(problems.size(), 1U);
  EXPECT_EQ(problems[0], "stats.threads must be an integer in 1..256");
}

// 3. threads or enumerated_successors on a compositional certificate passed
// explain; check-cert refuted them.
TEST(CertificateShape, ExhaustiveFiguresOnACompositionalCertificate) {
  const Scenario sc = good("two_agents_see_each_other.json");
  auto cert = certificate_for(sc, CertifyOptions::Choice::compositional);
  cert["stats"]["enumerated_successors"] = 4;
  const auto problems = refused_and_refuted(cert, sc);
  EXPECT_NE(std::find(problems.begin(), problems.end(), "stats.enumerated_successors without an exhaustive check"),
            problems.end());
}

// 4. A tool object with other fields passed explain; check-cert refuted it
// (its check 3 wants exactly name and version).
TEST(CertificateShape, ToolWithAnotherField) {
  const Scenario sc = good("two_agents_see_each_other.json");
  auto cert = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  cert["tool"]["build"] = "debug";
  (void)refused_and_refuted(cert, sc);
  // A tool of another version is well-formed: explain describes it,
  // check-cert refutes it.
  cert["tool"].erase("build");
  cert["tool"]["version"] = "99.0.0";
  EXPECT_NO_THROW(check_certificate_shape(cert, "c.json"));
  EXPECT_FALSE(check_certificate(cert, sc, "c.json").ok);
}

// 5. A proposal or action that is no action name passed explain (any
// string); check-cert refused it.
TEST(CertificateShape, UnknownActionName) {
  auto cert = certificate_for(good("blind_agents_two_apart_collide.json"), CertifyOptions::Choice::exhaustive);
  cert["counterexample"]["steps"][0]["proposals"][1] = "jump";
  test::expect_error([&] { check_certificate_shape(cert, "c.json"); }, errc::cert_malformed);
}

// 6. A counterexample in a certificate that is not violated: explain did
// not look at it, check-cert replayed it; now its shape is checked for both.
TEST(CertificateShape, CounterexampleOfACertifiedCertificate) {
  const Scenario sc = good("blind_agents_two_apart_collide.json");
  const auto violated = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  auto cert = certificate_for(good("two_agents_see_each_other.json"), CertifyOptions::Choice::exhaustive);
  cert["counterexample"] = violated["counterexample"];
  EXPECT_NO_THROW(check_certificate_shape(cert, "c.json"));
  cert["counterexample"]["violation"]["kind"] = "teleport";
  test::expect_error([&] { check_certificate_shape(cert, "c.json"); }, errc::cert_malformed);
}

// 7. A value of the wrong type or outside its set in a field check-cert
// compares with the re-run (a verdict that is none of the three, a state
// count that is text, an on_done that is neither): check-cert called it a
// difference (exit 1), explain refused it; now it is malformed for both.
TEST(CertificateShape, IllTypedComparedFieldsAreBadInput) {
  const Scenario sc = good("two_agents_see_each_other.json");
  const auto cert = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  for (const auto& [ptr, value] : std::vector<std::pair<const char*, nlohmann::json>>{
           {"/verdict", "maybe"}, {"/stats/states", "many"}, {"/semantics/options/on_done", "explode"}}) {
    auto c = cert;
    c[nlohmann::json::json_pointer(ptr)] = value;
    test::expect_error([&] { (void)check_certificate(c, sc, "c.json"); }, errc::cert_malformed);
  }
  // A well-typed edit stays a wrong claim.
  auto c = cert;
  c["semantics"]["options"]["on_done"] = "vanish";
  EXPECT_FALSE(check_certificate(c, sc, "c.json").ok);
}

// The claims stay claims for check-cert: a violated verdict without its
// counterexample is refused by explain and refuted by check-cert, as before.
TEST(CertificateShape, ViolatedWithoutCounterexample) {
  const Scenario sc = good("two_agents_see_each_other.json");
  auto cert = certificate_for(sc, CertifyOptions::Choice::exhaustive);
  cert["verdict"] = "violated";
  test::expect_error([&] { check_certificate_shape(cert, "c.json"); }, errc::cert_malformed);
  std::vector<std::string> claims;
  EXPECT_NO_THROW(check_certificate_shape(cert, "c.json", &claims));
  const auto check = check_certificate(cert, sc, "c.json");
  EXPECT_FALSE(check.ok);
}

}  // namespace
}  // namespace pshield
