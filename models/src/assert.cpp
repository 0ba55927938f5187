#include "pshield/models/assert.hpp"

namespace pshield {
namespace {

// The source file's name from the library's folder on ("synth/src/reach.cpp"),
// not the build machine's absolute path: the last library folder in the path.
std::string_view short_name(std::string_view file) {
  std::size_t best = std::string_view::npos;
  for (const std::string_view part :
       {"/models/", "/synth/", "/verify/", "/runtime/", "/render/", "/floorplan/", "/cli/", "/python/", "/tests/"}) {
    const auto at = file.rfind(part);
    if (at != std::string_view::npos && (best == std::string_view::npos || at > best)) best = at;
  }
  if (best != std::string_view::npos) return file.substr(best + 1);
  const auto slash = file.rfind('/');
  return slash == std::string_view::npos ? file : file.substr(slash + 1);
}

std::string describe(std::string_view condition, std::string_view file, int line, std::string_view message) {
  std::string out = "assertion failed at ";
  out += short_name(file);
  out += ':' + std::to_string(line) + ": ";
  out += message;
  out += " (";
  out += condition;
  out += ')';
  return out;
}

}  // namespace

InternalError::InternalError(std::string_view condition, std::string_view file, int line, std::string_view message)
    : std::logic_error(describe(condition, file, line, message)) {}

void assertion_failed(const char* condition, const char* file, int line, std::string_view message) {
  throw InternalError(condition, file, line, message);
}

}  // namespace pshield
