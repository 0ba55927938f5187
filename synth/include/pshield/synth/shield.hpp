#pragma once
// The decentralized post-posed shield of docs/semantics.md ("The decentralized
// post-posed shield"): agent i's monitor varphi_i (Shield::is_safe) and the
// shield phi_i (Shield::filter, stay as backup), after the paper's Definition
// of the decentralized shield (eq. for phi_i). This is the one implementation:
// the runtime applies no action except through filter(), and the verifier
// explores exactly allowed().
//
// A Shield is immutable once built; every member function is const and keeps
// no scratch state, so one object serves every agent and thread. Per-call
// storage lives in an ObservationBuffer owned by the caller.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "pshield/models/motion.hpp"
#include "pshield/models/scenario.hpp"
#include "pshield/models/world.hpp"

namespace pshield {

struct Neighbour {
  std::uint32_t agent = 0;
  Cell cell = 0;
  // A parked neighbour (docs/semantics.md, "Parked neighbours"): it has
  // finished its task under on_done "stay" with parked "static", so it only
  // ever stays and forbids only its own cell. Being done is observable (the
  // robot is in o_i), no communication is involved.
  bool parked = false;
};

// o_i(s): agent i's own cell, the agents it senses, and which coins it
// believes present (a coin out of sensing range is believed present).
struct Observation {
  std::uint32_t agent = 0;
  Cell self = 0;
  std::span<const Neighbour> neighbours;
  std::span<const std::uint8_t> coin_believed;  // per coin: 1 = believed present
};

struct ObservationBuffer {
  std::vector<Neighbour> neighbours;
  std::vector<std::uint8_t> coin_believed;
};

struct ShieldOptions {
  // The motion model every agent assumes for its neighbours when computing
  // R_j(1 | p_j); nullopt (the default) uses each neighbour's declared model.
  std::optional<MotionModel> assumed_neighbour_model;
};

// The fixed total order on the eight displacement vectors that the precedence
// rule (docs/semantics.md, "The precedence rule") uses to decide which of two
// agents may enter a cell both could enter: every orthogonal direction
// outranks every diagonal one,
//   E (right) 8 > S (down) 7 > W (left) 6 > N (up) 5 >
//   SE (down_right) 4 > SW (down_left) 3 > NW (up_left) 2 > NE (up_right) 1,
// and anything that is not a unit step (stay) has rank 0. Every agent
// computes it from its own observation: its own direction t - p_i and the
// neighbour's would-be direction t - p_j.
[[nodiscard]] int direction_rank(Delta d) noexcept;

// Bit a (static_cast<int>(Action)) is set when the action is allowed.
using ActionMask = std::uint16_t;

class Shield {
 public:
  explicit Shield(Scenario scenario, ShieldOptions options = {});

  [[nodiscard]] const Scenario& scenario() const noexcept { return scenario_; }
  [[nodiscard]] const ShieldOptions& options() const noexcept { return options_; }

  // o_i(s), written into buf; the result views buf. \pre agent i is on the grid.
  [[nodiscard]] Observation observe(std::size_t i, const JointState& s, ObservationBuffer& buf) const;

  // varphi_i(o, a). A parked neighbour forbids only its own cell; any other
  // neighbour, under rule paper, every cell of its assumed one-step reach,
  // under rule precedence its own cell and the cells of its assumed reach
  // that it would enter with a higher direction rank than agent i's move.
  [[nodiscard]] bool is_safe(const Observation& o, Action a) const;
  // phi_i(o, a): a when safe, stay otherwise.
  [[nodiscard]] Action filter(const Observation& o, Action proposal) const {
    return is_safe(o, proposal) ? proposal : Action::stay;
  }
  // Every action of agent o.agent (its motion model's moves and stay) that
  // varphi_i allows; stay is always among them.
  [[nodiscard]] ActionMask allowed(const Observation& o) const;

  // The same shield for a sub-fleet: the scenario keeps the map, coins and
  // settings but only the listed agents (renumbered in the order given). The
  // compositional check uses it to look at one or two agents at a time.
  [[nodiscard]] Shield restricted_to(std::span<const std::size_t> agents) const;

  // R_j(1 | p) as agent i assumes it for a mobile neighbour j: p and every
  // cell j can move to in one step.
  [[nodiscard]] bool in_assumed_reach(std::size_t neighbour, Cell p, Cell target) const;
  // Whether neighbour n forbids agent i, standing on self, to move to target:
  // {p_j} when parked; else under rule paper in_assumed_reach, under rule
  // precedence p_j, and a cell t != p_j of the assumed reach when
  // direction_rank(t - p_j) > direction_rank(t - self).
  [[nodiscard]] bool forbids(const Neighbour& n, Cell self, Cell target) const;
  // The cells a neighbour can forbid to anyone, whatever the rule and the
  // mover's cell: {p_j} when parked, else in_assumed_reach (exactly what it
  // forbids under rule paper). forbids(n, self, t) implies forbids(n, t), so
  // this is the conservative worst case for callers that do not know self.
  [[nodiscard]] bool forbids(const Neighbour& n, Cell target) const {
    return n.parked ? target == n.cell : in_assumed_reach(n.agent, n.cell, target);
  }

 private:
  Scenario scenario_;
  ShieldOptions options_;
};

}  // namespace pshield
