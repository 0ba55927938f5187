// The SVG drawing. User units are cells; every element that a test or the
// replay page looks up has a stable id or class (docs/render.md).
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>

#include "internal.hpp"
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
  out += kind == Heatmap::visits ? "visits" : "winning";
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
// time order; a step that stays repeats no point.
// Over a heatmap the paths are faint: the heatmap is the subject.
void draw_paths(std::string& out, const Trace& trace, const Style& st, bool faint) {
  out += "<g id=\"paths\" fill=\"none\" stroke-width=\"" + num(0.12 * st.line) +
         "\" stroke-linejoin=\"round\" stroke-linecap=\"round\" "
         "stroke-opacity=\"" +
         std::string(faint ? "0.25" : "0.75") + "\">\n";
  const std::size_t n = trace.agents.size();
  for (std::size_t i = 0; i < n; ++i) {
    out += "<polyline class=\"path\" id=\"path-" + std::to_string(i) + "\" data-agent=\"" + std::to_string(i) +
           "\" stroke=\"" + agent_colour(i) + "\" points=\"";
    for (std::size_t t = 0; t < trace.frames.size(); ++t) {
      const Coord p = trace.frames[t].positions[i];
      if (t > 0 && p == trace.frames[t - 1].positions[i]) continue;
      if (t > 0) out += ' ';
      out += centre(p);
    }
    out += "\"/>\n";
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

void draw_agents(std::string& out, const Scenario& sc, const std::vector<Coord>& at, const Style& st) {
  // A triangle pointing right (gym-multigrid's heading 0), about the centre.
  std::string points;
  for (const auto& [dx, dy] : std::array<std::pair<double, double>, 3>{{{-0.38, -0.35}, {0.42, 0}, {-0.38, 0.35}}}) {
    if (!points.empty()) points += ' ';
    points += num(0.5 + dx * st.glyph) + "," + num(0.5 + dy * st.glyph);
  }
  out += "<g id=\"agents\">\n";
  for (std::size_t i = 0; i < sc.agents().size(); ++i) {
    const Coord p = at[i];
    out += "<g class=\"agent\" id=\"agent-" + std::to_string(i) + "\" data-agent=\"" + std::to_string(i) +
           "\" data-x=\"" + std::to_string(p.x) + "\" data-y=\"" + std::to_string(p.y) + "\" transform=\"translate(" +
           std::to_string(p.x) + " " + std::to_string(p.y) + ")\"><title>" + xml_escape(sc.agents()[i].name) +
           "</title><polygon class=\"agent-shape\" points=\"" + points + "\" fill=\"" + agent_colour(i) +
           "\" stroke=\"#000000\" stroke-width=\"" + num(0.05 * st.glyph) + "\" stroke-linejoin=\"round\"/></g>\n";
  }
  out += "</g>\n";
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

std::string svg_element(const RenderInput& in, const SvgOptions& options) {
  const Scenario& sc = *in.scenario;
  const Grid& g = sc.grid();
  const int px = cell_pixels(g, options);
  const PixelSize size = pixel_size(g, options);
  const Style st(px);
  std::string out;
  out.reserve(4096 + g.cell_count() / 2 + sc.agents().size() * 400 +
              (in.trace != nullptr ? in.trace->frames.size() * sc.agents().size() * 10 : 0));
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"map\" width=\"" + std::to_string(size.width) + "\" height=\"" +
         std::to_string(size.height) + "\" viewBox=\"0 0 " + std::to_string(g.width()) + " " +
         std::to_string(g.height()) + "\" data-width=\"" + std::to_string(g.width()) + "\" data-height=\"" +
         std::to_string(g.height()) + "\" data-cell-px=\"" + std::to_string(px) +
         "\" style=\"--mark:" + num(0.16 * st.glyph) + "\">\n";
  out += "<title>" + xml_escape(sc.name()) + "</title>\n";
  out +=
      "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"5\" refY=\"5\" markerWidth=\"3\" "
      "markerHeight=\"3\" orient=\"auto\"><path d=\"M0 0L10 5L0 10z\" fill=\"" +
      std::string(kViolation) + "\"/></marker></defs>\n";
  draw_map(out, g, px);
  const bool heat = in.heatmap != Heatmap::none && in.counts != nullptr;
  if (heat) draw_heatmap(out, g, in.heatmap, *in.counts);
  draw_tasks(out, sc, st);
  if (in.trace != nullptr) draw_paths(out, *in.trace, st, heat);
  const bool violated = in.certificate != nullptr && in.certificate->verdict == "violated";
  if (violated) draw_counterexample(out, sc, *in.certificate, st);
  draw_agents(out, sc, shown_positions(in), st);
  if (violated) draw_counterexample_marks(out, sc, *in.certificate, st);
  out += "</svg>\n";
  return out;
}

std::string render_svg(const RenderInput& input, const SvgOptions& options) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + svg_element(input, options);
}

std::string render_png(const RenderInput& input, const SvgOptions& options) {
  return rasterise_png(render_svg(input, options), pixel_size(input.scenario->grid(), options));
}

}  // namespace pshield::render
