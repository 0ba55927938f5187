#include "pshield/models/scenario_io.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <unordered_set>

#include "pshield/models/movingai.hpp"

namespace pshield {

using nlohmann::json;

namespace {

std::string escape_pointer_token(std::string_view key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Walks one JSON document, knowing the file and the pointer of every value.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(std::string_view id, const std::string& pointer, const std::string& message) const {
    throw Error(id, {file_, pointer, 0, 0}, message);
  }

  const std::string& file() const { return file_; }

  static std::string child(const std::string& pointer, std::string_view key) {
    return pointer + "/" + escape_pointer_token(key);
  }
  static std::string child(const std::string& pointer, std::size_t index) {
    return pointer + "/" + std::to_string(index);
  }

  void expect_object(const json& j, const std::string& pointer, std::initializer_list<std::string_view> allowed) const {
    if (!j.is_object()) fail(errc::wrong_type, pointer, std::string("expected an object, found ") + j.type_name());
    for (const auto& [key, value] : j.items()) {
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string_view best;
      std::size_t best_d = 3;
      std::string list;
      for (auto a : allowed) {
        list += (list.empty() ? "" : ", ") + std::string(a);
        const std::size_t d = edit_distance(key, a);
        if (d < best_d) {
          best_d = d;
          best = a;
        }
      }
      std::string msg = "unknown field \"" + brief_text(key) + "\"";
      if (!best.empty()) msg += " (did you mean \"" + std::string(best) + "\"?)";
      msg += "; the fields here are " + list;
      fail(errc::unknown_field, child(pointer, key), msg);
    }
  }

  const json& required(const json& obj, const std::string& pointer, std::string_view key) const {
    auto it = obj.find(key);
    if (it == obj.end()) fail(errc::missing_field, child(pointer, key), "the required field is missing");
    return *it;
  }

  static const json* optional(const json& obj, std::string_view key) {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }

  std::int64_t integer(const json& j, const std::string& pointer, std::int64_t lo, std::int64_t hi) const {
    if (!j.is_number_integer())
      fail(errc::wrong_type, pointer, std::string("expected an integer, found ") + describe(j));
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
      fail(errc::out_of_range, pointer, j.dump() + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    const auto v = j.get<std::int64_t>();
    if (v < lo || v > hi) {
      fail(errc::out_of_range, pointer,
           std::to_string(v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    return v;
  }

  double number(const json& j, const std::string& pointer) const {
    if (!j.is_number()) fail(errc::wrong_type, pointer, std::string("expected a number, found ") + describe(j));
    return j.get<double>();
  }

  std::string string(const json& j, const std::string& pointer) const {
    if (!j.is_string()) fail(errc::wrong_type, pointer, std::string("expected a string, found ") + describe(j));
    return j.get<std::string>();
  }

  bool boolean(const json& j, const std::string& pointer) const {
    if (!j.is_boolean()) fail(errc::wrong_type, pointer, std::string("expected true or false, found ") + describe(j));
    return j.get<bool>();
  }

  Coord coord(const json& j, const std::string& pointer) const {
    if (!j.is_array() || j.size() != 2 || !j[0].is_number_integer() || !j[1].is_number_integer()) {
      fail(errc::bad_coordinate, pointer, "expected [x, y] with two integers, found " + brief_json(j));
    }
    auto part = [&](const json& v) -> std::int64_t {
      if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
        fail(errc::off_map, pointer, j.dump() + " is off the map");
      }
      return v.get<std::int64_t>();
    };
    return Coord{part(j[0]), part(j[1])};
  }

  Cell cell(const Grid& grid, const json& j, const std::string& pointer) const {
    const Coord c = coord(j, pointer);
    if (!grid.on_map(c)) {
      fail(errc::off_map, pointer,
           to_string(c) + " is off the " + std::to_string(grid.width()) + " x " + std::to_string(grid.height()) +
               " map");
    }
    return grid.index(c);
  }

  std::string choice(const json& j, const std::string& pointer, std::initializer_list<std::string_view> allowed) const {
    std::string s = string(j, pointer);
    if (std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "\"" : ", \"") + std::string(a) + "\"";
      fail(errc::unknown_value, pointer, "\"" + brief_text(s) + "\" is not one of " + list);
    }
    return s;
  }

 private:
  static std::string describe(const json& j) {
    std::string d = j.type_name();
    if (j.is_primitive()) d += " " + brief_json(j);
    return d;
  }

  std::string file_;
};

MotionModel parse_motion(const Reader& r, const json& j, const std::string& pointer) {
  const std::string name = r.string(j, pointer);
  if (auto m = MotionModel::from_name(name)) return *m;
  std::string list;
  for (auto n : MotionModel::names()) list += (list.empty() ? "\"" : ", \"") + std::string(n) + "\"";
  r.fail(errc::unknown_value, pointer, "\"" + brief_text(name) + "\" is not a motion model (" + list + ")");
}

struct ParsedMap {
  Grid grid;
  MapSource source;
};

FloorplanLoader& floorplan_loader() {
  static FloorplanLoader loader;
  return loader;
}

ParsedMap parse_map(const Reader& r, const json& j, const std::filesystem::path& base_dir,
                    const MapSearchPath& search) {
  const std::string ptr = "/map";
  r.expect_object(j, ptr, {"rows", "file", "floorplan"});
  const json* rows = Reader::optional(j, "rows");
  const json* file = Reader::optional(j, "file");
  const json* plan = Reader::optional(j, "floorplan");
  if ((rows != nullptr) + (file != nullptr) + (plan != nullptr) != 1) {
    r.fail(errc::map_source, ptr,
           "the map needs exactly one of \"rows\" (inline), \"file\" (a MovingAI .map) or \"floorplan\" (a "
           "pshield-floorplan/1)");
  }
  if (plan != nullptr) {
    const std::string name = r.string(*plan, "/map/floorplan");
    const auto path = search.resolve(name, base_dir, r.file(), "/map/floorplan");
    if (!floorplan_loader()) r.fail(errc::map_source, "/map/floorplan", "this program cannot read floor plans");
    return {floorplan_loader()(path), MapSource{name, true}};
  }
  if (file != nullptr) {
    const std::string name = r.string(*file, "/map/file");
    const auto path = search.resolve(name, base_dir, r.file(), "/map/file");
    return {read_movingai_map(path), MapSource{name}};
  }
  const std::string rptr = "/map/rows";
  if (!rows->is_array())
    r.fail(errc::wrong_type, rptr, std::string("expected an array of strings, found ") + rows->type_name());
  if (rows->empty()) throw Error(errc::map_empty, {r.file(), rptr, 0, 0}, "the map has no rows");
  const std::size_t height = rows->size();
  std::size_t width = 0;
  std::vector<std::uint8_t> blocked;
  for (std::size_t y = 0; y < height; ++y) {
    const std::string rp = Reader::child(rptr, y);
    const std::string row = r.string((*rows)[y], rp);
    if (y == 0) {
      width = row.size();
      if (width == 0) throw Error(errc::map_empty, {r.file(), rp, 0, 0}, "the first row is empty");
      if (static_cast<std::int64_t>(width) > Grid::kMaxSide || static_cast<std::int64_t>(height) > Grid::kMaxSide ||
          static_cast<std::int64_t>(width * height) > Grid::kMaxCells) {
        throw Error(errc::map_too_large, {r.file(), rptr, 0, 0},
                    std::to_string(width) + " x " + std::to_string(height) + " cells exceed the limits");
      }
      blocked.reserve(width * height);
    }
    if (row.size() != width) {
      throw Error(errc::map_ragged, {r.file(), rp, 0, 0},
                  "row " + std::to_string(y) + " has " + std::to_string(row.size()) + " cells, row 0 has " +
                      std::to_string(width));
    }
    for (std::size_t x = 0; x < width; ++x) {
      const char c = row[x];
      if (!is_free_glyph(c) && !is_blocked_glyph(c)) {
        throw Error(errc::map_character, {r.file(), rp, 0, 0},
                    "column " + std::to_string(x) + ": '" + std::string(1, c) +
                        "' is not a map letter (free: . G S; blocked: # @ O T W)");
      }
      blocked.push_back(is_free_glyph(c) ? 0 : 1);
    }
  }
  return {Grid(static_cast<std::int64_t>(width), static_cast<std::int64_t>(height), std::move(blocked)), MapSource{}};
}

AgentSpec parse_agent(const Reader& r, const json& j, const std::string& ptr, const Grid& grid) {
  r.expect_object(j, ptr, {"name", "start", "goal", "coins", "sensing_range", "motion", "shielded"});
  AgentSpec a;
  a.name = r.string(r.required(j, ptr, "name"), Reader::child(ptr, "name"));
  a.start = r.cell(grid, r.required(j, ptr, "start"), Reader::child(ptr, "start"));
  const json* goal = Reader::optional(j, "goal");
  const json* coins = Reader::optional(j, "coins");
  if ((goal == nullptr) == (coins == nullptr)) {
    r.fail(errc::agent_task, ptr, "an agent's task is exactly one of \"goal\": [x, y] or \"coins\": \"<colour>\"");
  }
  if (goal != nullptr) {
    a.task = GoalTask{r.cell(grid, *goal, Reader::child(ptr, "goal"))};
  } else {
    a.task = CoinTask{r.string(*coins, Reader::child(ptr, "coins"))};
  }
  if (const json* s = Reader::optional(j, "sensing_range")) {
    a.sensing_range =
        static_cast<int>(r.integer(*s, Reader::child(ptr, "sensing_range"), 0, AgentSpec::kMaxSensingRange));
  }
  if (const json* m = Reader::optional(j, "motion")) a.motion = parse_motion(r, *m, Reader::child(ptr, "motion"));
  if (const json* s = Reader::optional(j, "shielded")) a.shielded = r.boolean(*s, Reader::child(ptr, "shielded"));
  return a;
}

}  // namespace

namespace {

// Builds the DOM as nlohmann's own parser does, and refuses a key that an
// object names twice. (The callback parser, json::parse(..., callback),
// rescans the parent container for discarded values after every object and
// array, which makes an array of n objects cost O(n^2): 1e5 objects took
// seconds. bench/bench_load.cpp BM_ParseJsonArrayOfObjects measures it.)
class DuplicateKeyDom {
 public:
  DuplicateKeyDom(json& root, const std::string& file) : dom_(root, true), file_(file) {}

  bool null() { return dom_.null(); }
  bool boolean(bool v) { return dom_.boolean(v); }
  bool number_integer(json::number_integer_t v) { return dom_.number_integer(v); }
  bool number_unsigned(json::number_unsigned_t v) { return dom_.number_unsigned(v); }
  bool number_float(json::number_float_t v, const json::string_t& s) { return dom_.number_float(v, s); }
  bool string(json::string_t& v) { return dom_.string(v); }
  bool binary(json::binary_t& v) { return dom_.binary(v); }
  bool start_object(std::size_t n) {
    keys_.emplace_back();
    return dom_.start_object(n);
  }
  bool key(json::string_t& k) {
    if (!keys_.back().insert(k).second) {
      throw Error(errc::json_duplicate_key, {file_, {}, 0, 0}, "the key \"" + k + "\" appears twice in one object");
    }
    return dom_.key(k);
  }
  bool end_object() {
    keys_.pop_back();
    return dom_.end_object();
  }
  bool start_array(std::size_t n) { return dom_.start_array(n); }
  bool end_array() { return dom_.end_array(); }
  template <class Exception>
  bool parse_error(std::size_t position, const std::string& last_token, const Exception& ex) {
    return dom_.parse_error(position, last_token, ex);  // throws ex, with its own type
  }

 private:
  nlohmann::detail::json_sax_dom_parser<json> dom_;
  std::vector<std::unordered_set<std::string>> keys_;
  const std::string& file_;
};

}  // namespace

std::string brief_json(const nlohmann::json& j) {
  return brief_text(j.dump());
}

nlohmann::json parse_json_text(std::string_view text, const std::string& file) {
  try {
    json root;
    DuplicateKeyDom dom(root, file);
    json::sax_parse(text.begin(), text.end(), &dom);
    return root;
  } catch (const json::parse_error& e) {
    // e.byte counts from 1 and points just past the offending character.
    const std::size_t end = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    int line = 1;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < end; ++i) {
      if (text[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    std::string reason = e.what();
    const auto colon = reason.find(": ", reason.find("parse error"));
    if (colon != std::string::npos) reason = reason.substr(colon + 2);
    // nlohmann quotes the text it read ("; last read: '...'"): the file may
    // not be ours to print, so keep only what was expected.
    const auto last_read = reason.find("; last read:");
    if (last_read != std::string::npos) reason.erase(last_read);
    throw Error(errc::json_syntax, {file, {}, line, static_cast<int>(end - line_start) + 1}, reason);
  } catch (const json::exception& e) {
    // Other parser failures, e.g. a number too large for a double (1e999).
    std::string reason = e.what();
    const auto bracket = reason.find("] ");
    if (bracket != std::string::npos) reason = reason.substr(bracket + 2);
    throw Error(errc::json_syntax, {file, {}, 0, 0}, reason);
  }
}

Scenario parse_scenario(std::string_view text, const std::string& file, const std::filesystem::path& base_dir,
                        const MapSearchPath& search) {
  const json doc = parse_json_text(text, file);
  const Reader r(file);
  const std::string root;
  r.expect_object(doc, root,
                  {"format", "name", "map", "agents", "agents_from", "coins", "rewards", "episode", "shield"});

  const json* format = Reader::optional(doc, "format");
  if (format == nullptr) r.fail(errc::scenario_format, "/format", "missing; expected \"pshield-scenario/1\"");
  if (!format->is_string() || format->get<std::string>() != kScenarioFormat) {
    r.fail(errc::scenario_format, "/format", brief_json(*format) + " is not \"pshield-scenario/1\"");
  }
  std::string name = r.string(r.required(doc, root, "name"), "/name");
  ParsedMap map = parse_map(r, r.required(doc, root, "map"), base_dir, search);
  const Grid& grid = map.grid;

  std::vector<Coin> coins;
  if (const json* cs = Reader::optional(doc, "coins")) {
    if (!cs->is_array()) r.fail(errc::wrong_type, "/coins", std::string("expected an array, found ") + cs->type_name());
    for (std::size_t i = 0; i < cs->size(); ++i) {
      const std::string ptr = Reader::child("/coins", i);
      const json& c = (*cs)[i];
      r.expect_object(c, ptr, {"at", "color"});
      Coin coin;
      coin.cell = r.cell(grid, r.required(c, ptr, "at"), Reader::child(ptr, "at"));
      coin.colour = r.string(r.required(c, ptr, "color"), Reader::child(ptr, "color"));
      coins.push_back(std::move(coin));
    }
  }

  std::vector<AgentSpec> agents;
  Locator locate;
  const json* list = Reader::optional(doc, "agents");
  const json* from = Reader::optional(doc, "agents_from");
  if ((list == nullptr) == (from == nullptr)) {
    r.fail(errc::agents_source, list == nullptr ? "/agents" : "/agents_from",
           "give exactly one of \"agents\" (a list) or \"agents_from\" (a MovingAI .scen)");
  }
  if (list != nullptr) {
    if (!list->is_array())
      r.fail(errc::wrong_type, "/agents", std::string("expected an array, found ") + list->type_name());
    agents.reserve(list->size());
    for (std::size_t i = 0; i < list->size(); ++i)
      agents.push_back(parse_agent(r, (*list)[i], Reader::child("/agents", i), grid));
  } else {
    const std::string ptr = "/agents_from";
    r.expect_object(*from, ptr, {"scen", "count", "sensing_range", "motion", "shielded"});
    const std::string scen_name = r.string(r.required(*from, ptr, "scen"), "/agents_from/scen");
    const auto count =
        static_cast<std::size_t>(r.integer(r.required(*from, ptr, "count"), "/agents_from/count", 1, Grid::kMaxCells));
    AgentSpec proto;
    if (const json* s = Reader::optional(*from, "sensing_range")) {
      proto.sensing_range =
          static_cast<int>(r.integer(*s, "/agents_from/sensing_range", 0, AgentSpec::kMaxSensingRange));
    }
    if (const json* m = Reader::optional(*from, "motion")) proto.motion = parse_motion(r, *m, "/agents_from/motion");
    if (const json* s = Reader::optional(*from, "shielded")) proto.shielded = r.boolean(*s, "/agents_from/shielded");
    const auto scen_path = search.resolve(scen_name, base_dir, file, "/agents_from/scen");
    const auto entries = read_movingai_scen(scen_path);
    if (entries.size() < count) {
      r.fail(errc::scen_too_short, "/agents_from/count",
             "asks for " + std::to_string(count) + " agents; " + scen_path.string() + " has " +
                 std::to_string(entries.size()));
    }
    check_scen_against(entries, count, grid, scen_path.string());
    agents.reserve(count);
    std::vector<int> lines;
    lines.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
      AgentSpec a = proto;
      a.name = "a" + std::to_string(i);
      a.start = grid.index(entries[i].start);
      a.task = GoalTask{grid.index(entries[i].goal)};
      agents.push_back(std::move(a));
      lines.push_back(entries[i].line);
    }
    // Errors about agent i point at its .scen line.
    locate = [file, scen = scen_path.string(), lines](const std::string& pointer) -> SourceLocation {
      if (pointer.rfind("/agents/", 0) == 0) {
        const std::size_t i = std::stoul(pointer.substr(8));
        if (i < lines.size()) return {scen, {}, lines[i], 0};
      }
      return {file, pointer, 0, 0};
    };
  }

  Rewards rewards;
  if (const json* rw = Reader::optional(doc, "rewards")) {
    r.expect_object(*rw, "/rewards", {"goal", "coin", "step", "collision", "obstacle", "wrong_coin"});
    const std::pair<const char*, double*> fields[] = {
        {"goal", &rewards.goal},           {"coin", &rewards.coin},         {"step", &rewards.step},
        {"collision", &rewards.collision}, {"obstacle", &rewards.obstacle}, {"wrong_coin", &rewards.wrong_coin}};
    for (const auto& [key, slot] : fields) {
      if (const json* v = Reader::optional(*rw, key)) *slot = r.number(*v, Reader::child("/rewards", key));
    }
  }
  EpisodeSettings episode;
  if (const json* ep = Reader::optional(doc, "episode")) {
    r.expect_object(*ep, "/episode", {"max_steps", "on_done", "actions"});
    if (const json* m = Reader::optional(*ep, "max_steps")) {
      episode.max_steps = static_cast<int>(r.integer(*m, "/episode/max_steps", 1, EpisodeSettings::kMaxSteps));
    }
    if (const json* d = Reader::optional(*ep, "on_done")) {
      episode.on_done =
          r.choice(*d, "/episode/on_done", {"stay", "vanish"}) == "vanish" ? OnDone::vanish : OnDone::stay;
    }
    if (const json* a = Reader::optional(*ep, "actions")) {
      episode.actions = r.choice(*a, "/episode/actions", {"paper", "with_stay"}) == "with_stay" ? ActionSet::with_stay
                                                                                                : ActionSet::paper;
    }
  }
  Horizons horizons;
  ShieldSpec shield;
  if (const json* sh = Reader::optional(doc, "shield")) {
    r.expect_object(*sh, "/shield", {"k_stat", "k_dyna", "parked", "rule"});
    if (const json* k = Reader::optional(*sh, "k_stat"))
      horizons.stat = static_cast<int>(r.integer(*k, "/shield/k_stat", 1, Horizons::kMax));
    if (const json* k = Reader::optional(*sh, "k_dyna"))
      horizons.dyna = static_cast<int>(r.integer(*k, "/shield/k_dyna", 1, Horizons::kMax));
    if (const json* p = Reader::optional(*sh, "parked"))
      shield.parked = *parked_from_string(r.choice(*p, "/shield/parked", {"static", "mobile"}));
    if (const json* p = Reader::optional(*sh, "rule"))
      shield.rule = *rule_from_string(r.choice(*p, "/shield/rule", {"paper", "precedence"}));
  }

  // Semantic errors come out of the Scenario constructor with pointers; name
  // the file (or the .scen line) they belong to.
  Locator in_file = locate ? locate : Locator([file](const std::string& pointer) {
    return SourceLocation{file, pointer, 0, 0};
  });
  return Scenario(std::move(name), std::move(map.grid), std::move(agents), std::move(coins), rewards, episode, horizons,
                  shield, std::move(map.source), in_file);
}

Scenario fleet_scenario(const FleetSpec& spec) {
  const std::string map_file = spec.map.string();
  json doc = {{"format", kScenarioFormat},
              {"name", spec.name.empty() ? spec.map.stem().string() + "-" + std::to_string(spec.count) : spec.name},
              {"map", {{"file", std::filesystem::absolute(spec.map).string()}}},
              {"episode", {{"max_steps", spec.max_steps}}}};
  if (!spec.scen.empty()) {
    const std::string scen_file = spec.scen.string();
    const auto entries = read_movingai_scen(spec.scen);
    if (entries.size() < spec.count) {
      throw Error(
          errc::scen_too_short, {scen_file, {}, 0, 0},
          "has " + std::to_string(entries.size()) + " agents; " + std::to_string(spec.count) + " were asked for");
    }
    doc["agents_from"] = {{"scen", std::filesystem::absolute(spec.scen).string()},
                          {"count", spec.count},
                          {"sensing_range", spec.sensing_range}};
  } else {
    const Grid grid = read_movingai_map(spec.map);
    const auto entries = generate_scen(grid, spec.map.filename().string(), spec.count, spec.seed);
    json agents = json::array();
    for (std::size_t i = 0; i < entries.size(); ++i) {
      agents.push_back({{"name", "a" + std::to_string(i)},
                        {"start", {entries[i].start.x, entries[i].start.y}},
                        {"goal", {entries[i].goal.x, entries[i].goal.y}},
                        {"sensing_range", spec.sensing_range}});
    }
    doc["agents"] = std::move(agents);
  }
  // The map and .scen are named by absolute path; errors about them name
  // those files, and the rest can only be about the options.
  return parse_scenario(doc.dump(), "<command line>", std::filesystem::current_path(), {});
}

Scenario load_scenario(const std::filesystem::path& file, const MapSearchPath& search) {
  const std::string text = read_input_file(file);
  return parse_scenario(text, file.string(), file.parent_path(), search);
}

nlohmann::ordered_json scenario_to_json(const Scenario& s, MapStyle style) {
  using oj = nlohmann::ordered_json;
  const Grid& g = s.grid();
  auto xy = [&](Cell c) {
    const Coord p = g.coord(c);
    return oj::array({p.x, p.y});
  };
  oj out;
  out["format"] = kScenarioFormat;
  out["name"] = s.name();
  if (style == MapStyle::as_loaded && !s.map_source().file.empty()) {
    out["map"] = {{s.map_source().floorplan ? "floorplan" : "file", s.map_source().file}};
  } else {
    out["map"] = {{"rows", g.to_rows()}};
  }
  oj agents = oj::array();
  for (const auto& a : s.agents()) {
    oj j;
    j["name"] = a.name;
    j["start"] = xy(a.start);
    if (const auto* goal = std::get_if<GoalTask>(&a.task)) {
      j["goal"] = xy(goal->goal);
    } else {
      j["coins"] = std::get<CoinTask>(a.task).colour;
    }
    j["sensing_range"] = a.sensing_range;
    j["motion"] = a.motion.name();
    j["shielded"] = a.shielded;
    agents.push_back(std::move(j));
  }
  out["agents"] = std::move(agents);
  oj coins = oj::array();
  for (const auto& c : s.coins()) coins.push_back({{"at", xy(c.cell)}, {"color", c.colour}});
  out["coins"] = std::move(coins);
  const Rewards& r = s.rewards();
  out["rewards"] = {{"goal", r.goal},           {"coin", r.coin},         {"step", r.step},
                    {"collision", r.collision}, {"obstacle", r.obstacle}, {"wrong_coin", r.wrong_coin}};
  out["episode"] = {{"max_steps", s.episode().max_steps},
                    {"on_done", to_string(s.episode().on_done)},
                    {"actions", to_string(s.episode().actions)}};
  out["shield"] = {{"k_stat", s.horizons().stat},
                   {"k_dyna", s.horizons().dyna},
                   {"parked", to_string(s.shield().parked)},
                   {"rule", to_string(s.shield().rule)}};
  return out;
}

std::string save_scenario_text(const Scenario& scenario, MapStyle style) {
  return scenario_to_json(scenario, style).dump(2) + "\n";
}

std::string canonical_scenario_text(const Scenario& scenario) {
  // nlohmann::json (not ordered_json) keeps object keys sorted.
  const json sorted = json::parse(scenario_to_json(scenario, MapStyle::inline_rows).dump());
  return sorted.dump();
}

void set_floorplan_loader(FloorplanLoader loader) {
  floorplan_loader() = std::move(loader);
}

}  // namespace pshield
