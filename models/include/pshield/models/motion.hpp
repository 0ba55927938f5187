#pragma once
// Motion models of docs/semantics.md: the actions an agent has, where each one
// takes it (T_i), its one-step reach R_i(1 | p), and its step metric (used for
// sensing). 4-connected is the default, 8-connected an option; a new model is
// one more row in the table behind MotionModel.

#include <cstdint>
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

[[nodiscard]] Delta delta(Action a) noexcept;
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

  // The unit moves: the paper's A_i, without stay.
  [[nodiscard]] std::span<const Action> moves() const noexcept;
  // The actions a policy chooses among (its Q-table's columns, in order): the
  // moves, then stay when `with_stay` (docs/semantics.md, "Actions").
  [[nodiscard]] std::span<const Action> policy_actions(bool with_stay) const noexcept;

  // T_i(p, a) when the move is possible: the target is on the map and free,
  // and a diagonal move does not cut a blocked corner (both orthogonal
  // neighbours it passes must be free). nullopt otherwise. stay always
  // returns p.
  [[nodiscard]] std::optional<Cell> step(const Grid& grid, Cell from, Action a) const noexcept;

  // R_i(1 | p): p itself, then every possible move target, in moves() order.
  [[nodiscard]] std::vector<Cell> one_step_reach(const Grid& grid, Cell from) const;

  // The step metric: Manhattan (4-connected), Chebyshev (8-connected).
  [[nodiscard]] std::int64_t distance(Coord a, Coord b) const noexcept;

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

[[nodiscard]] Components connected_components(const Grid& grid, MotionModel motion);

// Shortest-path distances (in moves) from one free cell; -1 where unreachable.
[[nodiscard]] std::vector<std::int32_t> bfs_distances(const Grid& grid, MotionModel motion, Cell from);

}  // namespace pshield
