#pragma once
// Pictures of a scenario (docs/render.md): the map, agents, goals and coins,
// optionally an episode trace (pshield-trace/1) with each agent's path, a
// violated certificate's counterexample step by step, and a heatmap. Three
// outputs share one drawing: SVG, PNG (the SVG rasterised by librsvg) and a
// self-contained HTML replay page. Independent of runtime/: traces and
// certificates are read as JSON.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pshield/models/grid.hpp"
#include "pshield/models/motion.hpp"
#include "pshield/models/scenario.hpp"

namespace pshield::render {

// One event of a trace step or counterexample step, as written there.
struct Event {
  std::string kind;   // goal, coin, obstacle, wrong_coin, collision, vanished, shield_intervention, protocol_activation
  std::string agent;  // the agent's name
  std::optional<Coord> cell;
};

// One time step t: where the agents stand before the step and, except for
// the last step of a counterexample, what they proposed and did.
struct Frame {
  std::vector<Coord> positions;   // per agent
  std::vector<Action> proposals;  // per agent, or empty
  std::vector<Action> actions;    // per agent (shielded), or empty
  std::vector<Event> events;
  std::vector<std::uint8_t> on_grid;        // per agent, 0 once vanished; empty: all on the grid
  std::vector<std::uint8_t> coins_present;  // per coin, 0 once collected; empty: all present
};

// A pshield-trace/1 episode. frames holds steps[t] for every t and then one
// frame for final_positions (no proposals), so frames[t] is the state at t.
struct Trace {
  std::string controller;
  std::uint64_t seed = 0;
  std::vector<std::string> agents;
  std::vector<Frame> frames;
};

// What a pshield-certificate/1 says; counterexample frames only when violated.
struct CertificateView {
  std::string verdict;  // certified, violated, inconclusive
  std::string method;
  std::vector<Frame> frames;  // the counterexample's steps
  struct ViolationMark {
    std::string kind;
    std::int64_t step = 0;
    std::optional<Coord> cell;
    std::string message;
  };
  std::optional<ViolationMark> violation;
};

// Read and check a trace or certificate against the scenario it is drawn on:
// format, agent count, every position on the map. Bad input throws
// pshield::Error: pshield.trace.E001 / pshield.cert.E001 with the file and a
// JSON pointer, pshield.json.E001 for a syntax error, pshield.io.E001 when
// the file cannot be read.
[[nodiscard]] Trace parse_trace(const nlohmann::json& j, const std::string& file, const Scenario& scenario);
[[nodiscard]] Trace load_trace(const std::filesystem::path& file, const Scenario& scenario);
[[nodiscard]] CertificateView parse_certificate(const nlohmann::json& j, const std::string& file,
                                                const Scenario& scenario);
[[nodiscard]] CertificateView load_certificate(const std::filesystem::path& file, const Scenario& scenario);

enum class Heatmap : std::uint8_t { none, visits, interventions, winning };
// What a heatmap counts per cell, for people ("visits", ...).
[[nodiscard]] std::string_view heatmap_name(Heatmap kind);

// A heatmap value per cell (row-major, cell index y * width + x).
struct CellCounts {
  std::vector<std::uint64_t> count;
  std::uint64_t max = 0;
};

// Visits: per cell, how many (agent, time step) pairs of the trace stand on
// it (every frame, the final positions included).
[[nodiscard]] CellCounts visit_counts(const Grid& grid, const Trace& trace);
// Interventions: per cell, how many of the trace's shield_intervention
// events happened there (the cell the shield held the agent on).
[[nodiscard]] CellCounts intervention_counts(const Grid& grid, const Trace& trace);
// Winning: per cell, how many joint states of the winning-region graph
// (synth/winning.hpp, W_0 the scenario's start) have an on-grid agent on it.
// Throws pshield.verify.E001 beyond max_states.
[[nodiscard]] CellCounts winning_counts(const Scenario& scenario, std::size_t max_states);

// A maximal horizontal run of blocked cells: row y, columns x .. x + length - 1.
struct WallRun {
  std::int64_t y = 0;
  std::int64_t x = 0;
  std::int64_t length = 0;
  friend bool operator==(const WallRun&, const WallRun&) = default;
};
// Every maximal run, row by row, left to right.
[[nodiscard]] std::vector<WallRun> wall_runs(const Grid& grid);

// Agent i's colour as #rrggbb: the gym-multigrid palette (red, green, blue,
// purple, yellow, grey), then hues spread by the golden angle.
[[nodiscard]] std::string agent_colour(std::size_t i);
// A coin colour name of the palette as #rrggbb.
[[nodiscard]] std::string palette_colour(std::string_view name);

struct RenderInput {
  const Scenario* scenario = nullptr;
  const Trace* trace = nullptr;
  const CertificateView* certificate = nullptr;
  Heatmap heatmap = Heatmap::none;
  const CellCounts* counts = nullptr;  // the heatmap's values, required unless heatmap is none
};

// Agents' paths are drawn for fleets up to this size unless asked for.
inline constexpr std::size_t kPathsUpTo = 50;
// Agents' names are written beside them for fleets up to this size (and
// for the selected agents).
inline constexpr std::size_t kNamesUpTo = 12;

struct SvgOptions {
  // Pixels per cell; 0 picks one so that the longer side is about 800 px
  // (between 2 and 48 px per cell).
  int cell_px = 0;
  // The step of the trace (or, without one, of the counterexample) to draw:
  // the agents where they stand at that step, each pointing along its last
  // move, and the paths up to it. nullopt: step 0 and the whole paths.
  // \pre step < the number of frames (check_step).
  std::optional<std::size_t> step;
  // Which paths: automatic draws them for fleets up to kPathsUpTo agents.
  enum class Paths : std::uint8_t { automatic, all, none } paths = Paths::automatic;
  // Agents (indices) to single out: only their paths are drawn and their
  // names written, the others drawn faint. Empty: every agent alike.
  std::vector<std::size_t> selected;
  // Around the map: the cell coordinates on the axes and a legend (agents,
  // markers, the heatmap's colour scale). Off: the map alone, as the replay
  // page embeds it.
  bool decorations = false;
};

// The number of steps `step` may index (the trace's frames, else the
// counterexample's, else 1: the start), and a check of options.step
// against it: pshield.render.E001 naming `file` when it is out of range.
[[nodiscard]] std::size_t step_count(const RenderInput& input);
void check_step(const RenderInput& input, const SvgOptions& options, const std::string& file);

// The picture's size in pixels for these options.
struct PixelSize {
  std::int64_t width = 0;
  std::int64_t height = 0;
};
[[nodiscard]] int cell_pixels(const Grid& grid, const SvgOptions& options);
// The map's size in pixels.
[[nodiscard]] PixelSize pixel_size(const Grid& grid, const SvgOptions& options);
// The whole picture's: the map's, with the axes and legend when
// options.decorations.
[[nodiscard]] PixelSize picture_size(const RenderInput& input, const SvgOptions& options);

// A standalone SVG document. User units are cells: cell (x, y) covers
// [x, x + 1] x [y, y + 1]; width and height are in pixels.
[[nodiscard]] std::string render_svg(const RenderInput& input, const SvgOptions& options = {});

// Rasterises an SVG document to PNG bytes of the given pixel size (librsvg).
// Throws pshield.render.E002 when librsvg rejects the document.
[[nodiscard]] std::string rasterise_png(std::string_view svg, PixelSize size);

// render_svg, then rasterise_png at the same pixel size.
[[nodiscard]] std::string render_png(const RenderInput& input, const SvgOptions& options = {});

// The self-contained replay page (no network): the map as SVG, playback
// controls, the agents' proposals and actions per step, interventions and
// protocol activations highlighted. The DOM contract is in docs/render.md.
[[nodiscard]] std::string render_html(const RenderInput& input, const SvgOptions& options = {});

struct GifOptions {
  int fps = 4;                   // frames (steps) per second, 1 to 50
  std::size_t max_frames = 300;  // more steps than this: evenly spaced ones, the last always
};

// The steps an animation shows: every step when there are at most
// max_frames, else max_frames evenly spaced ones, first and last included.
[[nodiscard]] std::vector<std::size_t> animation_steps(std::size_t steps, std::size_t max_frames);

// An animated GIF (giflib, looping): one frame per step of the trace (or the
// counterexample), each the picture render_svg draws with SvgOptions::step
// at that step, rasterised by librsvg and reduced to 256 colours per frame.
// \pre step_count(input) > 0 and a trace or certificate is given. Throws
// pshield.render.E002 (librsvg, cairo) and pshield.render.E003 (giflib).
[[nodiscard]] std::string render_gif(const RenderInput& input, const SvgOptions& options, const GifOptions& gif);

// The picture as 8-bit RGB, row-major, over white (librsvg and cairo).
struct Rgb {
  PixelSize size;
  std::vector<std::uint8_t> r, g, b;
};
[[nodiscard]] Rgb rasterise_rgb(std::string_view svg, PixelSize size);

enum class OutputFormat : std::uint8_t { svg, png, html, gif };
// From the file name's extension (case-insensitive); nullopt when unknown.
[[nodiscard]] std::optional<OutputFormat> output_format_for(const std::filesystem::path& file);

}  // namespace pshield::render
