#include <algorithm>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>

#include "command.hpp"
#include "pshield/floorplan/floorplan.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/scenario_io.hpp"

namespace pshield::cli {

MapSearchPath Common::search_path() const {
  std::vector<std::filesystem::path> dirs(map_path.begin(), map_path.end());
  const MapSearchPath env = MapSearchPath::from_environment();
  dirs.insert(dirs.end(), env.dirs().begin(), env.dirs().end());
  return MapSearchPath(std::move(dirs));
}

void add_common_options(CLI::App& sub, Common& common) {
  sub.add_option("--map-path", common.map_path,
                 "Folder to search for map and .scen files (before PSHIELD_MAP_PATH); repeatable");
  sub.add_flag("-q,--quiet", common.quiet, "Print nothing but errors");
}

CLI::Option* add_pretrain_option(CLI::App& sub, std::string& pretrain, const std::string& help) {
  return sub.add_option("--pretrain", pretrain, help)->check(CLI::IsMember(kPretrainValues))->capture_default_str();
}

CLI::Option* add_json_summary_flag(CLI::App& sub, bool& json, CLI::Option* output) {
  return sub.add_flag("--json", json, "Print one JSON summary on stdout (needs -o)")->needs(output);
}

void add_parked_option(CLI::App& sub, std::string& parked) {
  sub.add_option("--parked", parked,
                 "How shields treat an agent that has finished under on_done stay: static (a parked neighbour, only "
                 "its cell is forbidden) or mobile (its whole one-step reach is forbidden); overrides the scenario's "
                 "shield.parked, and so changes the scenario digest")
      ->check(CLI::IsMember(kParkedValues));
}

Scenario with_parked_override(const Scenario& scenario, const std::string& parked) {
  if (parked.empty()) return scenario;
  ShieldSpec spec = scenario.shield();
  spec.parked = *parked_from_string(parked);
  return scenario.with_shield(spec);
}

void add_rule_option(CLI::App& sub, std::string& rule) {
  sub.add_option("--rule", rule,
                 "The shields' monitor rule for neighbours at work: paper (a neighbour forbids its whole one-step "
                 "reach) or precedence (its cell, and a cell both could enter only when its move there has the higher "
                 "direction rank; needs sensing range >= 2); overrides the scenario's shield.rule, and so changes the "
                 "scenario digest")
      ->check(CLI::IsMember(kRuleValues));
}

Scenario with_rule_override(const Scenario& scenario, const std::string& rule) {
  if (rule.empty()) return scenario;
  ShieldSpec spec = scenario.shield();
  spec.rule = *rule_from_string(rule);
  return scenario.with_shield(spec);
}

void add_actions_option(CLI::App& sub, std::string& actions) {
  sub.add_option("--actions", actions,
                 "The actions policies choose among: paper (the motion model's moves; an agent stays only when its "
                 "shield makes it) or with_stay (the moves and stay); overrides the scenario's episode.actions, and "
                 "so changes the scenario digest (the shield is the same under both)")
      ->check(CLI::IsMember(kActionValues));
}

Scenario with_actions_override(const Scenario& scenario, const std::string& actions) {
  if (actions.empty()) return scenario;
  return scenario.with_actions(*action_set_from_string(actions));
}

void add_override_options(CLI::App& sub, Overrides& overrides, bool with_actions) {
  add_parked_option(sub, overrides.parked);
  add_rule_option(sub, overrides.rule);
  if (with_actions) add_actions_option(sub, overrides.actions);
}

Scenario load_with_overrides(const std::string& file, const Common& common, const Overrides& overrides) {
  return with_actions_override(
      with_rule_override(with_parked_override(load_scenario(file, common.search_path()), overrides.parked),
                         overrides.rule),
      overrides.actions);
}

void write_output(const std::string& path, const std::string& text) {
  if (path.empty()) {
    std::cout << text;
    return;
  }
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) throw pshield::Error(pshield::errc::io_read, {path, {}, 0, 0}, "cannot write the file");
}

namespace {

// Levenshtein distance, for suggesting the subcommand nearest a typo.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

// The first argument, when it is neither an option nor a subcommand: an
// error naming the nearest subcommand (none when nothing is near).
std::optional<std::string> unknown_subcommand_message(const CLI::App& app, std::string_view given) {
  if (given.empty() || given.front() == '-') return std::nullopt;
  std::string best;
  std::size_t best_distance = SIZE_MAX;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == given) return std::nullopt;
    const std::size_t d = edit_distance(given.substr(0, 64), sub->get_name());
    if (d < best_distance) {
      best_distance = d;
      best = sub->get_name();
    }
  }
  const std::string shown = pshield::escape_control(given.substr(0, 64)) + (given.size() > 64 ? "..." : "");
  std::string text = std::string(pshield::errc::cli_unknown_command) + ": unknown subcommand \"" + shown + "\"";
  // Near: at most a third of the letters wrong (certfy, valdiate, expain).
  if (best_distance <= std::max<std::size_t>(2, best.size() / 3)) text += "; did you mean \"" + best + "\"?";
  return text + " (pshield --help lists the subcommands)";
}

// The scenario file the chosen subcommand was given as its positional
// `scenario` argument ("" when it has none): the file to name in an error
// that the library raised without one (a search's state budget, a limit of
// tabular pretraining), which concerns that scenario.
std::string scenario_argument(const CLI::App& app) {
  std::string found;
  const CLI::App* sub = &app;
  while (sub != nullptr) {
    for (const CLI::Option* o : sub->get_options()) {
      if (o->get_positional() && o->get_name() == "scenario" && o->count() > 0) found = o->results().front();
    }
    const auto chosen = sub->get_subcommands();
    sub = chosen.empty() ? nullptr : chosen.front();
  }
  return found;
}

}  // namespace pshield::cli

int main(int argc, char** argv) {
  using namespace pshield::cli;
  CLI::App app{"pshield: certified decentralized shields for multi-agent grid worlds"};
  app.set_version_flag("--version", version_text(), "Print the version and the git commit pshield was built from");
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 certified / right / done, 1 violated / wrong, 2 bad input (an error id names the file and "
      "field), 3 a limit hit or inconclusive, 4 internal error (docs/errors.md).");
  pshield::enable_floorplan_maps();  // scenarios may name a floor plan as their map
  Common common;
  Action action;
  register_validate(app, common, action);
  register_show(app, common, action);
  register_scen_gen(app, common, action);
  register_certify(app, common, action);
  register_check_cert(app, common, action);
  register_explain(app, common, action);
  register_export(app, common, action);
  register_run(app, common, action);
  register_train(app, common, action);
  register_rasterize(app, common, action);
  register_render(app, common, action);
  register_optimal(app, common, action);
  register_experiment(app, common, action);
  if (argc > 1) {
    if (const auto message = unknown_subcommand_message(app, argv[1])) {
      std::cerr << *message << '\n';
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  try {
    return action();
  } catch (const pshield::Error& e) {
    const std::string scenario = scenario_argument(app);
    if (e.where().file.empty() && !scenario.empty()) {
      const pshield::SourceLocation& w = e.where();
      std::cerr << e.relocated({scenario, w.pointer, w.line, w.column}).what() << '\n';
    } else {
      std::cerr << e.what() << '\n';
    }
    // The state budget or the memory of a search: the input is fine, the
    // search was cut short.
    return e.id() == pshield::errc::verify_budget ? kExitLimit : kExitBadInput;
  } catch (const std::bad_alloc&) {
    // Verification turns its own bad_alloc into pshield.verify.E001; one
    // that gets here came from elsewhere.
    std::cerr << pshield::errc::out_of_memory << ": pshield ran out of memory\n";
    return kExitInternal;
  } catch (const std::exception& e) {
    // Not bad input as far as we know, but never a crash either.
    std::cerr << pshield::errc::internal << ": internal error: " << pshield::escape_control(e.what()) << '\n';
    return kExitInternal;
  } catch (...) {
    std::cerr << pshield::errc::internal << ": internal error: an unknown exception\n";
    return kExitInternal;
  }
}
