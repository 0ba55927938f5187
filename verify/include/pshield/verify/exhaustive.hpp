#pragma once
// Exhaustive check of the safety property of docs/semantics.md: explicit-state
// breadth-first search of the joint shielded system from W_0, computing
// W_0 ⊆ W_1 ⊆ ... up to the fixpoint (the paper's eq. defWt), with the exact
// number of states and transitions and the shortest counterexample.
//
// It exploits the product structure of the successors: T(s, .) is the
// product over agents of each agent's allowed targets, so every violation
// (one agent into a wall or a hazard; two agents into one cell or through
// each other) is found by looking at single agents and pairs of target sets,
// and transitions are counted as products; successors are generated one by
// one only to find states not seen before. Joint states are numbered by a
// perfect mixed-radix index (free-cell rank per agent, then coin and on-grid
// bits) into a bitset.
//
// The checker is a template over the shield so that tests can run it on
// deliberately broken shields; pshield itself only instantiates it with
// pshield::Shield (verify/src/exhaustive.cpp).

#include <concepts>

#include "pshield/synth/shield.hpp"
#include "pshield/verify/result.hpp"

namespace pshield {

template <typename S>
concept ShieldModel = requires(const S& s, std::size_t i, const JointState& js, ObservationBuffer& buf,
                               const Observation& o) {
  { s.scenario() } -> std::convertible_to<const Scenario&>;
  { s.observe(i, js, buf) } -> std::same_as<Observation>;
  { s.allowed(o) } -> std::same_as<ActionMask>;
  { s.restricted_to(std::span<const std::size_t>{}) } -> std::same_as<S>;
};

template <ShieldModel S>
[[nodiscard]] ExhaustiveResult check_exhaustive(const S& shield, const ExhaustiveOptions& options);

extern template ExhaustiveResult check_exhaustive<Shield>(const Shield&, const ExhaustiveOptions&);

// The violation a transition shows when replayed through the step function
// T (models/world.hpp): an attempted move into a blocked cell or a present
// hazard, a vertex conflict or a swap. Shared by the checker and by
// certificate checking, so both judge a trace alike.
[[nodiscard]] std::optional<Violation> transition_violation(const Scenario& scenario, const JointState& from,
                                                            std::span<const Action> actions);

}  // namespace pshield

#include "pshield/verify/detail/exhaustive_impl.hpp"
