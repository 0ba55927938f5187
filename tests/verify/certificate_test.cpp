#include "pshield/verify/certificate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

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
  auto c10 = cert;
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

}  // namespace
}  // namespace pshield
