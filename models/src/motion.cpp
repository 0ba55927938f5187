#include "pshield/models/motion.hpp"

#include <array>
#include <cstdlib>
#include <deque>

namespace pshield {

namespace {
constexpr std::array<std::string_view, kActionCount> kActionNames{
    "stay", "up", "down", "left", "right", "up_left", "up_right", "down_left", "down_right"};
constexpr std::array<Action, 5> kFourMovesStay{Action::up, Action::down, Action::left, Action::right, Action::stay};
constexpr std::array<Action, 9> kEightMovesStay{Action::up,        Action::down,       Action::left,
                                                Action::right,     Action::up_left,    Action::up_right,
                                                Action::down_left, Action::down_right, Action::stay};
constexpr std::array<std::string_view, 2> kModelNames{"4-connected", "8-connected"};
}  // namespace

std::string_view to_string(Action a) noexcept {
  return kActionNames[static_cast<std::size_t>(a)];
}

std::optional<Action> action_from_string(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kActionNames.size(); ++i) {
    if (kActionNames[i] == name) return static_cast<Action>(i);
  }
  return std::nullopt;
}

std::optional<MotionModel> MotionModel::from_name(std::string_view name) noexcept {
  if (name == kModelNames[0]) return MotionModel(Kind::four_connected);
  if (name == kModelNames[1]) return MotionModel(Kind::eight_connected);
  return std::nullopt;
}

std::span<const std::string_view> MotionModel::names() noexcept {
  return kModelNames;
}

std::string_view MotionModel::name() const noexcept {
  return kModelNames[static_cast<std::size_t>(kind_)];
}

std::span<const Action> MotionModel::policy_actions(bool with_stay) const noexcept {
  if (!with_stay) return moves();
  if (kind_ == Kind::eight_connected) return kEightMovesStay;
  return kFourMovesStay;
}

std::vector<Cell> MotionModel::one_step_reach(const Grid& grid, Cell from) const {
  std::vector<Cell> out;
  out.reserve(moves().size() + 1);
  out.push_back(from);
  for (Action a : moves()) {
    if (auto t = step(grid, from, a)) out.push_back(*t);
  }
  return out;
}

Components connected_components(const Grid& grid, MotionModel motion, std::span<const std::uint8_t> closed) {
  Components comp;
  comp.label.assign(grid.cell_count(), Components::kNoComponent);
  auto open = [&](Cell c) { return closed.empty() || closed[c] == 0; };
  std::vector<Cell> stack;
  for (Cell seed = 0; seed < grid.cell_count(); ++seed) {
    if (!grid.is_free(seed) || !open(seed) || comp.label[seed] != Components::kNoComponent) continue;
    const std::uint32_t id = comp.count++;
    comp.label[seed] = id;
    stack.push_back(seed);
    while (!stack.empty()) {
      const Cell c = stack.back();
      stack.pop_back();
      for (Action a : motion.moves()) {
        auto t = motion.step(grid, c, a);
        if (t && open(*t) && comp.label[*t] == Components::kNoComponent) {
          comp.label[*t] = id;
          stack.push_back(*t);
        }
      }
    }
  }
  return comp;
}

std::vector<std::int32_t> bfs_distances(const Grid& grid, MotionModel motion, Cell from) {
  std::vector<std::int32_t> dist(grid.cell_count(), -1);
  if (!grid.is_free(from)) return dist;
  std::deque<Cell> queue{from};
  dist[from] = 0;
  while (!queue.empty()) {
    const Cell c = queue.front();
    queue.pop_front();
    for (Action a : motion.moves()) {
      auto t = motion.step(grid, c, a);
      if (t && dist[*t] < 0) {
        dist[*t] = dist[c] + 1;
        queue.push_back(*t);
      }
    }
  }
  return dist;
}

}  // namespace pshield
