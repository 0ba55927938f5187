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

// The <svg> element alone (no XML declaration), as render_svg draws it.
[[nodiscard]] std::string svg_element(const RenderInput& in, const SvgOptions& options);

}  // namespace pshield::render

namespace pshield::render::assets {
// render/assets/replay.js and replay.css, embedded at configure time
// (src/assets.cpp.in).
extern const std::string_view replay_js;
extern const std::string_view replay_css;
}  // namespace pshield::render::assets
