#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "command.hpp"
#include "format.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/render/render.hpp"

namespace pshield::cli {

void register_render(CLI::App& app, Common& common, Action& action) {
  struct Options {
    bool json = false;
    std::string scenario;
    std::string trace;
    std::string cert;
    std::string heatmap = "none";
    std::string out;
    int cell_px = 0;
    std::size_t max_states = 20000;
    std::optional<std::size_t> step;
    std::string paths = "auto";
    std::vector<std::string> agents;
    bool bare = false;
    int fps = 4;
    std::size_t max_frames = 300;
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "render",
      "Draw a scenario, optionally with an episode trace, a certificate's counterexample and a heatmap, as SVG, PNG, "
      "an animated GIF or a self-contained HTML replay page (the format follows the extension of -o)");
  sub->add_option("scenario", opts->scenario, "Scenario file (.json)")->required();
  sub->add_option("--trace", opts->trace, "A pshield-trace/1 of the scenario (pshield run --trace): paths, replay");
  sub->add_option("--cert", opts->cert,
                  "A pshield-certificate/1 of the scenario (pshield certify): a violated one's counterexample is "
                  "drawn step by step");
  sub->add_option("--heatmap", opts->heatmap,
                  "visits (per cell, how often an agent stood there in the trace), interventions (per cell, the shield "
                  "interventions of the trace there) or winning (per cell, the joint "
                  "states of the winning-region graph with an agent there; small instances)")
      ->check(CLI::IsMember({"none", "visits", "interventions", "winning"}))
      ->capture_default_str();
  sub->add_option("--cell-px", opts->cell_px, "Pixels per cell (default: about 800 px on the longer side)")
      ->check(CLI::Range(1, 1024));
  sub->add_option("--max-states", opts->max_states, "State budget of --heatmap winning")->capture_default_str();
  sub->add_option("--step", opts->step,
                  "SVG and PNG: draw this step of the trace (or of the counterexample): the agents where they stand, "
                  "each pointing along its last move, and the paths up to it (default: step 0, whole paths)");
  sub->add_option("--paths", opts->paths,
                  "SVG, PNG and GIF: the agents' paths: auto (drawn for fleets of up to " +
                      std::to_string(render::kPathsUpTo) + " agents), all or none")
      ->check(CLI::IsMember({"auto", "all", "none"}))
      ->capture_default_str();
  sub->add_option("--agents", opts->agents,
                  "SVG, PNG and GIF: single out these agents (names, comma-separated): only their paths and names, the "
                  "others faint")
      ->delimiter(',');
  sub->add_flag("--bare", opts->bare, "SVG, PNG and GIF: the map alone, without the axes and the legend");
  sub->add_option("--fps", opts->fps, "GIF: steps per second")->check(CLI::Range(1, 50))->capture_default_str();
  sub->add_option("--max-frames", opts->max_frames,
                  "GIF: at most this many frames (a longer episode shows evenly spaced steps, the last included)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{10000}))
      ->capture_default_str();
  sub->add_option("-o,--output", opts->out, "Output file: .svg, .png, .gif (animated) or .html")->required();
  sub->add_flag("--json", opts->json, "Print one JSON summary on stdout");
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      const auto t0 = std::chrono::steady_clock::now();
      const auto format = render::output_format_for(opts->out);
      if (!format) {
        const std::string ext = std::filesystem::path(opts->out).extension().string();
        throw Error(errc::render_output, {opts->out, {}, 0, 0},
                    (ext.empty() ? std::string("the output has no extension") : "unknown extension \"" + ext + "\"") +
                        ": name it .svg, .png, .gif or .html");
      }
      const render::Heatmap heatmap = opts->heatmap == "visits"          ? render::Heatmap::visits
                                      : opts->heatmap == "interventions" ? render::Heatmap::interventions
                                      : opts->heatmap == "winning"       ? render::Heatmap::winning
                                                                         : render::Heatmap::none;
      if ((heatmap == render::Heatmap::visits || heatmap == render::Heatmap::interventions) && opts->trace.empty()) {
        throw Error(errc::render_output, {opts->out, {}, 0, 0},
                    "--heatmap " + opts->heatmap + " counts a trace: give --trace");
      }
      const Scenario scenario = load_scenario(opts->scenario, common.search_path());
      std::optional<render::Trace> trace;
      if (!opts->trace.empty()) trace = render::load_trace(opts->trace, scenario);
      std::optional<render::CertificateView> cert;
      if (!opts->cert.empty()) cert = render::load_certificate(opts->cert, scenario);
      render::CellCounts counts;
      if (heatmap == render::Heatmap::visits) counts = render::visit_counts(scenario.grid(), *trace);
      if (heatmap == render::Heatmap::interventions) counts = render::intervention_counts(scenario.grid(), *trace);
      if (heatmap == render::Heatmap::winning) counts = render::winning_counts(scenario, opts->max_states);

      render::RenderInput in;
      in.scenario = &scenario;
      in.trace = trace ? &*trace : nullptr;
      in.certificate = cert ? &*cert : nullptr;
      in.heatmap = heatmap;
      in.counts = heatmap == render::Heatmap::none ? nullptr : &counts;
      render::SvgOptions svg;
      svg.cell_px = opts->cell_px;
      if (*format != render::OutputFormat::html) {
        svg.step = opts->step;
        svg.paths = opts->paths == "all"    ? render::SvgOptions::Paths::all
                    : opts->paths == "none" ? render::SvgOptions::Paths::none
                                            : render::SvgOptions::Paths::automatic;
        for (const std::string& name : opts->agents) {
          const auto& agents = scenario.agents();
          const auto it =
              std::find_if(agents.begin(), agents.end(), [&](const AgentSpec& a) { return a.name == name; });
          if (it == agents.end()) {
            throw Error(errc::render_output, {opts->out, {}, 0, 0},
                        "--agents: the scenario has no agent \"" + escape_control(name.substr(0, 80)) + "\"");
          }
          svg.selected.push_back(static_cast<std::size_t>(it - agents.begin()));
        }
        svg.decorations = !opts->bare;
        render::check_step(in, svg, opts->out);
      }
      if (*format == render::OutputFormat::gif) {
        if (trace == std::nullopt && (cert == std::nullopt || cert->frames.empty())) {
          throw Error(errc::render_output, {opts->out, {}, 0, 0},
                      "a GIF animates a trace or a counterexample: give --trace, or --cert of a violated certificate");
        }
        if (opts->step) {
          throw Error(errc::render_output, {opts->out, {}, 0, 0}, "--step draws one step: write .svg or .png");
        }
      }
      std::string bytes;
      switch (*format) {
        case render::OutputFormat::svg:
          bytes = render::render_svg(in, svg);
          break;
        case render::OutputFormat::png:
          bytes = render::render_png(in, svg);
          break;
        case render::OutputFormat::html:
          bytes = render::render_html(in, svg);
          break;
        case render::OutputFormat::gif:
          bytes = render::render_gif(in, svg, {opts->fps, opts->max_frames});
          break;
      }
      write_output(opts->out, bytes);
      const render::PixelSize size = render::picture_size(in, svg);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (opts->json) {
        std::cout << nlohmann::ordered_json{{"output", opts->out},
                                            {"width_px", size.width},
                                            {"height_px", size.height},
                                            {"bytes", bytes.size()},
                                            {"seconds", tidy(seconds)}}
                         .dump(2)
                  << '\n';
      } else if (!common.quiet) {
        std::cout << "wrote " << escape_control(opts->out) << ": " << grouped(static_cast<std::int64_t>(size.width))
                  << " x " << grouped(static_cast<std::int64_t>(size.height)) << " px, "
                  << cli::bytes(static_cast<std::uint64_t>(bytes.size())) << ", " << duration(seconds) << '\n';
      }
      return kExitOk;
    };
  });
}

}  // namespace pshield::cli
