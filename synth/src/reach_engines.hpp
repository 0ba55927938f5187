#pragma once
// The GraphBLAS and Boost.Graph reach engines, each in its own translation
// unit so that their headers stay out of the rest of the build.

#include <cstdint>
#include <utility>
#include <vector>

#include "pshield/models/grid.hpp"
#include "pshield/models/motion.hpp"

namespace pshield::detail {

using Ball = std::vector<std::pair<std::uint16_t, Cell>>;  // (depth, cell)

[[nodiscard]] std::vector<Ball> graphblas_balls(const Grid& grid, MotionModel motion, int horizon);
[[nodiscard]] std::vector<Ball> boost_graph_balls(const Grid& grid, MotionModel motion, int horizon);

}  // namespace pshield::detail
