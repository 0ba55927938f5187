#pragma once
// The pshield-scenario/1 JSON format (docs/formats/scenario.md): loading with
// precise errors (unknown fields, wrong types, JSON pointers), saving, and
// the canonical text that certificates hash.

#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

#include "pshield/models/input_file.hpp"
#include "pshield/models/map_search.hpp"
#include "pshield/models/scenario.hpp"

namespace pshield {

inline constexpr std::string_view kScenarioFormat = "pshield-scenario/1";

// Loads and validates a scenario file. Map and .scen files it names are
// looked up in its folder, then in `search`.
[[nodiscard]] Scenario load_scenario(const std::filesystem::path& file,
                                     const MapSearchPath& search = MapSearchPath::from_environment());

// The same from text; `file` names the input in errors and `base_dir` is
// where relative map and .scen names are looked up first.
[[nodiscard]] Scenario parse_scenario(std::string_view text, const std::string& file,
                                      const std::filesystem::path& base_dir, const MapSearchPath& search = {});

// A fleet on a MovingAI map without a scenario file, as `pshield run --map`
// and `pshield experiment fleet` build it: the first `count` agents of a
// .scen, or (scen empty) `count` random ones drawn with `seed` as
// `pshield scen-gen` draws them; agents a0, a1, .. with goals, the default
// rewards and shield, on_done stay.
struct FleetSpec {
  std::filesystem::path map;   // a .map file
  std::filesystem::path scen;  // a .scen file; empty: random agents
  std::size_t count = 0;
  std::uint64_t seed = 1;
  int sensing_range = 2;
  int max_steps = 2000;
  std::string name;  // empty: "<map stem>-<count>"
};
// Throws the loader's errors, naming the map and .scen files; a .scen with
// fewer than `count` agents is pshield.scenario.E021 naming the .scen.
[[nodiscard]] Scenario fleet_scenario(const FleetSpec& spec);

enum class MapStyle {
  as_loaded,    // a map read from a file is saved as {"file": ...}, inline maps as rows
  inline_rows,  // always {"rows": [...]}
};

// The scenario as pshield-scenario/1 JSON, every field explicit (defaults
// included), agents always listed.
[[nodiscard]] nlohmann::ordered_json scenario_to_json(const Scenario& scenario, MapStyle style = MapStyle::as_loaded);

// Pretty-printed JSON text with a final newline.
[[nodiscard]] std::string save_scenario_text(const Scenario& scenario, MapStyle style = MapStyle::as_loaded);

// Floor plans (`"map": {"floorplan": "plan.json"}`) are rasterised by the
// floorplan library, which registers itself here; without it such a map is
// an error (pshield.scenario.E020). The loader gets the resolved path.
using FloorplanLoader = std::function<Grid(const std::filesystem::path&)>;
void set_floorplan_loader(FloorplanLoader loader);

// The canonical form: inline rows, every field explicit, keys sorted, no
// whitespace. Equal scenarios have equal canonical texts.
[[nodiscard]] std::string canonical_scenario_text(const Scenario& scenario);

// Parses JSON text, turning syntax errors and duplicate keys into
// pshield.json.E001 / E002 with line and column. Shared by every JSON reader.
[[nodiscard]] nlohmann::json parse_json_text(std::string_view text, const std::string& file);

// A JSON value from a file as a message may show it: its text, cut to 40
// bytes (brief_text).
[[nodiscard]] std::string brief_json(const nlohmann::json& j);

}  // namespace pshield
