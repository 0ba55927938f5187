#include "pshield/synth/shield.hpp"

#include <algorithm>

namespace pshield {

int direction_rank(Delta d) noexcept {
  if (d.dy == 0 && d.dx == 1) return 8;    // E, right
  if (d.dx == 0 && d.dy == 1) return 7;    // S, down
  if (d.dy == 0 && d.dx == -1) return 6;   // W, left
  if (d.dx == 0 && d.dy == -1) return 5;   // N, up
  if (d.dx == 1 && d.dy == 1) return 4;    // SE, down_right
  if (d.dx == -1 && d.dy == 1) return 3;   // SW, down_left
  if (d.dx == -1 && d.dy == -1) return 2;  // NW, up_left
  if (d.dx == 1 && d.dy == -1) return 1;   // NE, up_right
  return 0;
}

Shield::Shield(Scenario scenario, ShieldOptions options) : scenario_(std::move(scenario)), options_(options) {}

Shield Shield::restricted_to(std::span<const std::size_t> agents) const {
  std::vector<AgentSpec> sub;
  sub.reserve(agents.size());
  for (std::size_t i : agents) sub.push_back(scenario_.agents()[i]);
  return Shield(Scenario(scenario_.name(), scenario_.grid(), std::move(sub),
                         {scenario_.coins().begin(), scenario_.coins().end()}, scenario_.rewards(), scenario_.episode(),
                         scenario_.horizons(), scenario_.shield(), scenario_.map_source()),
                options_);
}

Observation Shield::observe(std::size_t i, const JointState& s, ObservationBuffer& buf) const {
  const Grid& g = scenario_.grid();
  const AgentSpec& me = scenario_.agents()[i];
  const Coord p = g.coord(s.positions[i]);
  const bool parks = scenario_.parks_done_agents();
  buf.neighbours.clear();
  for (std::size_t j = 0; j < s.positions.size(); ++j) {
    if (j == i || s.on_grid[j] == 0) continue;
    if (me.motion.distance(p, g.coord(s.positions[j])) <= me.sensing_range) {
      buf.neighbours.push_back({static_cast<std::uint32_t>(j), s.positions[j], parks && agent_done(scenario_, s, j)});
    }
  }
  const auto coins = scenario_.coins();
  buf.coin_believed.resize(coins.size());
  for (std::size_t c = 0; c < coins.size(); ++c) {
    const bool in_range = me.motion.distance(p, g.coord(coins[c].cell)) <= me.sensing_range;
    buf.coin_believed[c] = in_range ? s.coin_present[c] : std::uint8_t{1};
  }
  return Observation{static_cast<std::uint32_t>(i), s.positions[i], buf.neighbours, buf.coin_believed};
}

bool Shield::in_assumed_reach(std::size_t neighbour, Cell p, Cell target) const {
  if (target == p) return true;
  const MotionModel m = options_.assumed_neighbour_model.value_or(scenario_.agents()[neighbour].motion);
  const Grid& g = scenario_.grid();
  if (m.distance(g.coord(p), g.coord(target)) > 1) return false;
  return std::any_of(m.moves().begin(), m.moves().end(), [&](Action b) { return m.step(g, p, b) == target; });
}

bool Shield::forbids(const Neighbour& n, Cell self, Cell target) const {
  if (target == n.cell) return true;
  if (n.parked) return false;
  if (!in_assumed_reach(n.agent, n.cell, target)) return false;
  if (scenario_.shield().rule == Rule::paper) return true;
  // Rule precedence: both could enter target; the higher direction wins.
  const Grid& g = scenario_.grid();
  const Coord t = g.coord(target);
  const Coord q = g.coord(n.cell);
  const Coord p = g.coord(self);
  const Delta theirs{static_cast<int>(t.x - q.x), static_cast<int>(t.y - q.y)};
  const Delta mine{static_cast<int>(t.x - p.x), static_cast<int>(t.y - p.y)};
  return direction_rank(theirs) > direction_rank(mine);
}

bool Shield::is_safe(const Observation& o, Action a) const {
  if (a == Action::stay) return true;
  const AgentSpec& me = scenario_.agents()[o.agent];
  const auto moves = me.motion.moves();
  if (std::find(moves.begin(), moves.end(), a) == moves.end()) return false;
  const auto target = me.motion.step(scenario_.grid(), o.self, a);
  if (!target) return false;  // off the map, blocked, or cutting a corner
  if (const auto coin = scenario_.coin_at(*target);
      coin && o.coin_believed[*coin] != 0 && coin_is_hazard_for(scenario_, o.agent, *coin)) {
    return false;
  }
  for (const Neighbour& n : o.neighbours) {
    if (forbids(n, o.self, *target)) return false;
  }
  return true;
}

ActionMask Shield::allowed(const Observation& o) const {
  ActionMask mask = ActionMask{1} << static_cast<int>(Action::stay);
  for (Action a : scenario_.agents()[o.agent].motion.moves()) {
    if (is_safe(o, a)) mask = static_cast<ActionMask>(mask | (ActionMask{1} << static_cast<int>(a)));
  }
  return mask;
}

}  // namespace pshield
