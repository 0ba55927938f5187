#pragma once
// The map of docs/semantics.md: a width x height rectangle of free and blocked
// cells, coordinates [x, y] with [0, 0] the top-left cell, cell index
// y * width + x. Off-map is blocked.

#include <compare>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pshield {

using Cell = std::uint32_t;

struct Coord {
  std::int64_t x = 0;
  std::int64_t y = 0;
  friend auto operator<=>(const Coord&, const Coord&) = default;
};

[[nodiscard]] std::string to_string(Coord c);  // "[x, y]"

class Grid {
 public:
  // Limits that keep a declared-but-absent map from costing memory and keep
  // every cell index inside Cell.
  static constexpr std::int64_t kMaxSide = 1 << 15;
  static constexpr std::int64_t kMaxCells = std::int64_t{1} << 26;

  // blocked[i] != 0 marks cell i blocked. Throws pshield::Error
  // (pshield.map.E001 / E004) on an empty or oversized map; a Grid is valid
  // once constructed.
  Grid(std::int64_t width, std::int64_t height, std::vector<std::uint8_t> blocked);

  [[nodiscard]] std::int64_t width() const noexcept { return width_; }
  [[nodiscard]] std::int64_t height() const noexcept { return height_; }
  [[nodiscard]] std::size_t cell_count() const noexcept { return blocked_.size(); }
  [[nodiscard]] std::size_t free_count() const noexcept { return free_count_; }

  [[nodiscard]] bool on_map(Coord c) const noexcept { return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_; }
  // \pre on_map(c)
  [[nodiscard]] Cell index(Coord c) const noexcept { return static_cast<Cell>(c.y * width_ + c.x); }
  [[nodiscard]] Coord coord(Cell cell) const noexcept {
    return {static_cast<std::int64_t>(cell) % width_, static_cast<std::int64_t>(cell) / width_};
  }
  [[nodiscard]] bool is_free(Cell cell) const noexcept { return cell < blocked_.size() && blocked_[cell] == 0; }
  [[nodiscard]] bool is_free(Coord c) const noexcept { return on_map(c) && blocked_[index(c)] == 0; }

  // Rows in MovingAI letters: '.' free, '@' blocked.
  [[nodiscard]] std::vector<std::string> to_rows() const;

  friend bool operator==(const Grid&, const Grid&) = default;

 private:
  std::int64_t width_;
  std::int64_t height_;
  std::vector<std::uint8_t> blocked_;
  std::size_t free_count_ = 0;
};

// The character legend shared by MovingAI maps and inline rows.
[[nodiscard]] constexpr bool is_free_glyph(char c) noexcept {
  return c == '.' || c == 'G' || c == 'S';
}
[[nodiscard]] constexpr bool is_blocked_glyph(char c) noexcept {
  return c == '#' || c == '@' || c == 'O' || c == 'T' || c == 'W';
}

}  // namespace pshield
