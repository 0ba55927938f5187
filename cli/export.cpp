#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/synth/winning.hpp"
#include "pshield/verify/promela.hpp"

namespace pshield::cli {

void register_export(CLI::App& app, Common& common, Action& action) {
  struct Options {
    bool json = false;
    std::string scenario;
    std::string format;
    std::string out;
    std::string initial = "given";
    std::size_t max_states = 20000;
    Overrides overrides;  // --parked, --rule
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand("export",
                                 "Write the composed shielded system in another tool's language: promela, a model "
                                 "for the SPIN model checker that asserts the safety property; graphml or dot, the "
                                 "joint shielded transition graph W_0..W_t of a small instance (exit 0 written, 2 "
                                 "bad input or too large)");
  sub->add_option("scenario", opts->scenario, "Scenario file (.json)")->required();
  sub->add_option("--format", opts->format, "Output format: promela, graphml or dot")
      ->required()
      ->check(CLI::IsMember({"promela", "graphml", "dot"}));
  sub->add_option("--max-states", opts->max_states, "Largest joint graph to export (graphml, dot)")
      ->capture_default_str();
  auto* out = sub->add_option("-o,--output", opts->out, "Output file (default: stdout)");
  add_json_summary_flag(*sub, opts->json, out);
  sub->add_option("--initial", opts->initial, "W_0: the given start (given) or every safe joint state (all)")
      ->check(CLI::IsMember({"given", "all"}))
      ->capture_default_str();
  add_override_options(*sub, opts->overrides, false);
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      const Scenario scenario = load_with_overrides(opts->scenario, common, opts->overrides);
      const Shield shield(scenario);
      const Initial initial = opts->initial == "all" ? Initial::all : Initial::given;
      std::string text;
      if (opts->format == "promela") {
        text = export_promela(shield, initial);
      } else {
        const JointGraph graph = build_joint_graph(shield, initial, opts->max_states);
        text = opts->format == "dot" ? joint_graph_dot(scenario, graph) : joint_graph_graphml(scenario, graph);
      }
      write_output(opts->out, text);
      if (opts->json) {
        std::cout << nlohmann::ordered_json{{"scenario", scenario.name()},
                                            {"format", opts->format},
                                            {"initial", opts->initial},
                                            {"output", opts->out},
                                            {"bytes", text.size()}}
                         .dump(2)
                  << '\n';
      } else if (!common.quiet && !opts->out.empty()) {
        std::cerr << scenario.name() << ": wrote " << opts->format << " (initial " << opts->initial << ") to "
                  << escape_control(opts->out) << '\n';
      }
      return kExitOk;
    };
  });
}

}  // namespace pshield::cli
