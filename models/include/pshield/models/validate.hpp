#pragma once
// Validation of any file pshield reads, by its kind: a scenario (.json), a
// MovingAI map (.map) or a MovingAI .scen (checked against the map it names).

#include <filesystem>
#include <string>

#include "pshield/models/map_search.hpp"

namespace pshield {

struct FileSummary {
  std::string kind;  // "scenario", "map" or "scen"
  std::string text;  // one line for humans
};

// Throws pshield::Error describing the first problem.
[[nodiscard]] FileSummary validate_file(const std::filesystem::path& file, const MapSearchPath& search);

}  // namespace pshield
