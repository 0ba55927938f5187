// The replay page: one self-contained HTML file (inline SVG, CSS, script and
// data, no network). The DOM contract is in docs/render.md.
#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <variant>

#include "internal.hpp"
#include "pshield/render/render.hpp"

namespace pshield::render {

namespace {

using ojson = nlohmann::ordered_json;

ojson cell_json(Coord c) {
  return ojson::array({c.x, c.y});
}

// The frames in the page's compact form (docs/render.md): "xy" the positions
// flat, "p" and "a" one digit per agent (an index into "actions"), "e" the
// events as [kind index, agent index, x, y], "g" and "c" the on-grid and
// coin bits when they apply.
class FrameWriter {
 public:
  explicit FrameWriter(const Scenario& scenario) {
    for (std::size_t i = 0; i < scenario.agents().size(); ++i) agent_index_[scenario.agents()[i].name] = i;
  }

  void frames(std::string& out, const std::vector<Frame>& frames) {
    out += '[';
    for (std::size_t t = 0; t < frames.size(); ++t) {
      if (t > 0) out += ",\n";
      frame(out, frames[t]);
    }
    out += ']';
  }

  [[nodiscard]] const std::vector<std::string>& kinds() const noexcept { return kinds_; }

 private:
  static void ints(std::string& out, const std::vector<std::uint8_t>& bits) {
    out += '[';
    for (std::size_t i = 0; i < bits.size(); ++i) {
      if (i > 0) out += ',';
      out += bits[i] != 0 ? '1' : '0';
    }
    out += ']';
  }

  static void codes(std::string& out, const std::vector<Action>& actions) {
    out += '"';
    for (const Action a : actions) out += static_cast<char>('0' + static_cast<int>(a));
    out += '"';
  }

  void frame(std::string& out, const Frame& f) {
    out += "{\"xy\":[";
    for (std::size_t i = 0; i < f.positions.size(); ++i) {
      if (i > 0) out += ',';
      out += std::to_string(f.positions[i].x);
      out += ',';
      out += std::to_string(f.positions[i].y);
    }
    out += ']';
    if (!f.proposals.empty()) {
      out += ",\"p\":";
      codes(out, f.proposals);
    }
    if (!f.actions.empty()) {
      out += ",\"a\":";
      codes(out, f.actions);
    }
    if (!f.events.empty()) {
      out += ",\"e\":[";
      for (std::size_t k = 0; k < f.events.size(); ++k) {
        const Event& e = f.events[k];
        if (k > 0) out += ',';
        const auto it = agent_index_.find(e.agent);
        out += '[' + std::to_string(kind_index(e.kind)) + ',' +
               (it == agent_index_.end() ? std::string("-1") : std::to_string(it->second)) + ',' +
               (e.cell ? std::to_string(e.cell->x) + ',' + std::to_string(e.cell->y) : std::string("-1,-1")) + ']';
      }
      out += ']';
    }
    if (!f.on_grid.empty()) {
      out += ",\"g\":";
      ints(out, f.on_grid);
    }
    if (!f.coins_present.empty()) {
      out += ",\"c\":";
      ints(out, f.coins_present);
    }
    out += '}';
  }

  std::size_t kind_index(const std::string& kind) {
    const auto it = std::find(kinds_.begin(), kinds_.end(), kind);
    if (it != kinds_.end()) return static_cast<std::size_t>(it - kinds_.begin());
    kinds_.push_back(kind);
    return kinds_.size() - 1;
  }

  std::map<std::string, std::size_t> agent_index_;
  std::vector<std::string> kinds_;
};

// JSON that is safe inside <script>: '<' only occurs in strings, where
// \u003c means the same, so no "</script>" or "<!--" can appear.
std::string script_safe(std::string_view json_text) {
  std::string out;
  out.reserve(json_text.size());
  for (const char c : json_text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

std::string replay_data(const RenderInput& in) {
  const Scenario& sc = *in.scenario;
  const Grid& g = sc.grid();
  ojson head;
  head["format"] = "pshield-replay/1";
  head["scenario"] = sc.name();
  head["width"] = g.width();
  head["height"] = g.height();
  ojson agents = ojson::array();
  for (std::size_t i = 0; i < sc.agents().size(); ++i) {
    const AgentSpec& a = sc.agents()[i];
    ojson agent{{"name", a.name}, {"colour", agent_colour(i)}};
    if (const auto* goal = std::get_if<GoalTask>(&a.task)) {
      agent["goal"] = cell_json(g.coord(goal->goal));
    } else if (const auto* coin = std::get_if<CoinTask>(&a.task)) {
      agent["collect"] = coin->colour;
    }
    agents.push_back(std::move(agent));
  }
  head["agents"] = std::move(agents);
  ojson coins = ojson::array();
  for (const Coin& c : sc.coins()) coins.push_back({{"at", cell_json(g.coord(c.cell))}, {"color", c.colour}});
  head["coins"] = std::move(coins);
  ojson actions = ojson::array();
  for (std::size_t a = 0; a < kActionCount; ++a) actions.push_back(to_string(static_cast<Action>(a)));
  head["actions"] = std::move(actions);
  if (in.certificate != nullptr) {
    head["certificate"] = {{"verdict", in.certificate->verdict}, {"method", in.certificate->method}};
  }

  FrameWriter writer(sc);
  std::string sources = "{";
  if (in.trace != nullptr) {
    sources += "\"trace\":{\"controller\":" + ojson(in.trace->controller).dump() +
               ",\"seed\":" + std::to_string(in.trace->seed) + ",\"frames\":";
    writer.frames(sources, in.trace->frames);
    sources += '}';
  }
  if (in.certificate != nullptr && in.certificate->verdict == "violated") {
    if (sources.size() > 1) sources += ",\n";
    sources += "\"counterexample\":{\"frames\":";
    writer.frames(sources, in.certificate->frames);
    if (const auto& v = in.certificate->violation) {
      ojson vj{{"kind", v->kind}, {"step", v->step}, {"message", v->message}};
      if (v->cell) vj["cell"] = cell_json(*v->cell);
      sources += ",\"violation\":" + vj.dump();
    }
    sources += '}';
  }
  if (sources.size() == 1) {
    // Nothing to play: one frame, the scenario's start.
    Frame start;
    start.positions = shown_positions(in);
    sources += "\"scenario\":{\"frames\":";
    writer.frames(sources, {start});
    sources += '}';
  }
  sources += '}';
  head["event_kinds"] = writer.kinds();
  std::string text = head.dump();
  text.pop_back();  // the closing brace
  text += ",\n\"sources\":" + sources + "}";
  return script_safe(text);
}

}  // namespace

std::string render_html(const RenderInput& in, const SvgOptions& options) {
  const Scenario& sc = *in.scenario;
  const Grid& g = sc.grid();
  const std::string data = replay_data(in);
  const bool has_trace = in.trace != nullptr;
  const bool has_cex = in.certificate != nullptr && in.certificate->verdict == "violated";
  std::string summary = std::to_string(g.width()) + "&#215;" + std::to_string(g.height()) + " map, " +
                        std::to_string(sc.agents().size()) + (sc.agents().size() == 1 ? " agent" : " agents");
  if (!sc.coins().empty()) summary += ", " + std::to_string(sc.coins().size()) + " coins";
  if (in.trace != nullptr) {
    summary += "; trace: " + xml_escape(in.trace->controller.empty() ? "?" : in.trace->controller) + ", seed " +
               std::to_string(in.trace->seed) + ", " + std::to_string(in.trace->frames.size() - 1) + " steps";
  }
  std::string out;
  out.reserve(1 << 16);
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  out += "<meta name=\"generator\" content=\"pshield render\">\n";
  out += "<title>pshield replay: " + xml_escape(sc.name()) + "</title>\n<style>\n";
  out += assets::replay_css;
  out += "</style>\n</head>\n<body data-t=\"0\">\n";
  out += "<h1 id=\"title\">" + xml_escape(sc.name()) + "</h1>\n";
  out += "<p id=\"summary\">" + summary;
  if (in.certificate != nullptr) {
    out += "; certificate: <span id=\"verdict\" class=\"" + xml_escape(in.certificate->verdict) + "\">" +
           xml_escape(in.certificate->verdict) + "</span>";
    if (!in.certificate->method.empty()) out += " (" + xml_escape(in.certificate->method) + ")";
  }
  if (in.heatmap != Heatmap::none && in.counts != nullptr) {
    out += std::string("; heatmap: ") + std::string(heatmap_name(in.heatmap)) + " per cell, <span id=\"heatmap-max\">" +
           std::to_string(in.counts->max) + "</span> at most";
  }
  out += "</p>\n<div id=\"controls\">\n";
  out += "<button id=\"back\" type=\"button\" title=\"Step back (left arrow)\">&#9664;&#10073;</button>\n";
  out += "<button id=\"play\" type=\"button\" title=\"Play (space)\">&#9654;</button>\n";
  out += "<button id=\"pause\" type=\"button\" title=\"Pause (space)\">&#10073;&#10073;</button>\n";
  out += "<button id=\"forward\" type=\"button\" title=\"Step forward (right arrow)\">&#10073;&#9654;</button>\n";
  out += "<button id=\"prev-event\" type=\"button\" title=\"Previous step with an event (p)\">&#9664; event</button>\n";
  out += "<button id=\"next-event\" type=\"button\" title=\"Next step with an event (n)\">event &#9654;</button>\n";
  out +=
      "<label>events <select id=\"event-kind\" title=\"Which events the event buttons jump to\">"
      "<option value=\"\">any</option></select></label>\n";
  out += "<input id=\"slider\" type=\"range\" min=\"0\" max=\"0\" value=\"0\" step=\"1\" aria-label=\"time step\">\n";
  out += "<span id=\"stepbox\">step <span id=\"step\">0</span> of <span id=\"last-step\">0</span></span>\n";
  out +=
      "<label>speed <select id=\"speed\"><option value=\"1\">1/s</option><option value=\"2\">2/s</option>"
      "<option value=\"4\" selected>4/s</option><option value=\"10\">10/s</option>"
      "<option value=\"30\">30/s</option></select></label>\n";
  if (has_trace && has_cex) {
    out +=
        "<label>show <select id=\"source\"><option value=\"trace\">trace</option>"
        "<option value=\"counterexample\">counterexample</option></select></label>\n";
  }
  if (has_trace) out += "<label><input id=\"show-paths\" type=\"checkbox\" checked> paths</label>\n";
  if (in.heatmap != Heatmap::none && in.counts != nullptr) {
    out += "<label><input id=\"show-heatmap\" type=\"checkbox\" checked> heatmap</label>\n";
  }
  out += "</div>\n<p id=\"event-nav\" aria-live=\"polite\"></p>\n<div id=\"main\">\n<div id=\"mapbox\">\n";
  out += svg_element(in, options);
  out += "</div>\n<div id=\"side\">\n";
  out +=
      "<div id=\"selection\" hidden><span id=\"selection-text\" aria-live=\"polite\"></span> "
      "<button id=\"clear-selection\" type=\"button\" title=\"Clear the selection (Escape)\">clear</button></div>\n";
  out += "<div id=\"tablebox\">\n<table id=\"agents-table\">\n";
  out += "<thead><tr><th>agent</th><th>cell</th><th>proposal</th><th>action</th></tr></thead>\n<tbody>\n";
  const std::vector<Coord> at = shown_positions(in);
  for (std::size_t i = 0; i < sc.agents().size(); ++i) {
    out += "<tr id=\"row-" + std::to_string(i) + "\" data-agent=\"" + std::to_string(i) +
           "\"><td class=\"name\"><button type=\"button\" class=\"select-agent\" data-agent=\"" + std::to_string(i) +
           "\" aria-pressed=\"false\"><span class=\"swatch\" style=\"background:" + agent_colour(i) + "\"></span>" +
           xml_escape(sc.agents()[i].name) + "</button></td><td class=\"pos\">" + to_string(at[i]) +
           "</td><td class=\"proposal\"></td><td class=\"action\"></td></tr>\n";
  }
  out += "</tbody>\n</table>\n</div>\n<ul id=\"events\"></ul>\n";
  out +=
      "<div id=\"arrivals\"><h2 id=\"never-arrived-title\">Never arrived</h2>\n"
      "<ul id=\"never-arrived\"></ul></div>\n";
  out += "</div>\n</div>\n";
  out += "<script type=\"application/json\" id=\"replay-data\">";
  out += data;
  out += "</script>\n<script>\n";
  out += assets::replay_js;
  out += "</script>\n</body>\n</html>\n";
  return out;
}

}  // namespace pshield::render
