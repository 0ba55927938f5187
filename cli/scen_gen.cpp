#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "format.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/movingai.hpp"

namespace pshield::cli {

void register_scen_gen(CLI::App& app, Common& common, Action& action) {
  struct Options {
    bool json = false;
    std::string map;
    std::size_t count = 0;
    std::uint64_t seed = 1;
    bool well_formed = false;
    std::string out;
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "scen-gen", "Write a random MovingAI .scen: distinct starts and goals in the map's largest component");
  sub->add_option("map", opts->map, "MovingAI .map file")->required();
  sub->add_option("-n,--count", opts->count, "Number of agents")->required()->check(CLI::PositiveNumber);
  sub->add_option("--seed", opts->seed, "Random seed (same seed, same file)")->capture_default_str();
  sub->add_flag("--well-formed", opts->well_formed,
                "Draw the goals so that agents parked on them never cut anyone off from a goal, whatever the order "
                "of arrival (the map without the goals stays connected, every goal keeps a neighbour in it)");
  auto* out = sub->add_option("-o,--output", opts->out, "Output .scen file (default: stdout)");
  add_json_summary_flag(*sub, opts->json, out);
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      const auto path = common.search_path().resolve(opts->map, ".", "<command line>", "map");
      const Grid grid = read_movingai_map(path);
      const auto entries = generate_scen(grid, path.filename().string(), opts->count, opts->seed, opts->well_formed);
      const std::string text = write_movingai_scen(entries);
      write_output(opts->out, text);
      if (opts->json) {
        std::cout << nlohmann::ordered_json{{"map", opts->map},
                                            {"agents", entries.size()},
                                            {"seed", opts->seed},
                                            {"well_formed", opts->well_formed},
                                            {"output", opts->out}}
                         .dump(2)
                  << '\n';
      } else if (!opts->out.empty() && !common.quiet) {
        std::cerr << "wrote " << count(entries.size(), "agent") << " to " << escape_control(opts->out) << '\n';
      }
      return kExitOk;
    };
  });
}

}  // namespace pshield::cli
