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

// The values of the options several subcommands take, one list each: the
// CLI11 checks of the options below and the experiment argument checks
// (experiment_support.cpp) both use them.
inline const std::vector<std::string> kRuleValues{"paper", "precedence"};
inline const std::vector<std::string> kParkedValues{"static", "mobile"};
inline const std::vector<std::string> kActionValues{"paper", "with_stay"};
inline const std::vector<std::string> kProtocolValues{"priority", "paper"};
inline const std::vector<std::string> kPretrainValues{"auto", "q-learning", "exact"};
inline constexpr int kMaxThreads = 256;

// --threads N, 1..kMaxThreads (the default shown); `help` says what runs on them.
template <typename T>
CLI::Option* add_threads_option(CLI::App& sub, T& threads, const std::string& help) {
  return sub.add_option("--threads", threads, help)
      ->check(CLI::Range(T{1}, static_cast<T>(kMaxThreads)))
      ->capture_default_str();
}

// --pretrain auto|q-learning|exact (the default shown): how Q^tr is learned;
// `help` says for what.
CLI::Option* add_pretrain_option(CLI::App& sub, std::string& pretrain, const std::string& help);

// --json beside -o: one JSON summary on stdout, the output in the file.
CLI::Option* add_json_summary_flag(CLI::App& sub, bool& json, CLI::Option* output);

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

// The overrides of a scenario's shield.parked, shield.rule and
// episode.actions (empty: keep it).
struct Overrides {
  std::string parked;
  std::string rule;
  std::string actions;
};
// --parked and --rule, and with `with_actions` --actions, as above.
void add_override_options(CLI::App& sub, Overrides& overrides, bool with_actions);
// The scenario file, loaded, with the overrides.
[[nodiscard]] Scenario load_with_overrides(const std::string& file, const Common& common, const Overrides& overrides);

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
