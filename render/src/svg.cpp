// The SVG drawing. User units are cells; every element that a test or the
// replay page looks up has a stable id or class (docs/render.md).
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <numbers>

#include "internal.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/motion.hpp"
#include "pshield/render/render.hpp"

namespace pshield::render {

namespace {

constexpr std::string_view kFloor = "#f0f0f0";
constexpr std::string_view kWall = "#3a3a3a";
constexpr std::string_view kGridLine = "#c4c4c4";
constexpr std::string_view kViolation = "#d00000";
// Pixels per cell from which thin grid lines are drawn.
constexpr int kGridLinesFromPx = 12;

// The heatmap's colour scale (light yellow to dark red), stops at equal steps.
constexpr std::array<std::array<double, 3>, 5> kHeatStops{{
    {255, 255, 204},
    {254, 217, 118},
    {253, 141, 60},
    {227, 26, 28},
    {128, 0, 38},
}};

std::string heat_colour(double t) {
  t = std::clamp(t, 0.0, 1.0) * static_cast<double>(kHeatStops.size() - 1);
  const auto k = std::min(static_cast<std::size_t>(t), kHeatStops.size() - 2);
  const double f = t - static_cast<double>(k);
  std::string out = "#";
  constexpr std::string_view hex = "0123456789abcdef";
  for (std::size_t c = 0; c < 3; ++c) {
    const double v = kHeatStops[k][c] * (1 - f) + kHeatStops[k + 1][c] * f;
    const int b = std::clamp(static_cast<int>(std::lround(v)), 0, 255);
    out += hex[static_cast<std::size_t>(b >> 4)];
    out += hex[static_cast<std::size_t>(b & 15)];
  }
  return out;
}

// Sizes in user units (cells). On small cells the glyphs grow past their
// cell and lines keep at least a pixel or so, so that a 256x256 map at 3 px per
// cell still shows its agents.
struct Style {
  double glyph = 1;  // scale of agents, goals, coins and labels
  double line = 1;   // scale of path widths
  explicit Style(int px) : glyph(std::max(1.0, 7.0 / px)), line(std::max(1.0, 12.0 / px)) {}
};

// The cell's centre in user units.
std::string centre(Coord c) {
  return num(static_cast<double>(c.x) + 0.5) + "," + num(static_cast<double>(c.y) + 0.5);
}

void draw_map(std::string& out, const Grid& g, int cell_px) {
  const std::string w = std::to_string(g.width());
  const std::string h = std::to_string(g.height());
  out += "<rect id=\"floor\" x=\"0\" y=\"0\" width=\"" + w + "\" height=\"" + h + "\" fill=\"" + std::string(kFloor) +
         "\" shape-rendering=\"crispEdges\"/>\n";
  // One subpath per maximal horizontal run of blocked cells.
  const std::vector<WallRun> runs = wall_runs(g);
  out += "<path id=\"walls\" data-runs=\"" + std::to_string(runs.size()) + "\" fill=\"" + std::string(kWall) +
         "\" shape-rendering=\"crispEdges\" d=\"";
  for (const WallRun& r : runs) {
    out += 'M';
    out += std::to_string(r.x);
    out += ' ';
    out += std::to_string(r.y);
    out += 'h';
    out += std::to_string(r.length);
    out += "v1h-";
    out += std::to_string(r.length);
    out += 'z';
  }
  out += "\"/>\n";
  if (cell_px >= kGridLinesFromPx) {
    out += "<path id=\"grid-lines\" fill=\"none\" stroke=\"" + std::string(kGridLine) + "\" stroke-width=\"" +
           num(1.0 / cell_px) + "\" d=\"";
    for (std::int64_t x = 1; x < g.width(); ++x) out += "M" + std::to_string(x) + " 0v" + h;
    for (std::int64_t y = 1; y < g.height(); ++y) out += "M0 " + std::to_string(y) + "h" + w;
    out += "\"/>\n";
  }
}

void draw_heatmap(std::string& out, const Grid& g, Heatmap kind, const CellCounts& counts) {
  out += "<g id=\"heatmap\" data-kind=\"";
  out += kind == Heatmap::visits ? "visits" : kind == Heatmap::interventions ? "interventions" : "winning";
  out += "\" data-max=\"" + std::to_string(counts.max) + "\" shape-rendering=\"crispEdges\" fill-opacity=\"0.85\">\n";
  const double denom = std::log1p(static_cast<double>(std::max<std::uint64_t>(counts.max, 1)));
  for (std::size_t c = 0; c < counts.count.size(); ++c) {
    const std::uint64_t n = counts.count[c];
    if (n == 0) continue;
    const Coord p = g.coord(static_cast<Cell>(c));
    // Log scale: a few busy cells do not wash out the rest.
    const double t = counts.max <= 1 ? 1.0 : std::log1p(static_cast<double>(n)) / denom;
    out += "<rect x=\"" + std::to_string(p.x) + "\" y=\"" + std::to_string(p.y) +
           "\" width=\"1\" height=\"1\" fill=\"" + heat_colour(t) + "\" data-count=\"" + std::to_string(n) + "\"/>\n";
  }
  out += "</g>\n";
}

void draw_tasks(std::string& out, const Scenario& sc, const Style& st) {
  const Grid& g = sc.grid();
  out += "<g id=\"goals\">\n";
  for (std::size_t i = 0; i < sc.agents().size(); ++i) {
    const auto* goal = std::get_if<GoalTask>(&sc.agents()[i].task);
    if (goal == nullptr) continue;
    const Coord p = g.coord(goal->goal);
    const std::string colour = agent_colour(i);
    out += "<rect class=\"goal\" id=\"goal-" + std::to_string(i) + "\" data-agent=\"" + std::to_string(i) + "\" x=\"" +
           num(static_cast<double>(p.x) + 0.5 - 0.35 * st.glyph) + "\" y=\"" +
           num(static_cast<double>(p.y) + 0.5 - 0.35 * st.glyph) + "\" width=\"" + num(0.7 * st.glyph) +
           "\" height=\"" + num(0.7 * st.glyph) + "\" fill=\"" + colour + "\" fill-opacity=\"0.45\" stroke=\"" +
           colour + "\" stroke-width=\"" + num(0.08 * st.glyph) + "\"><title>goal of " +
           xml_escape(sc.agents()[i].name) + "</title></rect>\n";
  }
  out += "</g>\n<g id=\"coins\">\n";
  for (std::size_t k = 0; k < sc.coins().size(); ++k) {
    const Coord p = g.coord(sc.coins()[k].cell);
    out += "<circle class=\"coin\" id=\"coin-" + std::to_string(k) + "\" cx=\"" + num(static_cast<double>(p.x) + 0.5) +
           "\" cy=\"" + num(static_cast<double>(p.y) + 0.5) + "\" r=\"" + num(0.3 * st.glyph) + "\" fill=\"" +
           palette_colour(sc.coins()[k].colour) + "\" stroke=\"#202020\" stroke-width=\"" + num(0.04 * st.glyph) +
           "\"><title>" + xml_escape(sc.coins()[k].colour) + " coin</title></circle>\n";
  }
  out += "</g>\n";
}

// One polyline per agent through the centres of the cells it stood on, in
// time order up to frame `last`; a step that stays repeats no point.
// Over a heatmap the paths are faint: the heatmap is the subject.
void draw_paths(std::string& out, const Trace& trace, const Style& st, bool faint, std::size_t last,
                const std::vector<std::uint8_t>& drawn) {
  out += "<g id=\"paths\" fill=\"none\" stroke-width=\"" + num(0.12 * st.line) +
         "\" stroke-linejoin=\"round\" stroke-linecap=\"round\" "
         "stroke-opacity=\"" +
         std::string(faint ? "0.25" : "0.75") + "\">\n";
  const std::size_t n = trace.agents.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (drawn[i] == 0) continue;
    out += "<polyline class=\"path\" id=\"path-" + std::to_string(i) + "\" data-agent=\"" + std::to_string(i) +
           "\" stroke=\"" + agent_colour(i) + "\" points=\"";
    for (std::size_t t = 0; t <= last && t < trace.frames.size(); ++t) {
      const Coord p = trace.frames[t].positions[i];
      if (t > 0 && p == trace.frames[t - 1].positions[i]) continue;
      if (t > 0) out += ' ';
      out += centre(p);
    }
    out += "\"/>\n";
  }
  out += "</g>\n";
}

// Each agent's start, a ring in its colour (under the agents).
void draw_starts(std::string& out, const Scenario& sc, const Style& st) {
  const Grid& g = sc.grid();
  out += "<g id=\"starts\" fill=\"none\">\n";
  for (std::size_t i = 0; i < sc.agents().size(); ++i) {
    const Coord p = g.coord(sc.agents()[i].start);
    out += "<circle class=\"start\" id=\"start-" + std::to_string(i) + "\" data-agent=\"" + std::to_string(i) +
           "\" cx=\"" + num(static_cast<double>(p.x) + 0.5) + "\" cy=\"" + num(static_cast<double>(p.y) + 0.5) +
           "\" r=\"" + num(0.36 * st.glyph) + "\" stroke=\"" + agent_colour(i) + "\" stroke-width=\"" +
           num(0.08 * st.glyph) + "\"><title>start of " + xml_escape(sc.agents()[i].name) + "</title></circle>\n";
  }
  out += "</g>\n";
}

// Under the agents: each agent's dashed path and, in the step that breaks
// the property, the moves the agents attempted.
void draw_counterexample(std::string& out, const Scenario& sc, const CertificateView& cert, const Style& st) {
  const std::size_t n = sc.agents().size();
  out += "<g id=\"counterexample\" data-steps=\"" + std::to_string(cert.frames.size()) + "\">\n";
  for (std::size_t i = 0; i < n; ++i) {
    out += "<polyline class=\"cex-path\" id=\"cex-path-" + std::to_string(i) + "\" data-agent=\"" + std::to_string(i) +
           "\" fill=\"none\" stroke=\"" + agent_colour(i) + "\" stroke-width=\"" + num(0.1 * st.line) +
           "\" stroke-dasharray=\"" + num(0.25 * st.line) + " " + num(0.15 * st.line) +
           "\" stroke-linejoin=\"round\" points=\"";
    for (std::size_t t = 0; t < cert.frames.size(); ++t) {
      if (t > 0) out += ' ';
      out += centre(cert.frames[t].positions[i]);
    }
    out += "\"/>\n";
  }
  if (cert.violation) {
    const auto step = static_cast<std::size_t>(cert.violation->step);
    if (step < cert.frames.size() && !cert.frames[step].actions.empty()) {
      const Frame& f = cert.frames[step];
      for (std::size_t i = 0; i < n; ++i) {
        if (f.actions[i] == Action::stay) continue;
        const Delta d = delta(f.actions[i]);
        const Coord from = f.positions[i];
        out += "<line class=\"attempt\" data-agent=\"" + std::to_string(i) + "\" x1=\"" +
               num(static_cast<double>(from.x) + 0.5) + "\" y1=\"" + num(static_cast<double>(from.y) + 0.5) +
               "\" x2=\"" + num(static_cast<double>(from.x) + 0.5 + 0.75 * d.dx) + "\" y2=\"" +
               num(static_cast<double>(from.y) + 0.5 + 0.75 * d.dy) + "\" stroke=\"" + std::string(kViolation) +
               "\" stroke-width=\"" + num(0.08 * st.line) + "\" marker-end=\"url(#arrow)\"/>\n";
      }
    }
  }
  out += "</g>\n";
}

// Over the agents: the step numbers (one label per agent and cell, listing
// the steps it stood there; even agents top left, odd ones bottom right) and
// the violation cell.
void draw_counterexample_marks(std::string& out, const Scenario& sc, const CertificateView& cert, const Style& st) {
  const std::size_t n = sc.agents().size();
  out += "<g id=\"counterexample-marks\" class=\"counterexample-part\">\n";
  for (std::size_t i = 0; i < n; ++i) {
    std::map<Coord, std::string> labels;
    for (std::size_t t = 0; t < cert.frames.size(); ++t) {
      std::string& l = labels[cert.frames[t].positions[i]];
      if (!l.empty()) l += ',';
      l += std::to_string(t);
    }
    const bool top_left = i % 2 == 0;
    for (const auto& [c, text] : labels) {
      out += "<text class=\"cex-step\" data-agent=\"" + std::to_string(i) + "\" x=\"" +
             num(static_cast<double>(c.x) + (top_left ? 0.06 : 0.94)) + "\" y=\"" +
             num(static_cast<double>(c.y) + (top_left ? 0.3 : 0.94)) + "\" text-anchor=\"" +
             (top_left ? "start" : "end") + "\" font-size=\"" + num(0.28 * st.glyph) +
             "\" font-family=\"sans-serif\" fill=\"" + agent_colour(i) + "\" stroke=\"#000000\" stroke-width=\"" +
             num(0.05 * st.glyph) + "\" paint-order=\"stroke\">" + text + "</text>\n";
    }
  }
  if (cert.violation && cert.violation->cell) {
    const auto& v = *cert.violation;
    const Coord c = *v.cell;
    const std::string x0 = num(static_cast<double>(c.x) + 0.25);
    const std::string y0 = num(static_cast<double>(c.y) + 0.25);
    const std::string x1 = num(static_cast<double>(c.x) + 0.75);
    const std::string y1 = num(static_cast<double>(c.y) + 0.75);
    out += "<g id=\"violation\" data-x=\"" + std::to_string(c.x) + "\" data-y=\"" + std::to_string(c.y) +
           "\" data-kind=\"" + xml_escape(v.kind) + "\" data-step=\"" + std::to_string(v.step) + "\" stroke=\"" +
           std::string(kViolation) + "\" fill=\"none\" stroke-width=\"" + num(0.1 * st.line) + "\"><title>" +
           xml_escape(v.message.empty() ? v.kind : v.message) + "</title><rect x=\"" +
           num(static_cast<double>(c.x) + 0.05) + "\" y=\"" + num(static_cast<double>(c.y) + 0.05) +
           "\" width=\"0.9\" height=\"0.9\"/><path d=\"M" + x0 + " " + y0 + "L" + x1 + " " + y1 + "M" + x1 + " " + y0 +
           "L" + x0 + " " + y1 + "\"/></g>\n";
  }
  out += "</g>\n";
}

// The direction agent i points at frame t: its last move up to t, else its
// first move after t, else east (gym-multigrid's heading 0); in degrees,
// clockwise from east (the y axis points down).
double heading_degrees(const std::vector<Frame>* frames, std::size_t t, std::size_t i) {
  if (frames == nullptr) return 0;
  auto move = [&](std::size_t s) {  // the move from frame s - 1 to frame s
    const Coord a = (*frames)[s - 1].positions[i];
    const Coord b = (*frames)[s].positions[i];
    return std::pair{b.x - a.x, b.y - a.y};
  };
  for (std::size_t s = std::min(t, frames->size() - 1); s >= 1; --s) {
    if (const auto [dx, dy] = move(s); dx != 0 || dy != 0) return std::atan2(dy, dx) * 180.0 / std::numbers::pi;
  }
  for (std::size_t s = t + 1; s < frames->size(); ++s) {
    if (const auto [dx, dy] = move(s); dx != 0 || dy != 0) return std::atan2(dy, dx) * 180.0 / std::numbers::pi;
  }
  return 0;
}

// The agents at `at`, each a triangle pointing along its heading; the
// agents not singled out faint, the names of `named` ones above them.
void draw_agents(std::string& out, const Scenario& sc, const std::vector<Coord>& at,
                 const std::vector<double>& headings, const std::vector<std::uint8_t>& faint,
                 const std::vector<std::uint8_t>& named, const Style& st) {
  // A triangle pointing right, about the centre.
  std::string points;
  for (const auto& [dx, dy] : std::array<std::pair<double, double>, 3>{{{-0.38, -0.35}, {0.42, 0}, {-0.38, 0.35}}}) {
    if (!points.empty()) points += ' ';
    points += num(0.5 + dx * st.glyph) + "," + num(0.5 + dy * st.glyph);
  }
  out += "<g id=\"agents\">\n";
  for (std::size_t i = 0; i < sc.agents().size(); ++i) {
    const Coord p = at[i];
    const std::string rotate = headings[i] == 0 ? "" : " rotate(" + num(headings[i]) + " 0.5 0.5)";
    out += "<g class=\"agent\" id=\"agent-" + std::to_string(i) + "\" data-agent=\"" + std::to_string(i) +
           "\" data-x=\"" + std::to_string(p.x) + "\" data-y=\"" + std::to_string(p.y) + "\" data-heading=\"" +
           num(headings[i]) + "\" transform=\"translate(" + std::to_string(p.x) + " " + std::to_string(p.y) + ")" +
           rotate + "\"" + (faint[i] != 0 ? " opacity=\"0.35\"" : "") + "><title>" + xml_escape(sc.agents()[i].name) +
           "</title><polygon class=\"agent-shape\" points=\"" + points + "\" fill=\"" + agent_colour(i) +
           "\" stroke=\"#000000\" stroke-width=\"" + num(0.05 * st.glyph) + "\" stroke-linejoin=\"round\"/></g>\n";
  }
  out += "</g>\n<g id=\"agent-labels\" font-family=\"sans-serif\" text-anchor=\"middle\">\n";
  for (std::size_t i = 0; i < sc.agents().size(); ++i) {
    if (named[i] == 0) continue;
    const Coord p = at[i];
    // Above the cell, outlined in white so that it reads over walls and paths.
    out += "<text class=\"agent-label\" data-agent=\"" + std::to_string(i) + "\" x=\"" +
           num(static_cast<double>(p.x) + 0.5) + "\" y=\"" + num(static_cast<double>(p.y) + 0.5 - 0.5 * st.glyph) +
           "\" font-size=\"" + num(0.42 * st.glyph) + "\" fill=\"#000000\" stroke=\"#ffffff\" stroke-width=\"" +
           num(0.12 * st.glyph) + "\" paint-order=\"stroke\">" + xml_escape(sc.agents()[i].name) + "</text>\n";
  }
  out += "</g>\n";
}

// A rough width in pixels of `text` at `font_px` (sans-serif averages about
// 0.6 em per character): enough to lay the legend out without overlaps.
double text_px(std::string_view text, double font_px) {
  return 0.6 * font_px * static_cast<double>(text.size());
}

}  // namespace

std::string num(double v) {
  // A thousandth of a cell is far below a pixel: round to it, then print the
  // shortest fixed form (1.5, 0.15, 12; no trailing zeros, no exponent).
  v = std::round(v * 1000.0) / 1000.0;
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<std::int64_t>(v));
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  return std::string(buf, r.ptr);
}

std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

int cell_pixels(const Grid& grid, const SvgOptions& options) {
  if (options.cell_px > 0) return options.cell_px;
  const std::int64_t side = std::max(grid.width(), grid.height());
  const auto px = static_cast<int>(std::lround(800.0 / static_cast<double>(side)));
  return std::clamp(px, 2, 48);
}

PixelSize pixel_size(const Grid& grid, const SvgOptions& options) {
  const int px = cell_pixels(grid, options);
  return {grid.width() * px, grid.height() * px};
}

std::vector<Coord> shown_positions(const RenderInput& in) {
  if (in.trace != nullptr && !in.trace->frames.empty()) return in.trace->frames.front().positions;
  if (in.certificate != nullptr && !in.certificate->frames.empty()) return in.certificate->frames.front().positions;
  std::vector<Coord> out;
  for (const auto& a : in.scenario->agents()) out.push_back(in.scenario->grid().coord(a.start));
  return out;
}

const std::vector<Frame>* step_frames(const RenderInput& in) {
  if (in.trace != nullptr && !in.trace->frames.empty()) return &in.trace->frames;
  if (in.certificate != nullptr && !in.certificate->frames.empty()) return &in.certificate->frames;
  return nullptr;
}

std::size_t step_count(const RenderInput& input) {
  const std::vector<Frame>* frames = step_frames(input);
  return frames != nullptr ? frames->size() : 1;
}

void check_step(const RenderInput& input, const SvgOptions& options, const std::string& file) {
  if (!options.step) return;
  const std::size_t n = step_count(input);
  if (*options.step >= n) {
    throw Error(errc::render_output, {file, {}, 0, 0},
                "--step " + std::to_string(*options.step) + " is beyond the " +
                    (step_frames(input) == nullptr ? std::string("scenario (no trace or counterexample: step 0 only)")
                                                   : "last step, " + std::to_string(n - 1)));
  }
}

namespace {

// Per agent: whose path is drawn, who is named, who is drawn faint.
struct Emphasis {
  std::vector<std::uint8_t> drawn;
  std::vector<std::uint8_t> named;
  std::vector<std::uint8_t> faint;
};
Emphasis emphasis(std::size_t n, const SvgOptions& options) {
  Emphasis e{std::vector<std::uint8_t>(n, 0), std::vector<std::uint8_t>(n, 0), std::vector<std::uint8_t>(n, 0)};
  if (!options.selected.empty()) {
    e.faint.assign(n, 1);
    for (const std::size_t i : options.selected) {
      if (i >= n) continue;
      e.drawn[i] = options.paths == SvgOptions::Paths::none ? 0 : 1;
      e.named[i] = 1;
      e.faint[i] = 0;
    }
    return e;
  }
  const bool paths =
      options.paths == SvgOptions::Paths::all || (options.paths == SvgOptions::Paths::automatic && n <= kPathsUpTo);
  e.drawn.assign(n, paths ? 1 : 0);
  e.named.assign(n, n <= kNamesUpTo ? 1 : 0);
  return e;
}

// The decorations' layout, in pixels: the map at (left, top), the legend
// below it.
constexpr double kAxisFont = 10;
constexpr double kLegendFont = 12;
constexpr double kLegendRow = 20;
constexpr std::int64_t kLeft = 30;
constexpr std::int64_t kTop = 18;
constexpr std::int64_t kRight = 12;
constexpr std::int64_t kMinWidth = 360;

struct LegendItem {
  enum class Symbol : std::uint8_t { agent, start, goal, path, coin, violation, text } symbol;
  std::string colour;
  std::string label;
};

std::vector<LegendItem> legend_items(const RenderInput& in, const SvgOptions& options, const Emphasis& e) {
  const Scenario& sc = *in.scenario;
  const std::size_t n = sc.agents().size();
  using S = LegendItem::Symbol;
  std::vector<LegendItem> items{{S::agent, "#9a9a9a", "agent, pointing along its last move"},
                                {S::start, "#6a6a6a", "start"},
                                {S::goal, "#9a9a9a", "goal"}};
  if (in.trace != nullptr && std::find(e.drawn.begin(), e.drawn.end(), 1) != e.drawn.end()) {
    items.push_back({S::path, "#6a6a6a", "path"});
  }
  if (!sc.coins().empty()) items.push_back({S::coin, "#d4a017", "coin"});
  if (in.certificate != nullptr && in.certificate->verdict == "violated") {
    items.push_back({S::violation, std::string(kViolation), "violation"});
  }
  // The agents by name: the singled-out ones, else the first few.
  std::vector<std::size_t> listed;
  if (!options.selected.empty()) {
    for (const std::size_t i : options.selected) {
      if (i < n) listed.push_back(i);
    }
  } else {
    for (std::size_t i = 0; i < std::min(n, kNamesUpTo); ++i) listed.push_back(i);
  }
  for (const std::size_t i : listed) {
    std::string name = sc.agents()[i].name;
    if (name.size() > 24) name = name.substr(0, 23) + "~";
    items.push_back({S::agent, agent_colour(i), name});
  }
  if (listed.size() < n) {
    items.push_back({S::text, "", "+" + std::to_string(n - listed.size()) + " more agents"});
  }
  return items;
}

double item_width(const LegendItem& item) {
  return (item.symbol == LegendItem::Symbol::text ? 0.0 : 18.0) + text_px(item.label, kLegendFont) + 14.0;
}

struct Layout {
  std::int64_t width = 0;
  std::int64_t height = 0;
  std::int64_t legend_top = 0;
  std::vector<std::pair<double, double>> at;  // each legend item's top-left
  double heat_top = -1;                       // the colour scale's row, or -1
};

Layout layout(const RenderInput& in, const SvgOptions& options, const std::vector<LegendItem>& items) {
  const PixelSize map = pixel_size(in.scenario->grid(), options);
  Layout l;
  l.width = std::max(kLeft + map.width + kRight, kMinWidth);
  l.legend_top = kTop + map.height + 10;
  const double right = static_cast<double>(l.width - kRight);
  double x = static_cast<double>(kLeft);
  double y = static_cast<double>(l.legend_top);
  for (const LegendItem& item : items) {
    const double w = item_width(item);
    if (x + w > right && x > static_cast<double>(kLeft)) {
      x = static_cast<double>(kLeft);
      y += kLegendRow;
    }
    l.at.emplace_back(x, y);
    x += w;
  }
  y += kLegendRow;
  if (in.heatmap != Heatmap::none && in.counts != nullptr) {
    l.heat_top = y;
    y += kLegendRow + 4;
  }
  l.height = static_cast<std::int64_t>(std::ceil(y)) + 4;
  return l;
}

// The cell coordinates every k cells, k the first of 1, 2, 5, 10, ... that
// leaves labels 22 px or more apart.
std::int64_t axis_step(int px) {
  for (const std::int64_t k : {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000}) {
    if (k * px >= 22) return k;
  }
  return 2000;
}

void draw_axes(std::string& out, const Grid& g, int px) {
  const std::int64_t k = axis_step(px);
  out += "<g id=\"axes\" font-family=\"sans-serif\" font-size=\"" + num(kAxisFont) + "\" fill=\"#555555\">\n";
  for (std::int64_t x = 0; x < g.width(); x += k) {
    out += "<text class=\"axis-x\" data-x=\"" + std::to_string(x) + "\" x=\"" +
           num(static_cast<double>(kLeft) + (static_cast<double>(x) + 0.5) * px) + "\" y=\"" +
           num(static_cast<double>(kTop) - 5) + "\" text-anchor=\"middle\">" + std::to_string(x) + "</text>\n";
  }
  for (std::int64_t y = 0; y < g.height(); y += k) {
    out += "<text class=\"axis-y\" data-y=\"" + std::to_string(y) + "\" x=\"" + num(static_cast<double>(kLeft) - 4) +
           "\" y=\"" + num(static_cast<double>(kTop) + (static_cast<double>(y) + 0.5) * px + kAxisFont * 0.35) +
           "\" text-anchor=\"end\">" + std::to_string(y) + "</text>\n";
  }
  out += "</g>\n";
}

void draw_legend(std::string& out, const RenderInput& in, const std::vector<LegendItem>& items, const Layout& l) {
  out += "<g id=\"legend\" font-family=\"sans-serif\" font-size=\"" + num(kLegendFont) + "\" fill=\"#202020\">\n";
  using S = LegendItem::Symbol;
  for (std::size_t k = 0; k < items.size(); ++k) {
    const LegendItem& item = items[k];
    const double x = l.at[k].first;
    const double y = l.at[k].second;
    const double cx = x + 7;
    const double cy = y + 8;
    out += "<g class=\"legend-item\">";
    switch (item.symbol) {
      case S::agent:
        out += "<polygon points=\"" + num(cx - 5) + "," + num(cy - 5) + " " + num(cx + 6) + "," + num(cy) + " " +
               num(cx - 5) + "," + num(cy + 5) + "\" fill=\"" + item.colour + "\" stroke=\"#000000\"/>";
        break;
      case S::start:
        out += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"5\" fill=\"none\" stroke=\"" + item.colour +
               "\" stroke-width=\"1.5\"/>";
        break;
      case S::goal:
        out += "<rect x=\"" + num(cx - 5) + "\" y=\"" + num(cy - 5) + "\" width=\"10\" height=\"10\" fill=\"" +
               item.colour + "\" fill-opacity=\"0.45\" stroke=\"" + item.colour + "\"/>";
        break;
      case S::path:
        out += "<line x1=\"" + num(cx - 7) + "\" y1=\"" + num(cy) + "\" x2=\"" + num(cx + 7) + "\" y2=\"" + num(cy) +
               "\" stroke=\"" + item.colour + "\" stroke-width=\"2.5\" stroke-linecap=\"round\"/>";
        break;
      case S::coin:
        out += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"5\" fill=\"" + item.colour +
               "\" stroke=\"#202020\"/>";
        break;
      case S::violation:
        out += "<path d=\"M" + num(cx - 5) + " " + num(cy - 5) + "L" + num(cx + 5) + " " + num(cy + 5) + "M" +
               num(cx + 5) + " " + num(cy - 5) + "L" + num(cx - 5) + " " + num(cy + 5) + "\" stroke=\"" + item.colour +
               "\" stroke-width=\"2\"/>";
        break;
      case S::text:
        break;
    }
    const double tx = item.symbol == S::text ? x : x + 18;
    out += "<text x=\"" + num(tx) + "\" y=\"" + num(cy + kLegendFont * 0.35) + "\">" + xml_escape(item.label) +
           "</text></g>\n";
  }
  if (l.heat_top >= 0) {
    const CellCounts& c = *in.counts;
    const double y = l.heat_top;
    const std::string kind = std::string(heatmap_name(in.heatmap)) + " per cell";
    const double bar_x = static_cast<double>(kLeft) + text_px(kind, kLegendFont) + 10;
    out += "<defs><linearGradient id=\"heat-scale\">";
    for (std::size_t k = 0; k < kHeatStops.size(); ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(kHeatStops.size() - 1);
      out += "<stop offset=\"" + num(t) + "\" stop-color=\"" + heat_colour(t) + "\"/>";
    }
    out +=
        "</linearGradient></defs>\n<g id=\"heat-legend\" data-max=\"" + std::to_string(c.max) + "\"><text x=\"" +
        num(static_cast<double>(kLeft)) + "\" y=\"" + num(y + 12) + "\">" + kind + "</text><text x=\"" + num(bar_x) +
        "\" y=\"" + num(y + 12) + "\">1</text><rect x=\"" + num(bar_x + 12) + "\" y=\"" + num(y + 2) +
        "\" width=\"140\" height=\"12\" fill=\"url(#heat-scale)\" stroke=\"#808080\" stroke-width=\"0.5\"/><text x=\"" +
        num(bar_x + 158) + "\" y=\"" + num(y + 12) + "\">" + std::to_string(std::max<std::uint64_t>(c.max, 1)) +
        " (log scale)</text></g>\n";
  }
  out += "</g>\n";
}

}  // namespace

std::string svg_element(const RenderInput& in, const SvgOptions& options, std::int64_t x, std::int64_t y) {
  const Scenario& sc = *in.scenario;
  const Grid& g = sc.grid();
  const int px = cell_pixels(g, options);
  const PixelSize size = pixel_size(g, options);
  const Style st(px);
  const std::size_t n = sc.agents().size();
  const std::vector<Frame>* frames = step_frames(in);
  const std::size_t step = options.step.value_or(0);
  const Emphasis e = emphasis(n, options);
  std::string out;
  out.reserve(4096 + g.cell_count() / 2 + n * 400 + (in.trace != nullptr ? in.trace->frames.size() * n * 10 : 0));
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"map\"";
  if (x != 0 || y != 0) out += " x=\"" + std::to_string(x) + "\" y=\"" + std::to_string(y) + "\"";
  out += " width=\"" + std::to_string(size.width) + "\" height=\"" + std::to_string(size.height) + "\" viewBox=\"0 0 " +
         std::to_string(g.width()) + " " + std::to_string(g.height()) + "\" data-width=\"" + std::to_string(g.width()) +
         "\" data-height=\"" + std::to_string(g.height()) + "\" data-cell-px=\"" + std::to_string(px) + "\"";
  if (options.step) out += " data-step=\"" + std::to_string(step) + "\"";
  out += " style=\"--mark:" + num(0.16 * st.glyph) + "\">\n";
  out += "<title>" + xml_escape(sc.name()) + "</title>\n";
  out +=
      "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"5\" refY=\"5\" markerWidth=\"3\" "
      "markerHeight=\"3\" orient=\"auto\"><path d=\"M0 0L10 5L0 10z\" fill=\"" +
      std::string(kViolation) + "\"/></marker></defs>\n";
  draw_map(out, g, px);
  const bool heat = in.heatmap != Heatmap::none && in.counts != nullptr;
  if (heat) draw_heatmap(out, g, in.heatmap, *in.counts);
  draw_tasks(out, sc, st);
  draw_starts(out, sc, st);
  if (in.trace != nullptr) {
    draw_paths(out, *in.trace, st, heat, options.step ? step : in.trace->frames.size(), e.drawn);
  }
  const bool violated = in.certificate != nullptr && in.certificate->verdict == "violated";
  if (violated) draw_counterexample(out, sc, *in.certificate, st);
  const std::vector<Coord> at = options.step && frames != nullptr ? (*frames)[step].positions : shown_positions(in);
  std::vector<double> headings(n, 0);
  for (std::size_t i = 0; i < n; ++i) headings[i] = heading_degrees(frames, step, i);
  // Names only in pictures: the replay page moves the agents, not labels.
  draw_agents(out, sc, at, headings, e.faint, options.decorations ? e.named : std::vector<std::uint8_t>(n, 0), st);
  if (violated) draw_counterexample_marks(out, sc, *in.certificate, st);
  out += "</svg>\n";
  return out;
}

PixelSize picture_size(const RenderInput& input, const SvgOptions& options) {
  if (!options.decorations) return pixel_size(input.scenario->grid(), options);
  const Emphasis e = emphasis(input.scenario->agents().size(), options);
  const Layout l = layout(input, options, legend_items(input, options, e));
  return {l.width, l.height};
}

std::string render_svg(const RenderInput& input, const SvgOptions& options) {
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  if (!options.decorations) return out + svg_element(input, options);
  const Emphasis e = emphasis(input.scenario->agents().size(), options);
  const std::vector<LegendItem> items = legend_items(input, options, e);
  const Layout l = layout(input, options, items);
  const std::string w = std::to_string(l.width);
  const std::string h = std::to_string(l.height);
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"picture\" width=\"" + w + "\" height=\"" + h +
         "\" viewBox=\"0 0 " + w + " " + h + "\">\n<rect id=\"background\" width=\"" + w + "\" height=\"" + h +
         "\" fill=\"#ffffff\"/>\n";
  draw_axes(out, input.scenario->grid(), cell_pixels(input.scenario->grid(), options));
  out += svg_element(input, options, kLeft, kTop);
  draw_legend(out, input, items, l);
  out += "</svg>\n";
  return out;
}

std::string render_png(const RenderInput& input, const SvgOptions& options) {
  return rasterise_png(render_svg(input, options), picture_size(input, options));
}

}  // namespace pshield::render
