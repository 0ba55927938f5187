// Reading traces and certificates for drawing, heatmap counts, wall runs,
// colours and output formats.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "pshield/models/error.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/models/world.hpp"
#include "pshield/render/render.hpp"
#include "pshield/synth/shield.hpp"
#include "pshield/synth/winning.hpp"

namespace pshield::render {

namespace {

using json = nlohmann::json;

// Checks JSON values of one file, throwing `id` with the file and pointer.
class Reader {
 public:
  Reader(std::string_view id, std::string file, const Scenario& scenario)
      : id_(id), file_(std::move(file)), scenario_(scenario) {}

  [[noreturn]] void fail(const std::string& pointer, const std::string& message) const {
    throw Error(id_, {file_, pointer, 0, 0}, message);
  }

  const json& member(const json& obj, const std::string& pointer, const char* key) const {
    if (!obj.is_object()) fail(pointer, "expected an object, found " + brief(obj));
    const auto it = obj.find(key);
    if (it == obj.end()) fail(pointer + "/" + key, "the required field is missing");
    return *it;
  }

  const json* optional_member(const json& obj, const char* key) const {
    const auto it = obj.find(key);
    return it == obj.end() || it->is_null() ? nullptr : &*it;
  }

  std::string string(const json& j, const std::string& pointer) const {
    if (!j.is_string()) fail(pointer, "expected a string, found " + brief(j));
    return j.get<std::string>();
  }

  const json& array(const json& j, const std::string& pointer) const {
    if (!j.is_array()) fail(pointer, "expected an array, found " + brief(j));
    return j;
  }

  // An array with one entry per agent of the scenario.
  const json& per_agent(const json& j, const std::string& pointer) const {
    array(j, pointer);
    if (j.size() != scenario_.agents().size()) {
      fail(pointer, "has " + std::to_string(j.size()) + " entries, but the scenario has " +
                        std::to_string(scenario_.agents().size()) + " agents");
    }
    return j;
  }

  Coord cell(const json& j, const std::string& pointer) const { return cell(j, pointer, nullptr); }

  // The cell at pointer, or at pointer/index when index is given (the
  // pointer is only built on failure: a trace has millions of cells).
  Coord cell(const json& j, const std::string& pointer, const std::size_t* index) const {
    auto where = [&] { return index == nullptr ? pointer : pointer + "/" + std::to_string(*index); };
    if (!j.is_array() || j.size() != 2 || !j[0].is_number_integer() || !j[1].is_number_integer()) {
      fail(where(), "expected a cell [x, y] of two integers, found " + brief(j));
    }
    const Coord c{j[0].get<std::int64_t>(), j[1].get<std::int64_t>()};
    if (!scenario_.grid().on_map(c)) {
      fail(where(), to_string(c) + " is outside the " + std::to_string(scenario_.grid().width()) + "x" +
                        std::to_string(scenario_.grid().height()) + " map");
    }
    return c;
  }

  std::vector<std::uint8_t> bits(const json& j, const std::string& pointer, std::size_t size) const {
    array(j, pointer);
    if (j.size() != size) {
      fail(pointer, "has " + std::to_string(j.size()) + " entries, expected " + std::to_string(size));
    }
    std::vector<std::uint8_t> out;
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (!j[i].is_number_integer() || (j[i] != 0 && j[i] != 1)) {
        fail(pointer + "/" + std::to_string(i), "expected 0 or 1, found " + brief(j[i]));
      }
      out.push_back(static_cast<std::uint8_t>(j[i].get<int>()));
    }
    return out;
  }

  std::vector<Action> actions(const json& j, const std::string& pointer) const {
    per_agent(j, pointer);
    std::vector<Action> out;
    out.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) {
      const auto* name = j[i].get_ptr<const std::string*>();
      const auto a = name != nullptr ? action_from_string(*name) : std::nullopt;
      if (!a) fail(pointer + "/" + std::to_string(i), "expected an action name, found " + brief(j[i]));
      out.push_back(*a);
    }
    return out;
  }

  Frame frame(const json& step, const std::string& pointer, const char* positions_key, bool needs_actions) const {
    Frame f;
    const std::string pp = pointer + "/" + positions_key;
    const json& pos = per_agent(member(step, pointer, positions_key), pp);
    f.positions.reserve(pos.size());
    for (std::size_t i = 0; i < pos.size(); ++i) f.positions.push_back(cell(pos[i], pp, &i));
    if (!step.is_object()) return f;
    const json* props = needs_actions ? &member(step, pointer, "proposals") : optional_member(step, "proposals");
    const json* acts = needs_actions ? &member(step, pointer, "actions") : optional_member(step, "actions");
    if (props != nullptr) f.proposals = actions(*props, pointer + "/proposals");
    if (acts != nullptr) f.actions = actions(*acts, pointer + "/actions");
    if (const json* og = optional_member(step, "on_grid")) {
      f.on_grid = bits(*og, pointer + "/on_grid", scenario_.agents().size());
    }
    if (const json* cp = optional_member(step, "coins_present")) {
      f.coins_present = bits(*cp, pointer + "/coins_present", scenario_.coins().size());
    }
    if (const json* events = optional_member(step, "events")) {
      const std::string ep = pointer + "/events";
      array(*events, ep);
      for (std::size_t k = 0; k < events->size(); ++k) {
        const std::string p = ep + "/" + std::to_string(k);
        const json& e = (*events)[k];
        Event ev;
        ev.kind = string(member(e, p, "kind"), p + "/kind");
        if (const json* a = optional_member(e, "agent")) ev.agent = string(*a, p + "/agent");
        if (const json* c = optional_member(e, "cell")) ev.cell = cell(*c, p + "/cell");
        f.events.push_back(std::move(ev));
      }
    }
    return f;
  }

  static std::string brief(const json& j) { return brief_json(j); }

 private:
  std::string_view id_;
  std::string file_;
  const Scenario& scenario_;
};

json read_json_file(const std::filesystem::path& file) {
  return parse_json_text(read_input_file(file), file.string());
}

std::string hex_colour(double r, double g, double b) {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", byte(r), byte(g), byte(b));
  return buf;
}

// HSL (h in degrees, s and l in [0, 1]) as #rrggbb.
std::string hsl_colour(double h, double s, double l) {
  const double c = (1 - std::abs(2 * l - 1)) * s;
  const double hp = std::fmod(h, 360.0) / 60.0;
  const double x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  double r = 0;
  double g = 0;
  double b = 0;
  if (hp < 1) {
    r = c, g = x;
  } else if (hp < 2) {
    r = x, g = c;
  } else if (hp < 3) {
    g = c, b = x;
  } else if (hp < 4) {
    g = x, b = c;
  } else if (hp < 5) {
    r = x, b = c;
  } else {
    r = c, b = x;
  }
  const double m = l - c / 2;
  return hex_colour(r + m, g + m, b + m);
}

// gym-multigrid's COLORS, in its order.
constexpr std::array<std::pair<std::string_view, std::string_view>, 6> kPalette{{
    {"red", "#ff0000"},
    {"green", "#00ff00"},
    {"blue", "#0000ff"},
    {"purple", "#7027c3"},
    {"yellow", "#ffff00"},
    {"grey", "#646464"},
}};

// A trace records vanishing and coin collection as events of the step that
// caused them; give every later frame the resulting on-grid and coin bits.
void derive_presence(Trace& t, const Scenario& scenario) {
  const Grid& g = scenario.grid();
  std::vector<std::uint8_t> on_grid(scenario.agents().size(), 1);
  std::vector<std::uint8_t> coins(scenario.coins().size(), 1);
  bool any_vanished = false;
  for (Frame& f : t.frames) {
    if (any_vanished) f.on_grid = on_grid;
    if (!coins.empty()) f.coins_present = coins;
    for (const Event& e : f.events) {
      if (e.kind == "vanished") {
        const auto it = std::find(t.agents.begin(), t.agents.end(), e.agent);
        if (it != t.agents.end()) {
          on_grid[static_cast<std::size_t>(it - t.agents.begin())] = 0;
          any_vanished = true;
        }
      } else if (e.kind == "coin" && e.cell) {
        if (const auto k = scenario.coin_at(g.index(*e.cell))) coins[*k] = 0;
      }
    }
  }
}

}  // namespace

Trace parse_trace(const json& j, const std::string& file, const Scenario& scenario) {
  const Reader r(errc::trace_malformed, file, scenario);
  if (!j.is_object()) r.fail("", "a trace is a JSON object, found " + Reader::brief(j));
  if (r.string(r.member(j, "", "format"), "/format") != "pshield-trace/1") {
    r.fail("/format", "not a pshield-trace/1");
  }
  if (const json* name = r.optional_member(j, "scenario")) {
    const std::string n = r.string(*name, "/scenario");
    if (n != scenario.name()) {
      r.fail("/scenario", "the trace is of scenario \"" + brief_text(n) + "\", not \"" + scenario.name() + "\"");
    }
  }
  Trace t;
  if (const json* c = r.optional_member(j, "controller")) {
    t.controller = r.string(*c, "/controller");
    // It goes into the SVG and the HTML page: printable text only.
    if (has_control(t.controller)) r.fail("/controller", "the controller name has a control character");
  }
  if (const json* s = r.optional_member(j, "seed")) {
    if (!s->is_number_unsigned()) r.fail("/seed", "expected a non-negative integer, found " + Reader::brief(*s));
    t.seed = s->get<std::uint64_t>();
  }
  if (const json* v = r.optional_member(j, "return"); v != nullptr && !v->is_number()) {
    r.fail("/return", "expected a number, found " + Reader::brief(*v));
  }
  if (const json* v = r.optional_member(j, "episode_steps");
      v != nullptr && !v->is_null() && !v->is_number_unsigned()) {
    r.fail("/episode_steps", "expected a non-negative integer or null, found " + Reader::brief(*v));
  }
  const json& agents = r.per_agent(r.member(j, "", "agents"), "/agents");
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const std::string p = "/agents/" + std::to_string(i);
    t.agents.push_back(r.string(agents[i], p));
    if (t.agents.back() != scenario.agents()[i].name) {
      r.fail(p, "agent " + std::to_string(i) + " is \"" + brief_text(t.agents.back()) + "\" here but \"" +
                    scenario.agents()[i].name + "\" in the scenario");
    }
  }
  const json& steps = r.array(r.member(j, "", "steps"), "/steps");
  t.frames.reserve(steps.size() + 1);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    t.frames.push_back(r.frame(steps[k], "/steps/" + std::to_string(k), "positions", true));
  }
  Frame last = r.frame(j, "", "final_positions", false);
  last.proposals.clear();
  last.actions.clear();
  last.events.clear();
  t.frames.push_back(std::move(last));
  derive_presence(t, scenario);
  return t;
}

Trace load_trace(const std::filesystem::path& file, const Scenario& scenario) {
  return parse_trace(read_json_file(file), file.string(), scenario);
}

CertificateView parse_certificate(const json& j, const std::string& file, const Scenario& scenario) {
  const Reader r(errc::cert_malformed, file, scenario);
  if (!j.is_object()) r.fail("", "a certificate is a JSON object, found " + Reader::brief(j));
  if (r.string(r.member(j, "", "format"), "/format") != "pshield-certificate/1") {
    r.fail("/format", "not a pshield-certificate/1");
  }
  const json& sc = r.member(j, "", "scenario");
  const std::string name = r.string(r.member(sc, "/scenario", "name"), "/scenario/name");
  if (name != scenario.name()) {
    r.fail("/scenario/name",
           "the certificate is for scenario \"" + brief_text(name) + "\", not \"" + scenario.name() + "\"");
  }
  CertificateView c;
  c.verdict = r.string(r.member(j, "", "verdict"), "/verdict");
  if (c.verdict != "certified" && c.verdict != "violated" && c.verdict != "inconclusive") {
    r.fail("/verdict", "\"" + brief_text(c.verdict) + "\" is not certified, violated or inconclusive");
  }
  if (const json* m = r.optional_member(j, "method")) c.method = r.string(*m, "/method");
  if (c.verdict != "violated") return c;
  const json& cex = r.member(j, "", "counterexample");
  const json& steps = r.array(r.member(cex, "/counterexample", "steps"), "/counterexample/steps");
  if (steps.empty()) r.fail("/counterexample/steps", "a counterexample has at least one step");
  for (std::size_t k = 0; k < steps.size(); ++k) {
    c.frames.push_back(r.frame(steps[k], "/counterexample/steps/" + std::to_string(k), "positions", false));
  }
  const json& v = r.member(cex, "/counterexample", "violation");
  CertificateView::ViolationMark mark;
  mark.kind = r.string(r.member(v, "/counterexample/violation", "kind"), "/counterexample/violation/kind");
  const json& step = r.member(v, "/counterexample/violation", "step");
  if (!step.is_number_integer() || step.get<std::int64_t>() < 0 ||
      step.get<std::int64_t>() >= static_cast<std::int64_t>(c.frames.size())) {
    r.fail("/counterexample/violation/step",
           "expected a step number below " + std::to_string(c.frames.size()) + ", found " + Reader::brief(step));
  }
  mark.step = step.get<std::int64_t>();
  if (const json* cell = r.optional_member(v, "cell")) mark.cell = r.cell(*cell, "/counterexample/violation/cell");
  if (const json* m = r.optional_member(v, "message")) mark.message = r.string(*m, "/counterexample/violation/message");
  c.violation = std::move(mark);
  return c;
}

CertificateView load_certificate(const std::filesystem::path& file, const Scenario& scenario) {
  return parse_certificate(read_json_file(file), file.string(), scenario);
}

CellCounts visit_counts(const Grid& grid, const Trace& trace) {
  CellCounts out;
  out.count.assign(grid.cell_count(), 0);
  for (const Frame& f : trace.frames) {
    for (const Coord& p : f.positions) out.max = std::max(out.max, ++out.count[grid.index(p)]);
  }
  return out;
}

CellCounts intervention_counts(const Grid& grid, const Trace& trace) {
  CellCounts out;
  out.count.assign(grid.cell_count(), 0);
  for (const Frame& f : trace.frames) {
    for (const Event& e : f.events) {
      if (e.kind != "shield_intervention" || !e.cell || !grid.on_map(*e.cell)) continue;
      out.max = std::max(out.max, ++out.count[grid.index(*e.cell)]);
    }
  }
  return out;
}

std::string_view heatmap_name(Heatmap kind) {
  switch (kind) {
    case Heatmap::visits:
      return "visits";
    case Heatmap::interventions:
      return "shield interventions";
    case Heatmap::winning:
      return "winning joint states";
    case Heatmap::none:
      break;
  }
  return "none";
}

CellCounts winning_counts(const Scenario& scenario, std::size_t max_states) {
  const Shield shield(scenario);
  const JointGraph graph = build_joint_graph(shield, Initial::given, max_states);
  CellCounts out;
  out.count.assign(scenario.grid().cell_count(), 0);
  for (const JointState& s : graph.states) {
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
      if (!s.on_grid.empty() && s.on_grid[i] == 0) continue;
      out.max = std::max(out.max, ++out.count[s.positions[i]]);
    }
  }
  return out;
}

std::vector<WallRun> wall_runs(const Grid& grid) {
  std::vector<WallRun> runs;
  const std::int64_t w = grid.width();
  for (std::int64_t y = 0; y < grid.height(); ++y) {
    std::int64_t x = 0;
    while (x < w) {
      if (grid.is_free(Coord{x, y})) {
        ++x;
        continue;
      }
      const std::int64_t start = x;
      while (x < w && !grid.is_free(Coord{x, y})) ++x;
      runs.push_back({y, start, x - start});
    }
  }
  return runs;
}

std::string agent_colour(std::size_t i) {
  if (i < kPalette.size()) return std::string(kPalette[i].second);
  // Golden-angle hues, alternating lightness so neighbours in index differ.
  const double h = std::fmod(static_cast<double>(i - kPalette.size()) * 137.50776405 + 15.0, 360.0);
  const double l = (i % 2 == 0) ? 0.45 : 0.6;
  return hsl_colour(h, 0.75, l);
}

std::string palette_colour(std::string_view name) {
  for (const auto& [n, hex] : kPalette) {
    if (n == name) return std::string(hex);
  }
  return "#000000";
}

std::optional<OutputFormat> output_format_for(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (ext == ".svg") return OutputFormat::svg;
  if (ext == ".png") return OutputFormat::png;
  if (ext == ".html" || ext == ".htm") return OutputFormat::html;
  if (ext == ".gif") return OutputFormat::gif;
  return std::nullopt;
}

}  // namespace pshield::render
