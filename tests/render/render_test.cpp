// render/: wall runs, the SVG's agents, paths, counterexample and heatmap,
// PNG output, the replay page's embedded data, and bad traces and
// certificates.

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "pshield/models/scenario_io.hpp"
#include "pshield/render/render.hpp"
#include "test_support.hpp"

namespace pshield {
namespace {

// Options drawing at `px` pixels per cell, everything else the default.
render::SvgOptions at_px(int px) {
  render::SvgOptions o;
  o.cell_px = px;
  return o;
}

using nlohmann::json;

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

Scenario scenario_from(const std::string& text) {
  return parse_scenario(text, "test.json", ".");
}

// A corridor with walls touching both sides and a one-cell pillar, so that
// runs start at x = 0, end at x = width - 1 and have length 1.
const char* const kCorridor = R"({
  "format": "pshield-scenario/1", "name": "corridor",
  "map": {"rows": ["########", "#......#", "#.#....#", "#......#", "##.#####"]},
  "agents": [
    {"name": "a", "start": [1, 1], "goal": [6, 3]},
    {"name": "b", "start": [6, 1], "goal": [1, 3]},
    {"name": "c", "start": [3, 2], "goal": [2, 4]}
  ]
})";

// The value of one attribute of every element whose tag starts with
// `prefix` (e.g. "<g class=\"agent\""), in document order. Plain string
// search: the documents are ours and regular (and std::regex recurses too
// deep on a long path).
std::vector<std::string> attribute_values(const std::string& doc, const std::string& prefix,
                                          const std::string& attribute) {
  std::vector<std::string> out;
  for (auto at = doc.find(prefix); at != std::string::npos; at = doc.find(prefix, at + 1)) {
    const std::string tag = doc.substr(at, doc.find('>', at) - at);
    const std::string key = " " + attribute + "=\"";
    const auto k = tag.find(key);
    if (k == std::string::npos) continue;
    const auto v = k + key.size();
    out.push_back(tag.substr(v, tag.find('"', v) - v));
  }
  return out;
}

// The cells covered by an SVG path made of "Mx yhLv1h-Lz" subpaths.
std::set<Coord> cells_of_wall_path(const std::string& d) {
  std::set<Coord> cells;
  std::istringstream in(d);
  char m = 0;
  char h = 0;
  char v = 0;
  char h2 = 0;
  char z = 0;
  std::int64_t x = 0;
  std::int64_t y = 0;
  std::int64_t len = 0;
  std::int64_t one = 0;
  std::int64_t back = 0;
  while (in >> m >> x >> y >> h >> len >> v >> one >> h2 >> back >> z) {
    EXPECT_TRUE(m == 'M' && h == 'h' && v == 'v' && one == 1 && h2 == 'h' && z == 'z') << "not a run: " << d;
    EXPECT_EQ(back, -len) << "a run that does not close on itself";
    for (std::int64_t k = 0; k < len; ++k) EXPECT_TRUE(cells.insert({x + k, y}).second) << "runs overlap";
  }
  EXPECT_TRUE(in.eof()) << "the walls path holds something other than runs";
  return cells;
}

std::set<Coord> blocked_cells(const Grid& g) {
  std::set<Coord> out;
  for (std::int64_t y = 0; y < g.height(); ++y) {
    for (std::int64_t x = 0; x < g.width(); ++x) {
      if (!g.is_free(Coord{x, y})) out.insert({x, y});
    }
  }
  return out;
}

std::string walls_d(const std::string& svg) {
  const auto d = attribute_values(svg, "<path id=\"walls\"", "d");
  return d.size() == 1 ? d[0] : std::string("<no single walls path>");
}

TEST(WallRuns, CoverExactlyTheWallCells) {
  const Scenario sc = scenario_from(kCorridor);
  const auto runs = render::wall_runs(sc.grid());
  // Row 0 is one run of 8, row 2 has [0], [2] and [7], row 4 has [0, 1] and [3, 7].
  EXPECT_EQ(runs.front(), (render::WallRun{0, 0, 8}));
  EXPECT_EQ(runs.back(), (render::WallRun{4, 3, 5}));
  EXPECT_EQ(runs.size(), 1u + 2 + 3 + 2 + 2);
  render::RenderInput in;
  in.scenario = &sc;
  const std::string svg = render::render_svg(in);
  EXPECT_EQ(cells_of_wall_path(walls_d(svg)), blocked_cells(sc.grid()));
}

RC_GTEST_PROP(WallRuns, AreMaximalAndCoverExactlyTheWallsOfAnyMap, ()) {
  const auto w = *rc::gen::inRange<std::int64_t>(1, 24);
  const auto h = *rc::gen::inRange<std::int64_t>(1, 12);
  auto blocked = *rc::gen::container<std::vector<std::uint8_t>>(static_cast<std::size_t>(w * h),
                                                                rc::gen::inRange<std::uint8_t>(0, 2));
  blocked[0] = 0;
  const Grid g(w, h, blocked);
  std::set<Coord> covered;
  for (const auto& r : render::wall_runs(g)) {
    RC_ASSERT(r.length >= 1);
    // Maximal: the cells just left and right of a run are free or off the map.
    RC_ASSERT(g.is_free(Coord{r.x - 1, r.y}) || r.x == 0);
    RC_ASSERT(g.is_free(Coord{r.x + r.length, r.y}) || r.x + r.length == w);
    for (std::int64_t k = 0; k < r.length; ++k) RC_ASSERT(covered.insert({r.x + k, r.y}).second);
  }
  RC_ASSERT(covered == blocked_cells(g));
}

TEST(Svg, OneTriangleAndOneGoalPerAgentWhereTheScenarioSays) {
  const Scenario sc = scenario_from(kCorridor);
  render::RenderInput in;
  in.scenario = &sc;
  const std::string svg = render::render_svg(in);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_EQ(attribute_values(svg, "<polygon class=\"agent-shape\"", "points").size(), 3u);
  EXPECT_EQ(attribute_values(svg, "<rect class=\"goal\"", "x").size(), 3u);
  const auto xs = attribute_values(svg, "<g class=\"agent\"", "data-x");
  const auto ys = attribute_values(svg, "<g class=\"agent\"", "data-y");
  ASSERT_EQ(xs.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const Coord start = sc.grid().coord(sc.agents()[i].start);
    EXPECT_EQ(xs[i], std::to_string(start.x));
    EXPECT_EQ(ys[i], std::to_string(start.y));
  }
  // 48 px per cell here: grid lines; the pixel size is the map's times that.
  EXPECT_NE(svg.find("id=\"grid-lines\""), std::string::npos);
  EXPECT_NE(svg.find("width=\"384\" height=\"240\" viewBox=\"0 0 8 5\""), std::string::npos);
}

TEST(Svg, NoGridLinesOnSmallCells) {
  const Scenario sc = scenario_from(kCorridor);
  render::RenderInput in;
  in.scenario = &sc;
  EXPECT_EQ(render::render_svg(in, at_px(6)).find("grid-lines"), std::string::npos);
}

TEST(Colours, GymMultigridPaletteThenDistinctHues) {
  EXPECT_EQ(render::agent_colour(0), "#ff0000");
  EXPECT_EQ(render::agent_colour(1), "#00ff00");
  EXPECT_EQ(render::agent_colour(2), "#0000ff");
  EXPECT_EQ(render::agent_colour(5), "#646464");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < 200; ++i) {
    const std::string c = render::agent_colour(i);
    EXPECT_TRUE(c.size() == 7 && c[0] == '#' && c.find_first_not_of("0123456789abcdef", 1) == std::string::npos) << c;
    seen.insert(c);
  }
  EXPECT_EQ(seen.size(), 200u);
}

// A three-step trace of the corridor: a and b walk towards each other, the
// shield stops b once, c stays.
json corridor_trace() {
  return json::parse(R"({
    "format": "pshield-trace/1", "scenario": "corridor", "controller": "greedy", "seed": 3,
    "agents": ["a", "b", "c"],
    "steps": [
      {"t": 0, "positions": [[1, 1], [6, 1], [3, 2]], "proposals": ["right", "left", "stay"],
       "actions": ["right", "left", "stay"], "rewards": [-1, -1, -1], "events": []},
      {"t": 1, "positions": [[2, 1], [5, 1], [3, 2]], "proposals": ["right", "left", "stay"],
       "actions": ["right", "stay", "stay"], "rewards": [-1, -1, -1],
       "events": [{"kind": "shield_intervention", "agent": "b", "cell": [5, 1]}]},
      {"t": 2, "positions": [[3, 1], [5, 1], [3, 2]], "proposals": ["down", "left", "stay"],
       "actions": ["stay", "left", "stay"], "rewards": [-1, -1, -1], "events": []}
    ],
    "final_positions": [[3, 1], [4, 1], [3, 2]], "return": -9, "episode_steps": null
  })");
}

TEST(Svg, PathPointsAreTheTracePositions) {
  const Scenario sc = scenario_from(kCorridor);
  const json tj = corridor_trace();
  const render::Trace trace = render::parse_trace(tj, "t.json", sc);
  ASSERT_EQ(trace.frames.size(), 4u);
  render::RenderInput in;
  in.scenario = &sc;
  in.trace = &trace;
  const std::string svg = render::render_svg(in);
  const auto points = attribute_values(svg, "<polyline class=\"path\"", "points");
  ASSERT_EQ(points.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    // The cell centres of every position in time order, a repeated cell once.
    std::vector<json> cells;
    for (const auto& s : tj["steps"]) cells.push_back(s["positions"][i]);
    cells.push_back(tj["final_positions"][i]);
    std::string want;
    for (std::size_t t = 0; t < cells.size(); ++t) {
      if (t > 0 && cells[t] == cells[t - 1]) continue;
      if (!want.empty()) want += ' ';
      want += std::to_string(cells[t][0].get<int>()) + ".5," + std::to_string(cells[t][1].get<int>()) + ".5";
    }
    EXPECT_EQ(points[i], want) << "agent " << i;
  }
}

TEST(Heatmap, VisitsCountEveryAgentAtEveryTimeStep) {
  const Scenario sc = scenario_from(kCorridor);
  const render::Trace trace = render::parse_trace(corridor_trace(), "t.json", sc);
  const render::CellCounts counts = render::visit_counts(sc.grid(), trace);
  std::uint64_t total = 0;
  for (auto n : counts.count) total += n;
  EXPECT_EQ(total, 4u * 3u);
  EXPECT_EQ(counts.count[sc.grid().index({3, 2})], 4u);  // c never moves
  EXPECT_EQ(counts.count[sc.grid().index({5, 1})], 2u);
  EXPECT_EQ(counts.max, 4u);
  render::RenderInput in;
  in.scenario = &sc;
  in.trace = &trace;
  in.heatmap = render::Heatmap::visits;
  in.counts = &counts;
  const std::string svg = render::render_svg(in);
  const auto n = attribute_values(svg, "<rect x=", "data-count");
  std::uint64_t drawn = 0;
  for (const auto& s : n) drawn += std::stoull(s);
  EXPECT_EQ(drawn, total);
}

TEST(Heatmap, WinningCountsTheJointStatesPerCell) {
  const Scenario sc =
      load_scenario(std::filesystem::path(PSHIELD_TEST_DATA_DIR) / "good" / "blind_agents_two_apart_collide.json");
  const render::CellCounts counts = render::winning_counts(sc, 1000);
  std::uint64_t total = 0;
  for (auto n : counts.count) total += n;
  EXPECT_GT(total, 0u);
  EXPECT_EQ(total % 2, 0u);  // two agents per joint state, both always on the grid
  test::expect_error([&] { (void)render::winning_counts(sc, 1); }, errc::verify_budget);
}

TEST(Trace, BadTracesNameTheField) {
  const Scenario sc = scenario_from(kCorridor);
  auto bad = [&](const std::function<void(json&)>& edit, const std::string& pointer) {
    json j = corridor_trace();
    edit(j);
    const std::string what =
        test::expect_error([&] { (void)render::parse_trace(j, "t.json", sc); }, errc::trace_malformed);
    EXPECT_NE(what.find("t.json: " + pointer + ":"), std::string::npos) << what;
  };
  bad([](json& j) { j["format"] = "pshield-trace/2"; }, "/format");
  bad([](json& j) { j["scenario"] = "other"; }, "/scenario");
  bad([](json& j) { j["agents"].erase(2); }, "/agents");
  bad([](json& j) { j["agents"][1] = "z"; }, "/agents/1");
  bad([](json& j) { j["steps"][1]["positions"][2] = json::array({9, 2}); }, "/steps/1/positions/2");
  bad([](json& j) { j["steps"][0]["positions"][0] = "here"; }, "/steps/0/positions/0");
  bad([](json& j) { j["steps"][2]["actions"][1] = "jump"; }, "/steps/2/actions/1");
  bad([](json& j) { j["steps"][2].erase("proposals"); }, "/steps/2/proposals");
  bad([](json& j) { j.erase("final_positions"); }, "/final_positions");
  bad([](json& j) { j["steps"][1]["events"][0]["cell"] = json::array({-1, 0}); }, "/steps/1/events/0/cell");
  test::expect_error([&] { (void)render::parse_trace(json::array(), "t.json", sc); }, errc::trace_malformed);
}

TEST(Trace, MalformedJsonFileIsASyntaxErrorNamingTheFile) {
  const Scenario sc = scenario_from(kCorridor);
  const auto file = std::filesystem::temp_directory_path() / "pshield_render_test_bad_trace.json";
  std::ofstream(file) << "{\"format\": \"pshield-trace/1\",";
  const std::string what = test::expect_error([&] { (void)render::load_trace(file, sc); }, errc::json_syntax);
  EXPECT_NE(what.find(file.string()), std::string::npos) << what;
  std::filesystem::remove(file);
  test::expect_error([&] { (void)render::load_trace(file, sc); }, errc::io_read);
}

json blind_certificate() {
  return json::parse(R"({
    "format": "pshield-certificate/1", "verdict": "violated", "method": "exhaustive",
    "scenario": {"name": "blind-agents-two-apart-collide", "agents": 2, "coins": 0},
    "counterexample": {
      "steps": [{"positions": [[1, 1], [3, 1]], "proposals": ["right", "left"], "actions": ["right", "left"]},
                {"positions": [[1, 1], [3, 1]]}],
      "violation": {"kind": "vertex_conflict", "step": 0, "agents": ["a", "b"], "cell": [2, 1],
                    "message": "agents \"a\" and \"b\" are both on [2, 1]"}}
  })");
}

TEST(Certificate, CounterexampleIsDrawnStepByStepWithTheViolationCell) {
  const Scenario sc =
      load_scenario(std::filesystem::path(PSHIELD_TEST_DATA_DIR) / "good" / "blind_agents_two_apart_collide.json");
  const render::CertificateView cert = render::parse_certificate(blind_certificate(), "c.cert", sc);
  ASSERT_EQ(cert.frames.size(), 2u);
  render::RenderInput in;
  in.scenario = &sc;
  in.certificate = &cert;
  const std::string svg = render::render_svg(in);
  EXPECT_EQ(attribute_values(svg, "<polyline class=\"cex-path\"", "points"),
            (std::vector<std::string>{"1.5,1.5 1.5,1.5", "3.5,1.5 3.5,1.5"}));
  EXPECT_NE(svg.find("<g id=\"violation\" data-x=\"2\" data-y=\"1\" data-kind=\"vertex_conflict\""), std::string::npos);
  EXPECT_NE(svg.find(">0,1</text>"), std::string::npos);                         // both steps
  EXPECT_EQ(attribute_values(svg, "<line class=\"attempt\"", "x2").size(), 2u);  // both moves
}

TEST(Certificate, BadCertificatesAreRejected) {
  const Scenario sc =
      load_scenario(std::filesystem::path(PSHIELD_TEST_DATA_DIR) / "good" / "blind_agents_two_apart_collide.json");
  auto bad = [&](const std::function<void(json&)>& edit, const std::string& pointer) {
    json j = blind_certificate();
    edit(j);
    const std::string what =
        test::expect_error([&] { (void)render::parse_certificate(j, "c.cert", sc); }, errc::cert_malformed);
    EXPECT_NE(what.find("c.cert: " + pointer + ":"), std::string::npos) << what;
  };
  bad([](json& j) { j["scenario"]["name"] = "exp1"; }, "/scenario/name");
  bad([](json& j) { j["verdict"] = "maybe"; }, "/verdict");
  bad([](json& j) { j["counterexample"]["steps"][1]["positions"].erase(1); }, "/counterexample/steps/1/positions");
  bad([](json& j) { j["counterexample"]["violation"]["step"] = 2; }, "/counterexample/violation/step");
  bad([](json& j) { j.erase("counterexample"); }, "/counterexample");
  // A certified certificate needs no counterexample and draws none.
  json ok = blind_certificate();
  ok["verdict"] = "certified";
  ok.erase("counterexample");
  EXPECT_TRUE(render::parse_certificate(ok, "c.cert", sc).frames.empty());
}

// Width and height from a PNG's IHDR chunk.
std::pair<std::uint32_t, std::uint32_t> png_size(const std::string& png) {
  auto be32 = [&](std::size_t at) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(png[at])) << 24 |
           static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 1])) << 16 |
           static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 2])) << 8 |
           static_cast<std::uint32_t>(static_cast<unsigned char>(png[at + 3]));
  };
  return {be32(16), be32(20)};
}

TEST(Png, HasTheMagicAndThePixelSize) {
  const Scenario sc = scenario_from(kCorridor);
  const render::Trace trace = render::parse_trace(corridor_trace(), "t.json", sc);
  render::RenderInput in;
  in.scenario = &sc;
  in.trace = &trace;
  for (int px : {0, 5, 31}) {
    const std::string png = render::render_png(in, at_px(px));
    ASSERT_GT(png.size(), 33u);
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_EQ(png.substr(12, 4), "IHDR");
    const render::PixelSize want = render::pixel_size(sc.grid(), at_px(px));
    EXPECT_EQ(png_size(png),
              std::make_pair(static_cast<std::uint32_t>(want.width), static_cast<std::uint32_t>(want.height)));
  }
  EXPECT_EQ(png_size(render::render_png(in, at_px(10))), std::make_pair(80u, 50u));
  test::expect_error([&] { (void)render::rasterise_png("<svg", {10, 10}); }, errc::render_png);
  test::expect_error([&] { (void)render::render_png(in, at_px(5000)); }, errc::render_png);
}

// With the axes and legend the picture grows around the map, and the PNG is
// rasterised at the picture's size; a step is checked against the frames.
TEST(Png, DecoratedPicturesHaveThePictureSize) {
  const Scenario sc = scenario_from(kCorridor);
  const render::Trace trace = render::parse_trace(corridor_trace(), "t.json", sc);
  render::RenderInput in;
  in.scenario = &sc;
  in.trace = &trace;
  render::SvgOptions o = at_px(10);
  o.decorations = true;
  const render::PixelSize map = render::pixel_size(sc.grid(), o);
  const render::PixelSize picture = render::picture_size(in, o);
  EXPECT_GT(picture.width, map.width);
  EXPECT_GT(picture.height, map.height);
  EXPECT_EQ(png_size(render::render_png(in, o)),
            std::make_pair(static_cast<std::uint32_t>(picture.width), static_cast<std::uint32_t>(picture.height)));
  EXPECT_EQ(render::step_count(in), trace.frames.size());
  o.step = trace.frames.size() - 1;
  render::check_step(in, o, "x.svg");
  o.step = trace.frames.size();
  test::expect_error([&] { render::check_step(in, o, "x.svg"); }, errc::render_output);
}

TEST(Gif, AnimationStepsAreEvenlySpacedWithTheEnds) {
  EXPECT_EQ(render::animation_steps(4, 300), (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_EQ(render::animation_steps(11, 3), (std::vector<std::size_t>{0, 5, 10}));
  EXPECT_EQ(render::animation_steps(10, 4), (std::vector<std::size_t>{0, 3, 6, 9}));
  EXPECT_EQ(render::animation_steps(7, 1), (std::vector<std::size_t>{6}));
  EXPECT_TRUE(render::animation_steps(0, 5).empty());
}

TEST(Png, ChangesWhenAWallDoes) {
  const Scenario sc = scenario_from(kCorridor);
  render::RenderInput in;
  in.scenario = &sc;
  // Decoding a PNG needs zlib; instead check that librsvg drew something
  // different for two maps that differ in one wall cell.
  const Scenario other = scenario_from(replace_all(kCorridor, "#.#....#", "#......#"));
  render::RenderInput in2;
  in2.scenario = &other;
  EXPECT_NE(render::render_png(in, at_px(4)), render::render_png(in2, at_px(4)));
}

// The JSON embedded in a replay page.
json embedded_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"replay-data\">";
  const auto a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  const auto b = html.find("</script>", a);
  return json::parse(html.substr(a + open.size(), b - a - open.size()));
}

TEST(Html, SelfContainedWithTheTraceEmbedded) {
  const Scenario sc = scenario_from(kCorridor);
  const render::Trace trace = render::parse_trace(corridor_trace(), "t.json", sc);
  render::RenderInput in;
  in.scenario = &sc;
  in.trace = &trace;
  const std::string html = render::render_html(in);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  // No network: nothing is loaded from anywhere (the SVG namespace URI is a name, not a fetch).
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("url(http"), std::string::npos);
  EXPECT_EQ(replace_all(html, "xmlns=\"http://www.w3.org/2000/svg\"", "").find("http"), std::string::npos);
  for (const char* id : {"id=\"play\"", "id=\"pause\"", "id=\"back\"", "id=\"forward\"", "id=\"slider\"", "id=\"step\"",
                         "id=\"agent-0\"", "id=\"agent-2\"", "id=\"row-1\"", "id=\"events\"", "window.pshieldReplay"}) {
    EXPECT_NE(html.find(id), std::string::npos) << id;
  }
  const json data = embedded_data(html);
  EXPECT_EQ(data["format"], "pshield-replay/1");
  const json& frames = data["sources"]["trace"]["frames"];
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(frames[1]["xy"], json::parse("[2, 1, 5, 1, 3, 2]"));
  // Proposals and actions as one digit per agent, indices into "actions".
  const json& names = data["actions"];
  EXPECT_EQ(names[frames[1]["p"].get<std::string>()[1] - '0'], "left");
  EXPECT_EQ(names[frames[1]["a"].get<std::string>()[1] - '0'], "stay");
  const json& e = frames[1]["e"][0];
  EXPECT_EQ(data["event_kinds"][e[0].get<std::size_t>()], "shield_intervention");
  EXPECT_EQ(e[1], 1);
  EXPECT_FALSE(frames[3].contains("p"));  // the final positions have no proposals
}

TEST(Html, NamesCannotCloseTheScript) {
  std::string text = kCorridor;
  text = replace_all(text, "\"name\": \"a\"", "\"name\": \"</script><b>x\"");
  const Scenario sc = scenario_from(text);
  render::RenderInput in;
  in.scenario = &sc;
  const std::string html = render::render_html(in);
  std::size_t closes = 0;
  for (auto at = html.find("</script>"); at != std::string::npos; at = html.find("</script>", at + 1)) ++closes;
  EXPECT_EQ(closes, 2u);  // the data and the program, nothing from the name
  EXPECT_EQ(embedded_data(html)["agents"][0]["name"], "</script><b>x");
  EXPECT_EQ(embedded_data(html)["sources"]["scenario"]["frames"].size(), 1u);
}

TEST(OutputFormat, FollowsTheExtension) {
  EXPECT_EQ(render::output_format_for("a/b.svg"), render::OutputFormat::svg);
  EXPECT_EQ(render::output_format_for("B.PNG"), render::OutputFormat::png);
  EXPECT_EQ(render::output_format_for("x.html"), render::OutputFormat::html);
  EXPECT_EQ(render::output_format_for("x.pdf"), std::nullopt);
  EXPECT_EQ(render::output_format_for("svg"), std::nullopt);
}

TEST(LargeMaps, BerlinWallsAreRunsNotCells) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  const Scenario sc =
      load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "movingai" / "berlin-200.json", MapSearchPath({dir}));
  render::RenderInput in;
  in.scenario = &sc;
  const std::string svg = render::render_svg(in);
  EXPECT_EQ(cells_of_wall_path(walls_d(svg)), blocked_cells(sc.grid()));
  EXPECT_LT(svg.size(), 400'000u);
  EXPECT_EQ(svg.find("<rect x="), std::string::npos);  // no cell-by-cell rectangles
  EXPECT_EQ(attribute_values(svg, "<polygon class=\"agent-shape\"", "points").size(), 200u);
}

}  // namespace
}  // namespace pshield
