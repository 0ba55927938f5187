#pragma once
// Where map and .scen files named by a scenario are looked for: first the
// scenario's own folder, then each folder of PSHIELD_MAP_PATH (separated by
// ':'), in order. Absolute names are used as they are.

#include <filesystem>
#include <string>
#include <vector>

namespace pshield {

class MapSearchPath {
 public:
  MapSearchPath() = default;
  explicit MapSearchPath(std::vector<std::filesystem::path> dirs) : dirs_(std::move(dirs)) {}

  // The folders of the PSHIELD_MAP_PATH environment variable.
  [[nodiscard]] static MapSearchPath from_environment();

  // On a temporary, the folders are moved out, so that
  // `for (auto& d : MapSearchPath::from_environment().dirs())` cannot dangle.
  [[nodiscard]] const std::vector<std::filesystem::path>& dirs() const& noexcept { return dirs_; }
  [[nodiscard]] std::vector<std::filesystem::path> dirs() && noexcept { return std::move(dirs_); }

  // Resolves `name` (as written in `file`, at JSON pointer `pointer`) against
  // `base_dir` and then the search folders. Throws pshield.map.E006 naming
  // every place tried.
  [[nodiscard]] std::filesystem::path resolve(const std::string& name, const std::filesystem::path& base_dir,
                                              const std::string& file, const std::string& pointer) const;

 private:
  std::vector<std::filesystem::path> dirs_;
};

}  // namespace pshield
