#pragma once
// Deliberately broken shields for mutation tests: each wraps the real
// pshield::Shield and gets one thing wrong. The checkers must catch every one.

#include <string_view>
#include <vector>

#include "pshield/synth/shield.hpp"

namespace pshield::test {

enum class Flaw {
  ignores_staying_neighbour,  // R_j(1|p_j) without p_j itself: walks into a neighbour that stays
  ignores_swaps,              // enters an adjacent neighbour's cell, as if it will make way
  assumes_neighbours_stay,    // R_j(1|p_j) = {p_j}: ignores where neighbours can move
  wrong_metric,               // senses with the other metric (Manhattan <-> Chebyshev)
  off_by_one_range,           // senses dist < rho instead of dist <= rho
  forgets_hazards,            // believes every coin absent
  enters_parked_cell,         // a parked neighbour forbids nothing, not even its own cell
  parks_everyone,             // flags every observed neighbour parked, done or not
  // Rule precedence (docs/semantics.md, "The precedence rule"):
  precedence_inverted_first,  // agent 0 compares the ranks the wrong way round
  precedence_enters_cell,     // a mobile neighbour's own cell is not forbidden
  precedence_equal_ranks,     // all directions rank equal and a tie lets the mover go: both enter
};

inline std::string_view to_string(Flaw f) {
  switch (f) {
    case Flaw::ignores_staying_neighbour:
      return "ignores_staying_neighbour";
    case Flaw::ignores_swaps:
      return "ignores_swaps";
    case Flaw::assumes_neighbours_stay:
      return "assumes_neighbours_stay";
    case Flaw::wrong_metric:
      return "wrong_metric";
    case Flaw::off_by_one_range:
      return "off_by_one_range";
    case Flaw::forgets_hazards:
      return "forgets_hazards";
    case Flaw::enters_parked_cell:
      return "enters_parked_cell";
    case Flaw::parks_everyone:
      return "parks_everyone";
    case Flaw::precedence_inverted_first:
      return "precedence_inverted_first";
    case Flaw::precedence_enters_cell:
      return "precedence_enters_cell";
    case Flaw::precedence_equal_ranks:
      return "precedence_equal_ranks";
  }
  return "?";
}

class FlawedShield {
 public:
  FlawedShield(Shield real, Flaw flaw) : real_(std::move(real)), flaw_(flaw) {}

  const Scenario& scenario() const { return real_.scenario(); }
  FlawedShield restricted_to(std::span<const std::size_t> agents) const {
    return FlawedShield(real_.restricted_to(agents), flaw_);
  }

  Observation observe(std::size_t i, const JointState& s, ObservationBuffer& buf) const {
    Observation o = real_.observe(i, s, buf);
    const Scenario& sc = scenario();
    const Grid& g = sc.grid();
    const AgentSpec& me = sc.agents()[i];
    if (flaw_ == Flaw::wrong_metric || flaw_ == Flaw::off_by_one_range) {
      const MotionModel metric =
          flaw_ == Flaw::wrong_metric
              ? MotionModel(me.motion.kind() == MotionModel::Kind::four_connected ? MotionModel::Kind::eight_connected
                                                                                  : MotionModel::Kind::four_connected)
              : me.motion;
      const int limit = flaw_ == Flaw::off_by_one_range ? me.sensing_range - 1 : me.sensing_range;
      buf.neighbours.clear();
      for (std::size_t j = 0; j < s.positions.size(); ++j) {
        if (j == i || s.on_grid[j] == 0) continue;
        if (metric.distance(g.coord(s.positions[i]), g.coord(s.positions[j])) <= limit) {
          buf.neighbours.push_back(
              {static_cast<std::uint32_t>(j), s.positions[j], sc.parks_done_agents() && agent_done(sc, s, j)});
        }
      }
      o.neighbours = buf.neighbours;
    }
    if (flaw_ == Flaw::forgets_hazards) {
      std::fill(buf.coin_believed.begin(), buf.coin_believed.end(), std::uint8_t{0});
    }
    if (flaw_ == Flaw::parks_everyone) {
      for (Neighbour& n : buf.neighbours) n.parked = true;
    }
    return o;
  }

  ActionMask allowed(const Observation& o) const {
    if (flaw_ == Flaw::precedence_inverted_first || flaw_ == Flaw::precedence_enters_cell ||
        flaw_ == Flaw::precedence_equal_ranks) {
      return flawed_precedence(o);
    }
    if (flaw_ == Flaw::enters_parked_cell) {
      std::vector<Neighbour> mobile;
      for (const Neighbour& n : o.neighbours) {
        if (!n.parked) mobile.push_back(n);
      }
      return real_.allowed(Observation{o.agent, o.self, mobile, o.coin_believed});
    }
    ActionMask mask = real_.allowed(o);
    if (flaw_ != Flaw::ignores_staying_neighbour && flaw_ != Flaw::ignores_swaps &&
        flaw_ != Flaw::assumes_neighbours_stay) {
      return mask;
    }
    const Scenario& sc = scenario();
    const AgentSpec& me = sc.agents()[o.agent];
    const Observation alone{o.agent, o.self, {}, o.coin_believed};
    const ActionMask free_moves = real_.allowed(alone);
    for (Action a : me.motion.moves()) {
      const ActionMask bit = ActionMask{1} << static_cast<int>(a);
      if ((mask & bit) != 0 || (free_moves & bit) == 0) continue;
      const Cell t = *me.motion.step(sc.grid(), o.self, a);
      bool ok = true;
      for (const Neighbour& n : o.neighbours) {
        const bool forbidden_by_real = real_.forbids(n, o.self, t);
        switch (flaw_) {
          case Flaw::ignores_staying_neighbour:
            ok = ok && (!forbidden_by_real || t == n.cell);
            break;
          case Flaw::ignores_swaps:
            ok = ok && (!forbidden_by_real || (t == n.cell && real_.in_assumed_reach(n.agent, n.cell, o.self)));
            break;
          default:  // assumes_neighbours_stay
            ok = ok && t != n.cell;
            break;
        }
      }
      if (ok) mask = static_cast<ActionMask>(mask | bit);
    }
    return mask;
  }

 private:
  // The precedence monitor written out again with one thing wrong.
  ActionMask flawed_precedence(const Observation& o) const {
    const Scenario& sc = scenario();
    const Grid& g = sc.grid();
    const AgentSpec& me = sc.agents()[o.agent];
    const Observation alone{o.agent, o.self, {}, o.coin_believed};
    const ActionMask free_moves = real_.allowed(alone);  // walls and hazards as the real shield has them
    ActionMask mask = ActionMask{1} << static_cast<int>(Action::stay);
    for (Action a : me.motion.moves()) {
      const ActionMask bit = ActionMask{1} << static_cast<int>(a);
      if ((free_moves & bit) == 0) continue;
      const Cell t = *me.motion.step(g, o.self, a);
      bool ok = true;
      for (const Neighbour& n : o.neighbours) {
        if (t == n.cell) {
          ok = ok && flaw_ == Flaw::precedence_enters_cell && !n.parked;
          continue;
        }
        if (n.parked || !real_.in_assumed_reach(n.agent, n.cell, t)) continue;
        const Coord ct = g.coord(t);
        const Coord cq = g.coord(n.cell);
        const int theirs = direction_rank({static_cast<int>(ct.x - cq.x), static_cast<int>(ct.y - cq.y)});
        const int mine = direction_rank(delta(a));
        bool forbidden = theirs > mine;
        if (flaw_ == Flaw::precedence_inverted_first && o.agent == 0) forbidden = theirs < mine;
        if (flaw_ == Flaw::precedence_equal_ranks) forbidden = false;  // "not lower" for both: both go
        ok = ok && !forbidden;
      }
      if (ok) mask = static_cast<ActionMask>(mask | bit);
    }
    return mask;
  }

  Shield real_;
  Flaw flaw_;
};

}  // namespace pshield::test
