#pragma once
// The joint world of docs/semantics.md: a joint state (agent positions, coin
// presence, on-grid bits under on_done "vanish"), the safe-state check, and
// the synchronous step function T with rewards and events. The simulator and
// the verifier's trace replay both call step(); shielded actions are filtered
// by the caller (the shield lives in synth/).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pshield/models/motion.hpp"
#include "pshield/models/scenario.hpp"

namespace pshield {

struct JointState {
  std::vector<Cell> positions;             // per agent
  std::vector<std::uint8_t> coin_present;  // per coin, 1 while not collected
  std::vector<std::uint8_t> on_grid;       // per agent, 0 once vanished

  friend bool operator==(const JointState&, const JointState&) = default;
};

[[nodiscard]] JointState initial_state(const Scenario& scenario);

// W_0 of docs/semantics.md: the scenario's start (given) or every safe joint state
// with all coins present and no agent on a coin cell (all).
enum class Initial : std::uint8_t { given, all };
[[nodiscard]] std::string_view to_string(Initial i) noexcept;

// Whether agent i has finished its task in state s: a goal agent stands on
// its goal, a collecting agent has no coin of its colour left.
[[nodiscard]] bool agent_done(const Scenario& scenario, const JointState& s, std::size_t i);

// Whether cell c holds a present coin that agent i must not enter (a coin of
// another colour; for an agent with a goal task, any coin).
[[nodiscard]] bool is_hazard_for(const Scenario& scenario, std::size_t i, Cell c,
                                 std::span<const std::uint8_t> coin_present);
[[nodiscard]] bool coin_is_hazard_for(const Scenario& scenario, std::size_t i, std::size_t coin);

enum class ViolationKind : std::uint8_t { blocked_cell, hazard, vertex_conflict, swap };
[[nodiscard]] std::string_view to_string(ViolationKind k) noexcept;

struct Violation {
  ViolationKind kind = ViolationKind::blocked_cell;
  std::size_t agent = 0;
  std::size_t other = 0;  // the second agent of a conflict or swap
  Cell cell = 0;          // where it happened (for a swap: agent's target)
  friend bool operator==(const Violation&, const Violation&) = default;
};

[[nodiscard]] std::string describe(const Scenario& scenario, const Violation& v);

// The first violation of the safe-state predicate, if any: an on-grid agent
// on a blocked cell or on a present hazard of its own, two on-grid agents on
// one cell.
[[nodiscard]] std::optional<Violation> check_state(const Scenario& scenario, const JointState& s);

struct StepEvent {
  enum class Kind : std::uint8_t { goal, coin, obstacle, wrong_coin, collision, vanished };
  Kind kind;
  std::size_t agent;
  Cell cell;
};
[[nodiscard]] std::string_view to_string(StepEvent::Kind k) noexcept;

struct StepResult {
  JointState next;
  std::vector<double> rewards;  // per agent
  std::vector<StepEvent> events;
  std::vector<Violation> conflicts;  // vertex conflicts and swaps among the attempted moves
  std::vector<Cell> targets;         // where each agent tried to go (its cell when blocked)
};

// One synchronous step of T (docs/semantics.md "One step"). A move into a blocked
// cell or a hazard leaves the agent in place (reward obstacle / wrong_coin); a
// vertex conflict or swap leaves every agent involved in place (reward
// collision each), repeated until no conflict remains; finished agents stay
// (or vanish). `actions` has one entry per agent.
[[nodiscard]] StepResult step(const Scenario& scenario, const JointState& s, std::span<const Action> actions);

}  // namespace pshield
