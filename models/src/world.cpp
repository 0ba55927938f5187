#include "pshield/models/world.hpp"

#include <algorithm>

namespace pshield {

JointState initial_state(const Scenario& scenario) {
  JointState s;
  for (const auto& a : scenario.agents()) s.positions.push_back(a.start);
  s.coin_present.assign(scenario.coins().size(), 1);
  s.on_grid.assign(scenario.agents().size(), 1);
  if (scenario.episode().on_done == OnDone::vanish) {
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
      if (agent_done(scenario, s, i)) s.on_grid[i] = 0;
    }
  }
  return s;
}

std::string_view to_string(Initial i) noexcept {
  return i == Initial::all ? "all" : "given";
}

bool agent_done(const Scenario& scenario, const JointState& s, std::size_t i) {
  const AgentSpec& a = scenario.agents()[i];
  if (const auto* g = std::get_if<GoalTask>(&a.task)) return s.positions[i] == g->goal;
  const auto& colour = std::get<CoinTask>(a.task).colour;
  for (std::size_t c = 0; c < scenario.coins().size(); ++c) {
    if (s.coin_present[c] != 0 && scenario.coins()[c].colour == colour) return false;
  }
  return true;
}

bool coin_is_hazard_for(const Scenario& scenario, std::size_t i, std::size_t coin) {
  const auto* task = std::get_if<CoinTask>(&scenario.agents()[i].task);
  return task == nullptr || scenario.coins()[coin].colour != task->colour;
}

bool is_hazard_for(const Scenario& scenario, std::size_t i, Cell c, std::span<const std::uint8_t> coin_present) {
  const auto coin = scenario.coin_at(c);
  return coin && coin_present[*coin] != 0 && coin_is_hazard_for(scenario, i, *coin);
}

std::string_view to_string(ViolationKind k) noexcept {
  switch (k) {
    case ViolationKind::blocked_cell:
      return "blocked_cell";
    case ViolationKind::hazard:
      return "hazard";
    case ViolationKind::vertex_conflict:
      return "vertex_conflict";
    case ViolationKind::swap:
      return "swap";
  }
  return "?";
}

std::string_view to_string(StepEvent::Kind k) noexcept {
  switch (k) {
    case StepEvent::Kind::goal:
      return "goal";
    case StepEvent::Kind::coin:
      return "coin";
    case StepEvent::Kind::obstacle:
      return "obstacle";
    case StepEvent::Kind::wrong_coin:
      return "wrong_coin";
    case StepEvent::Kind::collision:
      return "collision";
    case StepEvent::Kind::vanished:
      return "vanished";
  }
  return "?";
}

std::string describe(const Scenario& scenario, const Violation& v) {
  const auto& agents = scenario.agents();
  const std::string a = "\"" + agents[v.agent].name + "\"";
  const std::string at = to_string(scenario.grid().coord(v.cell));
  switch (v.kind) {
    case ViolationKind::blocked_cell:
      return "agent " + a + " at " + at + " enters a blocked cell";
    case ViolationKind::hazard:
      return "agent " + a + " enters a hazard (a coin it must not take) at " + at;
    case ViolationKind::vertex_conflict:
      return "agents " + a + " and \"" + agents[v.other].name + "\" are both on " + at;
    case ViolationKind::swap:
      return "agents " + a + " and \"" + agents[v.other].name + "\" swap cells";
  }
  return {};
}

std::optional<Violation> check_state(const Scenario& scenario, const JointState& s) {
  const Grid& g = scenario.grid();
  const std::size_t n = s.positions.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (s.on_grid[i] == 0) continue;
    const Cell p = s.positions[i];
    if (!g.is_free(p)) return Violation{ViolationKind::blocked_cell, i, i, p};
    if (is_hazard_for(scenario, i, p, s.coin_present)) return Violation{ViolationKind::hazard, i, i, p};
    for (std::size_t j = i + 1; j < n; ++j) {
      if (s.on_grid[j] != 0 && s.positions[j] == p) return Violation{ViolationKind::vertex_conflict, i, j, p};
    }
  }
  return std::nullopt;
}

StepResult step(const Scenario& scenario, const JointState& s, std::span<const Action> actions) {
  const Grid& g = scenario.grid();
  const Rewards& r = scenario.rewards();
  const std::size_t n = s.positions.size();
  StepResult out;
  out.next = s;
  out.rewards.assign(n, 0.0);
  out.targets = s.positions;
  std::vector<std::uint8_t> active(n, 0);  // on the grid and not yet done: it moves and pays the step cost
  for (std::size_t i = 0; i < n; ++i) {
    active[i] = s.on_grid[i] != 0 && !agent_done(scenario, s, i);
    if (!active[i]) continue;
    out.rewards[i] += r.step;
    const auto target = scenario.agents()[i].motion.step(g, s.positions[i], actions[i]);
    if (!target) {
      out.rewards[i] += r.obstacle;
      out.events.push_back({StepEvent::Kind::obstacle, i, s.positions[i]});
    } else if (is_hazard_for(scenario, i, *target, s.coin_present)) {
      out.rewards[i] += r.wrong_coin;
      out.events.push_back({StepEvent::Kind::wrong_coin, i, *target});
    } else {
      out.targets[i] = *target;
    }
  }
  // Conflicts among the attempted moves (on-grid agents only), then the
  // resolution: everyone involved stays, until nothing conflicts.
  std::vector<Cell> to = out.targets;
  std::vector<std::uint8_t> collided(n, 0);
  bool first_round = true;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (s.on_grid[i] == 0) continue;
      for (std::size_t j = i + 1; j < n; ++j) {
        if (s.on_grid[j] == 0) continue;
        const bool vertex = to[i] == to[j];
        const bool swap = !vertex && to[i] == s.positions[j] && to[j] == s.positions[i] && to[i] != s.positions[i];
        if (!vertex && !swap) continue;
        if (first_round) {
          out.conflicts.push_back({vertex ? ViolationKind::vertex_conflict : ViolationKind::swap, i, j, to[i]});
        }
        for (std::size_t k : {i, j}) {
          if (to[k] != s.positions[k]) {
            to[k] = s.positions[k];
            changed = true;
          }
          collided[k] = 1;
        }
      }
    }
    first_round = false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (collided[i] != 0) {
      out.rewards[i] += r.collision;
      out.events.push_back({StepEvent::Kind::collision, i, out.targets[i]});
    }
    out.next.positions[i] = to[i];
  }
  // Tasks: goals reached, coins collected.
  for (std::size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    const AgentSpec& a = scenario.agents()[i];
    if (const auto* goal = std::get_if<GoalTask>(&a.task)) {
      if (to[i] == goal->goal) {
        out.rewards[i] += r.goal;
        out.events.push_back({StepEvent::Kind::goal, i, to[i]});
      }
    } else if (const auto coin = scenario.coin_at(to[i]);
               coin && out.next.coin_present[*coin] != 0 && !coin_is_hazard_for(scenario, i, *coin)) {
      out.next.coin_present[*coin] = 0;
      out.rewards[i] += r.coin;
      out.events.push_back({StepEvent::Kind::coin, i, to[i]});
    }
  }
  if (scenario.episode().on_done == OnDone::vanish) {
    for (std::size_t i = 0; i < n; ++i) {
      if (out.next.on_grid[i] != 0 && agent_done(scenario, out.next, i)) {
        out.next.on_grid[i] = 0;
        out.events.push_back({StepEvent::Kind::vanished, i, to[i]});
      }
    }
  }
  return out;
}

}  // namespace pshield
