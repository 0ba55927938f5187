#pragma once
// Export of the composed shielded system as a Promela model for SPIN, an
// independent second checker of the safety property of docs/semantics.md.
//
// The model is self-contained: the map is a constant table, the joint state
// is the agents' positions, the coin presence bits and (under on_done
// "vanish") the on-grid bits, and one atomic step is one joint transition:
// every active agent nondeterministically proposes one of its motion model's
// moves or stay, each agent's shield decision is computed as Shield::is_safe
// does (unrolled per agent, with the agent's parameters baked in), the
// shielded actions are applied synchronously as models/world.cpp step()
// applies them, and the safety property is asserted on every transition. SPIN
// reports "errors: 0" exactly when pshield's exhaustive check certifies.
//
// Check a model with
//   spin -a model.pml && gcc -O2 -DSAFETY -o pan pan.c && ./pan -m1000000
// (pan searches depth-first; raise -m if it says the depth was too small).

#include <string>

#include "pshield/synth/shield.hpp"
#include "pshield/verify/result.hpp"

namespace pshield {

// The Promela text of the shielded joint system of shield.scenario(), with
// W_0 the scenario's start (Initial::given) or every safe joint state with
// all coins present and no agent on a coin cell (Initial::all).
[[nodiscard]] std::string export_promela(const Shield& shield, Initial initial);

}  // namespace pshield
