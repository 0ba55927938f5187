#pragma once
// The winning regions W_0 ⊆ W_1 ⊆ ... of the paper (eq. defWt) for small
// instances, as an explicit graph: every joint state of the fixpoint with the
// first t at which it enters W_t, and every shielded transition between them
// (one edge per distinct successor, labelled with a joint action that takes
// it). Exported as GraphML (Boost.Graph write_graphml) and DOT. The
// exhaustive checker of verify/ computes the same sets without storing them;
// a test holds the two equal.

#include <cstdint>
#include <string>
#include <vector>

#include "pshield/models/world.hpp"
#include "pshield/synth/shield.hpp"

namespace pshield {

struct JointEdge {
  std::uint32_t from = 0;
  std::uint32_t to = 0;
  std::vector<Action> actions;  // the shielded joint action
  bool safe = true;             // false: the transition breaks the safety property
};

struct JointGraph {
  std::vector<JointState> states;    // in order of discovery (BFS)
  std::vector<std::uint32_t> level;  // per state: the first t with the state in W_t
  std::vector<JointEdge> edges;
  std::vector<std::uint64_t> level_sizes;  // |W_t|, t = 0..fixpoint
};

// Builds the graph; throws pshield.verify.E001 when it would hold more than
// max_states states. Unsafe transitions are kept as edges (safe = false) and
// not expanded further.
[[nodiscard]] JointGraph build_joint_graph(const Shield& shield, Initial initial, std::size_t max_states = 20000);

[[nodiscard]] std::string joint_graph_dot(const Scenario& scenario, const JointGraph& graph);
[[nodiscard]] std::string joint_graph_graphml(const Scenario& scenario, const JointGraph& graph);

}  // namespace pshield
