#include "pshield/models/map_search.hpp"

#include <cstdlib>
#include <string_view>

#include "pshield/models/error.hpp"

namespace pshield {

namespace {
// A map named in a scenario that exists but is a directory, FIFO or device:
// refused like any input that is not a regular file.
[[noreturn]] void not_regular(const std::filesystem::path& found, const std::string& file, const std::string& pointer) {
  throw Error(errc::io_not_regular, {file, pointer, 0, 0}, "\"" + found.string() + "\" is not a regular file");
}
}  // namespace

MapSearchPath MapSearchPath::from_environment() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("PSHIELD_MAP_PATH")) {
    std::string_view rest(env);
    while (!rest.empty()) {
      const auto colon = rest.find(':');
      const auto part = rest.substr(0, colon);
      if (!part.empty()) dirs.emplace_back(std::string(part));
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  return MapSearchPath(std::move(dirs));
}

std::filesystem::path MapSearchPath::resolve(const std::string& name, const std::filesystem::path& base_dir,
                                             const std::string& file, const std::string& pointer) const {
  const std::filesystem::path p(name);
  std::error_code ec;
  if (p.is_absolute()) {
    if (std::filesystem::is_regular_file(p, ec)) return p;
    if (std::filesystem::exists(p, ec)) not_regular(p, file, pointer);
    throw Error(errc::map_not_found, {file, pointer, 0, 0}, "\"" + name + "\" does not exist");
  }
  std::vector<std::filesystem::path> tried;
  tried.push_back(base_dir / p);
  for (const auto& d : dirs_) tried.push_back(d / p);
  for (const auto& candidate : tried) {
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
  }
  for (const auto& candidate : tried) {
    if (std::filesystem::exists(candidate, ec)) not_regular(candidate, file, pointer);
  }
  std::string where;
  for (const auto& t : tried) where += (where.empty() ? "" : ", ") + t.string();
  throw Error(errc::map_not_found, {file, pointer, 0, 0},
              "\"" + name + "\" not found (tried " + where +
                  (dirs_.empty() ? "; set PSHIELD_MAP_PATH to the folder that holds it)" : ")"));
}

}  // namespace pshield
