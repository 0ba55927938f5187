#include "pshield/models/error.hpp"

#include <array>
#include <cstdint>

namespace pshield {

std::string SourceLocation::to_string() const {
  std::string out = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    out += ':' + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  // A pointer spells the file's own keys: shown in full up to a bound.
  if (!pointer.empty()) out += ": " + brief_text(pointer, 200);
  return out;
}

std::string brief_text(std::string_view text, std::size_t max) {
  if (text.size() <= max) return std::string(text);
  return std::string(text.substr(0, max < 3 ? 0 : max - 3)) + "...";
}

namespace {

// The length of the valid UTF-8 sequence at text[i] that is not a control
// character, or 0.
std::size_t printable_utf8(std::string_view text, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = b(i);
  if (c >= 0x20 && c < 0x7f) return 1;
  std::size_t len = 0;
  std::uint32_t cp = 0;
  if (c >= 0xc2 && c <= 0xdf) {
    len = 2, cp = c & 0x1fU;
  } else if (c >= 0xe0 && c <= 0xef) {
    len = 3, cp = c & 0x0fU;
  } else if (c >= 0xf0 && c <= 0xf4) {
    len = 4, cp = c & 0x07U;
  } else {
    return 0;
  }
  if (i + len > text.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((b(i + k) & 0xc0U) != 0x80) return 0;
    cp = (cp << 6) | (b(i + k) & 0x3fU);
  }
  // Overlong forms, surrogates, beyond U+10FFFF, and the C1 controls.
  if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10ffff)) || (cp >= 0xd800 && cp <= 0xdfff) ||
      (cp >= 0x80 && cp <= 0x9f)) {
    return 0;
  }
  return len;
}

std::string compose(std::string_view id, const SourceLocation& where, std::string_view message) {
  std::string out(id);
  out += ": ";
  out += where.to_string();
  out += ": ";
  out += message;
  return escape_control(out);
}

}  // namespace

bool has_control(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t len = printable_utf8(text, i);
    if (len == 0) return true;
    i += len;
  }
  return false;
}

std::string escape_control(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    if (const std::size_t len = printable_utf8(text, i); len > 0) {
      out.append(text.substr(i, len));
      i += len;
      continue;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == 0xc2 && i + 1 < text.size() && (static_cast<unsigned char>(text[i + 1]) & 0xe0U) == 0x80) {
      // A C1 control in UTF-8 (U+0080..U+009F), e.g. U+009B, the one-byte CSI.
      const auto d = static_cast<unsigned char>(text[i + 1]);
      out += "\\u00";
      out += kHex[d >> 4];
      out += kHex[d & 15U];
      i += 2;
      continue;
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15U];
    }
    ++i;
  }
  return out;
}

Error::Error(std::string_view id, SourceLocation where, std::string_view message)
    : std::runtime_error(compose(id, where, message)), id_(id), where_(std::move(where)), message_(message) {}

Error Error::relocated(SourceLocation where) const {
  return Error(id_, std::move(where), message_);
}

std::span<const ErrorInfo> error_catalogue() {
  static constexpr std::array<ErrorInfo, 53> kCatalogue{{
      {errc::io_read, "a file cannot be opened or read"},
      {errc::io_not_regular, "an input path that is not a regular file"},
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
      {errc::name_control, "a name with a control character"},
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
      {errc::render_gif, "an animated GIF that giflib cannot write"},
      {errc::experiment_args, "pshield experiment arguments that cannot be run"},
      {errc::experiment_csv, "an experiment CSV that pshield experiment cannot read"},
      {errc::cli_unknown_command, "a subcommand pshield does not have (a typo?)"},
      {errc::internal, "an internal error (a bug in pshield)"},
      {errc::out_of_memory, "pshield ran out of memory outside a verification"},
  }};
  return kCatalogue;
}

}  // namespace pshield
