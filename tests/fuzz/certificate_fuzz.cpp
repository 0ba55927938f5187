// Fuzz target: a certificate (pshield-certificate/1) as `pshield check-cert
// CERT SCENARIO` reads it: the shape, the claims re-derived by re-running the
// check (check_certificate, with a small state budget), the counterexample
// replayed, and the performance evidence re-run (the CLI's
// check_performance, compiled into the target). Against a scenario whose
// shields are safe and one whose blind agents collide, so that certified and
// violated certificates both reach past the digest check. A refuted claim is
// a normal outcome (check-cert exits 1); only what fuzz_support.hpp lists is
// a finding.

#include "fuzz_support.hpp"
#include "performance.hpp"
#include "pshield/verify/certificate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<pshield::Scenario> scenarios = pshield::fuzz::load_scenarios(
      {"tests/data/good/two_agents_see_each_other.json", "tests/data/good/blind_agents_two_apart_collide.json"});
  const std::string_view text = pshield::fuzz::as_text(data, size);
  pshield::fuzz::self_test_trap(text);
  for (const pshield::Scenario& sc : scenarios) {
    pshield::fuzz::reads_cleanly([&] {
      const nlohmann::json cert = pshield::parse_json_text(text, "fuzz.cert");
      pshield::CheckLimits limits;
      limits.max_states = 100000;
      const pshield::CertificateCheck check = pshield::check_certificate(cert, sc, "fuzz.cert", limits);
      if (!check.other_scenario && cert.contains("performance")) {
        (void)pshield::cli::check_performance(pshield::Shield(sc), cert["performance"], "fuzz.cert");
      }
    });
  }
  return 0;
}
