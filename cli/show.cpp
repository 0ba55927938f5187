#include <unistd.h>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "command.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/models/text_view.hpp"

namespace pshield::cli {

bool stdout_wants_colour() {
  if (std::getenv("NO_COLOR") != nullptr) return false;
  const char* term = std::getenv("TERM");
  if (term != nullptr && std::strcmp(term, "dumb") == 0) return false;
  return isatty(STDOUT_FILENO) != 0;
}

void register_show(CLI::App& app, Common& common, Action& action) {
  struct Options {
    std::string file;
    std::string colour = "auto";
    std::size_t legend = 26;
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand("show", "Draw a scenario's map, agents, goals and coins in the terminal");
  sub->add_option("file", opts->file, "Scenario file (.json)")->required();
  sub->add_option("--color", opts->colour, "auto (colour on a terminal), always or never")
      ->check(CLI::IsMember({"auto", "always", "never"}))
      ->capture_default_str();
  sub->add_option("--legend", opts->legend, "How many agents the legend lists")->capture_default_str();
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      const Scenario s = load_scenario(opts->file, common.search_path());
      TextViewOptions view;
      view.colour = opts->colour == "always" || (opts->colour == "auto" && stdout_wants_colour());
      view.max_legend_agents = opts->legend;
      std::cout << render_text(s, view);
      return kExitOk;
    };
  });
}

}  // namespace pshield::cli
