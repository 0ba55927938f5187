#pragma once
// Helpers shared by the render translation units (not installed).

#include <string>
#include <string_view>
#include <vector>

#include "pshield/render/render.hpp"

namespace pshield::render {

// A number in user units, rounded to a thousandth: integers without a
// point, others in the shortest fixed form.
[[nodiscard]] std::string num(double v);
[[nodiscard]] std::string xml_escape(std::string_view s);

// Where the agents are drawn: the trace's first frame, else the
// counterexample's, else the scenario's starts.
[[nodiscard]] std::vector<Coord> shown_positions(const RenderInput& in);
// The frames `SvgOptions::step` indexes (the trace's, else the
// counterexample's); null when there are none.
[[nodiscard]] const std::vector<Frame>* step_frames(const RenderInput& in);

// The map's <svg id="map"> element alone (no XML declaration), placed at
// (x, y) pixels when nested in a decorated picture.
[[nodiscard]] std::string svg_element(const RenderInput& in, const SvgOptions& options, std::int64_t x = 0,
                                      std::int64_t y = 0);

}  // namespace pshield::render

namespace pshield::render::assets {
// render/assets/replay.js and replay.css, embedded at configure time
// (src/assets.cpp.in).
extern const std::string_view replay_js;
extern const std::string_view replay_css;
}  // namespace pshield::render::assets
