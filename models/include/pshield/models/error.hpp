#pragma once
// The one exception family for bad input. Every error carries a stable,
// greppable id (catalogued in docs/errors.md) and where it was found: a file
// plus a JSON pointer, or a file plus line and column.

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace pshield {

struct SourceLocation {
  std::string file;     // as the user named it; empty when unknown
  std::string pointer;  // RFC 6901 JSON pointer, e.g. "/agents/1/start"
  int line = 0;         // 1-based; 0 when unknown
  int column = 0;       // 1-based; 0 when unknown

  [[nodiscard]] std::string to_string() const;
};

class Error : public std::runtime_error {
 public:
  Error(std::string_view id, SourceLocation where, std::string_view message);

  [[nodiscard]] const std::string& id() const noexcept { return id_; }
  [[nodiscard]] const SourceLocation& where() const noexcept { return where_; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

  // The same error, located elsewhere (used when a loader knows better where
  // a value came from than the code that rejected it).
  [[nodiscard]] Error relocated(SourceLocation where) const;

 private:
  std::string id_;
  SourceLocation where_;
  std::string message_;
};

// The error catalogue: every id pshield can raise for bad input.
namespace errc {
// files
inline constexpr std::string_view io_read = "pshield.io.E001";
inline constexpr std::string_view io_not_regular = "pshield.io.E002";
inline constexpr std::string_view json_syntax = "pshield.json.E001";
inline constexpr std::string_view json_duplicate_key = "pshield.json.E002";
// scenario files
inline constexpr std::string_view scenario_format = "pshield.scenario.E001";
inline constexpr std::string_view unknown_field = "pshield.scenario.E002";
inline constexpr std::string_view wrong_type = "pshield.scenario.E003";
inline constexpr std::string_view missing_field = "pshield.scenario.E004";
inline constexpr std::string_view out_of_range = "pshield.scenario.E005";
inline constexpr std::string_view bad_coordinate = "pshield.scenario.E006";
inline constexpr std::string_view bad_name = "pshield.scenario.E007";
inline constexpr std::string_view no_agents = "pshield.scenario.E008";
inline constexpr std::string_view agents_source = "pshield.scenario.E009";
inline constexpr std::string_view unknown_value = "pshield.scenario.E010";
inline constexpr std::string_view off_map = "pshield.scenario.E011";
inline constexpr std::string_view blocked_cell = "pshield.scenario.E012";
inline constexpr std::string_view shared_start = "pshield.scenario.E013";
inline constexpr std::string_view shared_goal = "pshield.scenario.E014";
inline constexpr std::string_view unreachable = "pshield.scenario.E015";
inline constexpr std::string_view start_on_coin = "pshield.scenario.E016";
inline constexpr std::string_view unknown_colour = "pshield.scenario.E017";
inline constexpr std::string_view no_coin_of_colour = "pshield.scenario.E018";
inline constexpr std::string_view shared_coin_cell = "pshield.scenario.E019";
inline constexpr std::string_view map_source = "pshield.scenario.E020";
inline constexpr std::string_view scen_too_short = "pshield.scenario.E021";
inline constexpr std::string_view scen_map_mismatch = "pshield.scenario.E022";
inline constexpr std::string_view agent_task = "pshield.scenario.E023";
inline constexpr std::string_view name_control = "pshield.scenario.E024";
// maps
inline constexpr std::string_view map_empty = "pshield.map.E001";
inline constexpr std::string_view map_ragged = "pshield.map.E002";
inline constexpr std::string_view map_height = "pshield.map.E003";
inline constexpr std::string_view map_too_large = "pshield.map.E004";
inline constexpr std::string_view map_header = "pshield.map.E005";
inline constexpr std::string_view map_not_found = "pshield.map.E006";
inline constexpr std::string_view map_character = "pshield.map.E007";
// MovingAI .scen files
inline constexpr std::string_view scen_syntax = "pshield.scen.E001";
inline constexpr std::string_view scen_off_map = "pshield.scen.E002";
inline constexpr std::string_view scen_blocked = "pshield.scen.E003";
// verification
inline constexpr std::string_view verify_budget = "pshield.verify.E001";
inline constexpr std::string_view cert_malformed = "pshield.cert.E001";
// runtime
inline constexpr std::string_view policy_malformed = "pshield.policy.E001";
inline constexpr std::string_view policy_mismatch = "pshield.policy.E002";
// floor plans
inline constexpr std::string_view floorplan_malformed = "pshield.floorplan.E001";
inline constexpr std::string_view floorplan_geometry = "pshield.floorplan.E002";
// traces and pictures
inline constexpr std::string_view trace_malformed = "pshield.trace.E001";
inline constexpr std::string_view render_output = "pshield.render.E001";
inline constexpr std::string_view render_png = "pshield.render.E002";
inline constexpr std::string_view render_gif = "pshield.render.E003";
// experiments
inline constexpr std::string_view experiment_args = "pshield.experiment.E001";
inline constexpr std::string_view experiment_csv = "pshield.experiment.E002";
// not bad input: a bug or the machine (exit code 4)
inline constexpr std::string_view cli_unknown_command = "pshield.cli.E001";

inline constexpr std::string_view internal = "pshield.internal.E001";
inline constexpr std::string_view out_of_memory = "pshield.internal.E002";
}  // namespace errc

// Text safe for a terminal: control characters (C0, DEL, C1) and bytes that
// are not UTF-8 become visible escapes (\n, \t, \x1b, \u009b), so a name or
// path from a file cannot move the cursor, ring the bell or change colours.
// Printable ASCII and valid UTF-8 pass unchanged.
[[nodiscard]] std::string escape_control(std::string_view text);

// Text from an input file as a message may quote it: at most `max` bytes, cut
// with "..." (escape_control, applied to every message, shows a UTF-8
// sequence the cut splits as escapes). No error quotes a file at length.
[[nodiscard]] std::string brief_text(std::string_view text, std::size_t max = 40);

// True when the text has a character escape_control would escape.
[[nodiscard]] bool has_control(std::string_view text);

struct ErrorInfo {
  std::string_view id;
  std::string_view summary;
};

// Every id above with a one-line summary; docs/errors.md documents each one
// (a test holds the two together).
[[nodiscard]] std::span<const ErrorInfo> error_catalogue();

}  // namespace pshield
