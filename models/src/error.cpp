#include "pshield/models/error.hpp"

#include <array>

namespace pshield {

std::string SourceLocation::to_string() const {
  std::string out = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    out += ':' + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  if (!pointer.empty()) out += ": " + pointer;
  return out;
}

namespace {
std::string compose(std::string_view id, const SourceLocation& where, std::string_view message) {
  std::string out(id);
  out += ": ";
  out += where.to_string();
  out += ": ";
  out += message;
  return out;
}
}  // namespace

Error::Error(std::string_view id, SourceLocation where, std::string_view message)
    : std::runtime_error(compose(id, where, message)), id_(id), where_(std::move(where)), message_(message) {}

Error Error::relocated(SourceLocation where) const {
  return Error(id_, std::move(where), message_);
}

std::span<const ErrorInfo> error_catalogue() {
  static constexpr std::array<ErrorInfo, 47> kCatalogue{{
      {errc::io_read, "a file cannot be opened or read"},
      {errc::json_syntax, "the file is not well-formed JSON"},
      {errc::json_duplicate_key, "a JSON object names the same key twice"},
      {errc::scenario_format, "the \"format\" field is missing or not pshield-scenario/1"},
      {errc::unknown_field, "a field that the format does not define (a typo?)"},
      {errc::wrong_type, "a value of the wrong JSON type"},
      {errc::missing_field, "a required field is absent"},
      {errc::out_of_range, "a number outside its allowed range"},
      {errc::bad_coordinate, "a coordinate that is not [x, y] with two integers"},
      {errc::bad_name, "an agent or scenario name that is empty or used twice"},
      {errc::no_agents, "the scenario has no agents"},
      {errc::agents_source, "neither or both of \"agents\" and \"agents_from\""},
      {errc::unknown_value, "a string that is not one of the allowed values"},
      {errc::off_map, "a coordinate outside the map"},
      {errc::blocked_cell, "a start, goal or coin on a blocked cell"},
      {errc::shared_start, "two agents start on one cell"},
      {errc::shared_goal, "two agents share a goal cell while finished agents stay"},
      {errc::unreachable, "a goal or coin that the agent cannot reach from its start"},
      {errc::start_on_coin, "an agent starts on a coin cell"},
      {errc::unknown_colour, "a coin colour outside the palette"},
      {errc::no_coin_of_colour, "an agent collects a colour that has no coin"},
      {errc::shared_coin_cell, "two coins on one cell"},
      {errc::map_source, "the map names neither or both of \"rows\" and \"file\""},
      {errc::scen_too_short, "agents_from asks for more agents than the .scen holds"},
      {errc::scen_map_mismatch, "a .scen line is for a map of other dimensions"},
      {errc::agent_task, "an agent with neither or both of \"goal\" and \"coins\""},
      {errc::map_empty, "a map with no rows or no columns"},
      {errc::map_ragged, "a map row of the wrong width"},
      {errc::map_height, "a map with another number of rows than its header declares"},
      {errc::map_too_large, "a map beyond the size limits"},
      {errc::map_header, "a MovingAI map header that is missing or malformed"},
      {errc::map_not_found, "a map or .scen file not found on the search path"},
      {errc::map_character, "an inline map row with a character outside the legend"},
      {errc::scen_syntax, "a malformed .scen line"},
      {errc::scen_off_map, "a .scen start or goal outside the map"},
      {errc::scen_blocked, "a .scen start or goal on a blocked cell"},
      {errc::verify_budget, "the joint state space exceeds the state budget or the memory"},
      {errc::cert_malformed, "a certificate that is not a well-formed pshield-certificate/1"},
      {errc::policy_malformed, "a policy file that is not a well-formed pshield-policy/1"},
      {errc::policy_mismatch, "a policy trained for another scenario or method"},
      {errc::floorplan_malformed, "a floor plan that is not a well-formed pshield-floorplan/1"},
      {errc::floorplan_geometry, "a floor plan whose geometry cannot be rasterised"},
      {errc::trace_malformed, "a trace that is not a well-formed pshield-trace/1 of the scenario"},
      {errc::render_output, "a picture that render cannot make as asked"},
      {errc::render_png, "a PNG that librsvg or cairo cannot make"},
      {errc::experiment_args, "pshield experiment arguments that cannot be run"},
      {errc::experiment_csv, "an experiment CSV that pshield experiment cannot read"},
  }};
  return kCatalogue;
}

}  // namespace pshield
