#pragma once
// Motion models of docs/semantics.md: the actions an agent has, where each one
// takes it (T_i), its one-step reach R_i(1 | p), and its step metric (used for
// sensing). 4-connected is the default, 8-connected an option; a new model is
// one more row in the table behind MotionModel.

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "pshield/models/grid.hpp"

namespace pshield {

enum class Action : std::uint8_t { stay, up, down, left, right, up_left, up_right, down_left, down_right };

inline constexpr std::size_t kActionCount = 9;

struct Delta {
  int dx = 0;
  int dy = 0;
};

// Defined here (not in motion.cpp) so that the planners' inner loops inline
// it: the same table, so the same values.
[[nodiscard]] inline Delta delta(Action a) noexcept {
  constexpr Delta kDeltas[kActionCount]{{0, 0}, {0, -1}, {0, 1}, {-1, 0}, {1, 0}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
  return kDeltas[static_cast<std::size_t>(a)];
}
[[nodiscard]] std::string_view to_string(Action a) noexcept;
[[nodiscard]] std::optional<Action> action_from_string(std::string_view name) noexcept;

class MotionModel {
 public:
  enum class Kind : std::uint8_t { four_connected, eight_connected };

  constexpr MotionModel() noexcept = default;  // 4-connected
  constexpr explicit MotionModel(Kind kind) noexcept : kind_(kind) {}

  [[nodiscard]] static std::optional<MotionModel> from_name(std::string_view name) noexcept;
  // The names accepted by from_name, for error messages and docs.
  [[nodiscard]] static std::span<const std::string_view> names() noexcept;

  [[nodiscard]] Kind kind() const noexcept { return kind_; }
  [[nodiscard]] std::string_view name() const noexcept;

  // The unit moves: the paper's A_i, without stay (inline, like step).
  [[nodiscard]] std::span<const Action> moves() const noexcept {
    static constexpr Action kFour[]{Action::up, Action::down, Action::left, Action::right};
    static constexpr Action kEight[]{Action::up,      Action::down,     Action::left,      Action::right,
                                     Action::up_left, Action::up_right, Action::down_left, Action::down_right};
    if (kind_ == Kind::eight_connected) return kEight;
    return kFour;
  }
  // The actions a policy chooses among (its Q-table's columns, in order): the
  // moves, then stay when `with_stay` (docs/semantics.md, "Actions").
  [[nodiscard]] std::span<const Action> policy_actions(bool with_stay) const noexcept;

  // T_i(p, a) when the move is possible: the target is on the map and free,
  // and a diagonal move does not cut a blocked corner (both orthogonal
  // neighbours it passes must be free). nullopt otherwise. stay always
  // returns p. Inline: every planner and the shield call it in their inner
  // loops.
  [[nodiscard]] std::optional<Cell> step(const Grid& grid, Cell from, Action a) const noexcept {
    if (a == Action::stay) return from;
    return step(grid, grid.coord(from), a);
  }
  // The same from the coordinates of the cell (\pre grid.on_map(p)): inner
  // loops that try every move of one cell convert it once.
  [[nodiscard]] std::optional<Cell> step(const Grid& grid, Coord p, Action a) const noexcept {
    if (a == Action::stay) return grid.index(p);
    const Delta d = delta(a);
    if (kind_ == Kind::four_connected && d.dx != 0 && d.dy != 0) return std::nullopt;
    const Coord t{p.x + d.dx, p.y + d.dy};
    if (!grid.is_free(t)) return std::nullopt;
    if (d.dx != 0 && d.dy != 0 && (!grid.is_free(Coord{p.x + d.dx, p.y}) || !grid.is_free(Coord{p.x, p.y + d.dy}))) {
      return std::nullopt;
    }
    return grid.index(t);
  }

  // R_i(1 | p): p itself, then every possible move target, in moves() order.
  [[nodiscard]] std::vector<Cell> one_step_reach(const Grid& grid, Cell from) const;

  // The step metric: Manhattan (4-connected), Chebyshev (8-connected).
  [[nodiscard]] std::int64_t distance(Coord a, Coord b) const noexcept {
    const std::int64_t dx = std::llabs(a.x - b.x);
    const std::int64_t dy = std::llabs(a.y - b.y);
    return kind_ == Kind::eight_connected ? std::max(dx, dy) : dx + dy;
  }

  friend bool operator==(MotionModel, MotionModel) = default;

 private:
  Kind kind_ = Kind::four_connected;
};

// Connected components of the free cells under a motion model's moves (all
// moves are reversible, so reachability is symmetric). label[c] is the
// component of free cell c, kNoComponent for a blocked cell.
struct Components {
  static constexpr std::uint32_t kNoComponent = UINT32_MAX;
  std::vector<std::uint32_t> label;
  std::uint32_t count = 0;

  [[nodiscard]] bool connected(Cell a, Cell b) const noexcept {
    return label[a] != kNoComponent && label[a] == label[b];
  }
};

// closed: when given (one entry per cell), the cells with a nonzero entry
// are left out as well, as if blocked (they get kNoComponent and no path
// passes them); whether a move is possible is still the map's alone, so a
// diagonal move may pass beside a closed cell.
[[nodiscard]] Components connected_components(const Grid& grid, MotionModel motion,
                                              std::span<const std::uint8_t> closed = {});

// Shortest-path distances (in moves) from one free cell; -1 where unreachable.
[[nodiscard]] std::vector<std::int32_t> bfs_distances(const Grid& grid, MotionModel motion, Cell from);

}  // namespace pshield
