#pragma once
// The CLI's subcommands. Each file registers one subcommand and returns the
// action to run once parsing succeeded; the logic lives in the libraries.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pshield/models/map_search.hpp"
#include "pshield/models/scenario.hpp"

namespace pshield::cli {

// Exit codes of every subcommand (docs/errors.md "Exit codes"): a script can
// tell a proof from a refutation from bad input from a limit from a bug.
inline constexpr int kExitOk = 0;        // certified, the certificate holds, done
inline constexpr int kExitViolated = 1;  // violated, or the certificate is wrong
inline constexpr int kExitBadInput = 2;  // bad input or usage (an error id names it)
inline constexpr int kExitLimit = 3;     // a limit hit (pshield.verify.E001) or inconclusive
inline constexpr int kExitInternal = 4;  // an internal error (pshield.internal.E00x)

using Action = std::function<int()>;

// Options every subcommand shares.
struct Common {
  std::vector<std::string> map_path;  // --map-path, searched before PSHIELD_MAP_PATH
  bool quiet = false;

  [[nodiscard]] MapSearchPath search_path() const;
};

void add_common_options(CLI::App& sub, Common& common);

// --parked static|mobile: overrides the scenario's shield.parked (empty: keep
// it). The option is part of the scenario, so of its digest.
void add_parked_option(CLI::App& sub, std::string& parked);
[[nodiscard]] Scenario with_parked_override(const Scenario& scenario, const std::string& parked);

// --rule paper|precedence: overrides the scenario's shield.rule (empty: keep
// it). Like --parked, it is part of the scenario and of its digest.
void add_rule_option(CLI::App& sub, std::string& rule);
[[nodiscard]] Scenario with_rule_override(const Scenario& scenario, const std::string& rule);

// --actions paper|with_stay: overrides the scenario's episode.actions (empty:
// keep it). It changes the policies' tables, not the shield; it is part of
// the scenario and of its digest, so a policy is trained and run under one.
void add_actions_option(CLI::App& sub, std::string& actions);
[[nodiscard]] Scenario with_actions_override(const Scenario& scenario, const std::string& actions);

// Writes text to the file, or to stdout when the path is empty; throws
// pshield.io.E001 when the file cannot be written.
void write_output(const std::string& path, const std::string& text);

void register_validate(CLI::App& app, Common& common, Action& action);
void register_show(CLI::App& app, Common& common, Action& action);
void register_scen_gen(CLI::App& app, Common& common, Action& action);
void register_certify(CLI::App& app, Common& common, Action& action);
void register_check_cert(CLI::App& app, Common& common, Action& action);
void register_export(CLI::App& app, Common& common, Action& action);
void register_run(CLI::App& app, Common& common, Action& action);
void register_train(CLI::App& app, Common& common, Action& action);
void register_rasterize(CLI::App& app, Common& common, Action& action);
void register_render(CLI::App& app, Common& common, Action& action);
void register_optimal(CLI::App& app, Common& common, Action& action);
void register_experiment(CLI::App& app, Common& common, Action& action);
void register_explain(CLI::App& app, Common& common, Action& action);

// "pshield X.Y.Z" and, on a second line, the git commit it was built from.
[[nodiscard]] std::string version_text();

// True when stdout is a terminal that takes ANSI colour (and NO_COLOR is unset).
[[nodiscard]] bool stdout_wants_colour();

}  // namespace pshield::cli
