#pragma once
// An optimality yardstick: the best any policy can do under the same shield.
// A search over the joint shielded graph from the scenario's start state, the
// graph the exhaustive check explores (exhaustive.hpp): every active agent (on
// the grid, not done) may take any action its shield allows
// (Shield::allowed(Shield::observe(i, s))), which a policy under the shield can
// make happen by proposing it; an unshielded agent any move; finished agents
// stay (or vanish). Successors are the step function T of models/world.hpp.
//
// It finds
//   - the minimum makespan: fewest joint steps until every agent is done
//     (A* with the largest per-agent lower bound on the static map), with a
//     joint plan reaching it;
//   - the maximum episode return as the simulator sums it (every agent's
//     rewards over the steps of one episode, ended when all are done or at
//     max_steps), with its plan and its steps. The search is A* on the
//     non-negative step costs (step cost, collisions, attempted unsafe moves)
//     with goal and coin rewards as a potential; when a plan that never
//     finishes could be better (or costs can be negative), an exact dynamic
//     programme over time layers up to max_steps decides.
// Every plan is replayed through T and its return recomputed before it is
// reported.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pshield/models/world.hpp"
#include "pshield/synth/shield.hpp"

namespace pshield {

struct OptimalOptions {
  // Budget on search nodes (joint states, or (state, time) pairs in the
  // layered programme), about 100 bytes each with the search queue. Beyond it
  // the search stops and reports limit_hit.
  std::uint64_t max_states = 10'000'000;
};

struct JointPlan {
  std::vector<JointState> states;            // length steps + 1, states[0] the start
  std::vector<std::vector<Action>> actions;  // length steps, the actions applied
  double total_return = 0;                   // replayed through T
  bool finished = false;                     // every agent done at the end
  [[nodiscard]] int steps() const noexcept { return static_cast<int>(actions.size()); }
};

enum class OptimalStatus : std::uint8_t { solved, limit_hit };

struct OptimalResult {
  OptimalStatus status = OptimalStatus::solved;
  // A plan of minimum makespan; nullopt when no joint plan ever finishes
  // (some task cannot be completed under the shield) or the limit was hit.
  // Its steps may exceed max_steps (then no episode finishes).
  std::optional<JointPlan> fastest;
  // A plan of maximum return within max_steps; nullopt only when the limit
  // was hit.
  std::optional<JointPlan> best_return;
  std::uint64_t states_explored = 0;  // search nodes created, both searches
  double seconds = 0;
  std::string limit_reason;  // what to change, when limit_hit
};

// The actions agent i may take in state s (bit a set: allowed), for an
// active agent; stay must be among them.
using AllowedActions = std::function<ActionMask(std::size_t agent, const JointState& s)>;

// The yardstick under pshield's shield (unshielded agents: every move).
[[nodiscard]] OptimalResult solve_optimal(const Shield& shield, const OptimalOptions& options = {});

// The same search under any rule for the allowed actions (the tests use it to
// show that ignoring the shield gives other, wrong figures).
[[nodiscard]] OptimalResult solve_optimal(const Scenario& scenario, const AllowedActions& allowed,
                                          const OptimalOptions& options = {});

}  // namespace pshield
