// Fuzz target: the counterexample of a certificate as `pshield render
// SCENARIO --cert` reads it (render's own reader, which takes the verdict and
// the counterexample's steps and violation from the certificate), against a
// scenario whose shields are safe and one whose blind agents collide, then
// drawn (SVG) at its last step. See fuzz_support.hpp for what counts as a
// finding.

#include "fuzz_support.hpp"
#include "pshield/render/render.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<pshield::Scenario> scenarios = pshield::fuzz::load_scenarios(
      {"tests/data/good/two_agents_see_each_other.json", "tests/data/good/blind_agents_two_apart_collide.json"});
  const std::string_view text = pshield::fuzz::as_text(data, size);
  pshield::fuzz::self_test_trap(text);
  for (const pshield::Scenario& sc : scenarios) {
    pshield::fuzz::reads_cleanly([&] {
      const nlohmann::json j = pshield::parse_json_text(text, "fuzz.cert");
      const pshield::render::CertificateView cert = pshield::render::parse_certificate(j, "fuzz.cert", sc);
      pshield::render::RenderInput in;
      in.scenario = &sc;
      in.certificate = &cert;
      pshield::render::SvgOptions options;
      options.step = pshield::render::step_count(in) - 1;
      options.decorations = true;
      (void)pshield::render::render_svg(in, options);
    });
  }
  return 0;
}
