#include "pshield/models/grid.hpp"

#include <algorithm>

#include "pshield/models/error.hpp"

namespace pshield {

std::string to_string(Coord c) {
  return "[" + std::to_string(c.x) + ", " + std::to_string(c.y) + "]";
}

Grid::Grid(std::int64_t width, std::int64_t height, std::vector<std::uint8_t> blocked)
    : width_(width), height_(height), blocked_(std::move(blocked)) {
  if (width <= 0 || height <= 0) {
    throw Error(errc::map_empty, {},
                "the map has " + std::to_string(std::max<std::int64_t>(height, 0)) + " rows and " +
                    std::to_string(std::max<std::int64_t>(width, 0)) + " columns; it needs at least one cell");
  }
  if (width > kMaxSide || height > kMaxSide || width * height > kMaxCells) {
    throw Error(errc::map_too_large, {},
                std::to_string(width) + " x " + std::to_string(height) + " exceeds the limit of " +
                    std::to_string(kMaxSide) + " per side and " + std::to_string(kMaxCells) + " cells");
  }
  if (static_cast<std::int64_t>(blocked_.size()) != width * height) {
    throw Error(errc::map_height, {},
                "cell data does not match " + std::to_string(width) + " x " + std::to_string(height));
  }
  free_count_ = static_cast<std::size_t>(std::count(blocked_.begin(), blocked_.end(), std::uint8_t{0}));
}

std::vector<std::string> Grid::to_rows() const {
  std::vector<std::string> rows(static_cast<std::size_t>(height_), std::string(static_cast<std::size_t>(width_), '.'));
  for (std::size_t i = 0; i < blocked_.size(); ++i) {
    if (blocked_[i] != 0) {
      rows[i / static_cast<std::size_t>(width_)][i % static_cast<std::size_t>(width_)] = '@';
    }
  }
  return rows;
}

}  // namespace pshield
