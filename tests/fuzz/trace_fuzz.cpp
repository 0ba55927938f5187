// Fuzz target: a trace (pshield-trace/1, what `pshield run --trace` writes),
// read as `pshield render SCENARIO --trace` reads it, against the scenario of
// the bad-input corpus (tests/data/good/two_agents_see_each_other.json), and
// then drawn (SVG, with the visits heatmap), since a trace that passes the
// reader must be drawable. See fuzz_support.hpp for what counts as a finding.

#include "fuzz_support.hpp"
#include "pshield/render/render.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<pshield::Scenario> scenarios =
      pshield::fuzz::load_scenarios({"tests/data/good/two_agents_see_each_other.json"});
  const std::string_view text = pshield::fuzz::as_text(data, size);
  pshield::fuzz::self_test_trap(text);
  pshield::fuzz::reads_cleanly([&] {
    const nlohmann::json j = pshield::parse_json_text(text, "fuzz.trace.json");
    for (const pshield::Scenario& sc : scenarios) {
      const pshield::render::Trace trace = pshield::render::parse_trace(j, "fuzz.trace.json", sc);
      const pshield::render::CellCounts counts = pshield::render::visit_counts(sc.grid(), trace);
      pshield::render::RenderInput in;
      in.scenario = &sc;
      in.trace = &trace;
      in.heatmap = pshield::render::Heatmap::visits;
      in.counts = &counts;
      pshield::render::SvgOptions options;
      options.step = pshield::render::step_count(in) - 1;
      options.decorations = true;
      (void)pshield::render::render_svg(in, options);
    }
  });
  return 0;
}
