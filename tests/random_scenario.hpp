#pragma once
// Random valid scenarios for RapidCheck properties, drawn through RapidCheck
// so that failures shrink and replay from the printed seed.

#include <rapidcheck.h>

#include <algorithm>

#include "pshield/models/motion.hpp"
#include "pshield/models/scenario.hpp"

namespace pshield::test {

struct RandomLimits {
  std::int64_t max_side = 10;
  std::size_t max_agents = 4;
  std::size_t max_coins = 3;
  int max_range = 5;
  bool all_shielded = false;
  bool allow_vanish = true;
  // Draw shield.rule too (default: the paper's rule, which some properties'
  // references model alone).
  bool any_rule = false;
};

// A random valid scenario: agents and coins on free cells of one component,
// tasks reachable by construction.
inline Scenario random_scenario(const RandomLimits& limits = {}) {
  const auto width = *rc::gen::inRange<std::int64_t>(1, limits.max_side + 1);
  const auto height = *rc::gen::inRange<std::int64_t>(1, limits.max_side + 1);
  const auto cells = static_cast<std::size_t>(width * height);
  auto blocked =
      *rc::gen::container<std::vector<std::uint8_t>>(cells, rc::gen::weightedElement<std::uint8_t>({{3, 0}, {1, 1}}));
  blocked[0] = 0;  // at least one free cell
  const Grid grid(width, height, blocked);
  const auto comp = connected_components(grid, MotionModel());
  std::vector<Cell> room;
  for (Cell c = 0; c < grid.cell_count(); ++c) {
    if (comp.connected(c, 0)) room.push_back(c);
  }
  // A random permutation of the room's cells, drawn through RapidCheck so
  // that it shrinks and replays from the seed.
  std::vector<std::size_t> order(room.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  for (std::size_t i = 0; i + 1 < order.size(); ++i) {
    std::swap(order[i], order[*rc::gen::inRange<std::size_t>(i, order.size())]);
  }
  const std::size_t n_agents = std::max<std::size_t>(1, std::min<std::size_t>(order.size() / 2, limits.max_agents));
  const std::size_t n_coins = std::min<std::size_t>(order.size() - n_agents, limits.max_coins);
  const auto palette = coin_palette();
  std::vector<Coin> coins;
  for (std::size_t k = 0; k < n_coins; ++k) {
    coins.push_back({room[order[n_agents + k]], std::string(palette[*rc::gen::inRange<std::size_t>(0, 3)])});
  }
  const bool vanish = limits.allow_vanish && *rc::gen::arbitrary<bool>();
  std::vector<AgentSpec> agents;
  std::vector<Cell> goals_used;
  for (std::size_t i = 0; i < n_agents; ++i) {
    AgentSpec a;
    a.name = "agent-" + std::to_string(i);
    a.start = room[order[i]];
    const bool coin_task = !coins.empty() && *rc::gen::arbitrary<bool>();
    if (coin_task) {
      a.task = CoinTask{coins[*rc::gen::inRange<std::size_t>(0, coins.size())].colour};
    } else {
      Cell goal = room[*rc::gen::inRange<std::size_t>(0, room.size())];
      if (!vanish && std::find(goals_used.begin(), goals_used.end(), goal) != goals_used.end()) goal = a.start;
      if (!vanish && std::find(goals_used.begin(), goals_used.end(), goal) != goals_used.end()) {
        RC_DISCARD("no distinct goal left");
      }
      goals_used.push_back(goal);
      a.task = GoalTask{goal};
    }
    a.sensing_range = *rc::gen::inRange(0, limits.max_range + 1);
    a.motion = *rc::gen::arbitrary<bool>() ? MotionModel() : MotionModel(MotionModel::Kind::eight_connected);
    a.shielded = limits.all_shielded || *rc::gen::arbitrary<bool>();
    agents.push_back(std::move(a));
  }
  Rewards r;
  r.goal = *rc::gen::inRange(-200, 200);
  r.step = *rc::gen::inRange(-5, 1) + 0.25;
  r.collision = *rc::gen::inRange(-50, 0);
  // The action set changes what policies propose, never the shield: drawn
  // always, so that every property also runs under "with_stay".
  EpisodeSettings ep{*rc::gen::inRange(1, 1000), vanish ? OnDone::vanish : OnDone::stay,
                     *rc::gen::element(ActionSet::paper, ActionSet::with_stay)};
  Horizons h{*rc::gen::inRange(1, Horizons::kMax + 1), *rc::gen::inRange(1, Horizons::kMax + 1)};
  const ShieldSpec sh{*rc::gen::element(Parked::static_, Parked::mobile),
                      limits.any_rule ? *rc::gen::element(Rule::paper, Rule::precedence) : Rule::paper};
  return Scenario("random", grid, std::move(agents), std::move(coins), r, ep, h, sh);
}

}  // namespace pshield::test
