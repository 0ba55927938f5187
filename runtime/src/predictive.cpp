#include "pshield/runtime/predictive.hpp"

#include <algorithm>
#include <cmath>

#include "pshield/models/assert.hpp"
#include "pshield/models/error.hpp"

namespace pshield {

float StaticValues::at(Cell c, std::size_t a) const {
  if (frame_ != nullptr && frame_->contains(c)) return frame_->at(c, a);
  return q_tr_->at(mdp_->state(c, coins_left_), a);
}

float StaticValues::max(Cell c) const {
  return at(c, argmax(c));
}

std::size_t StaticValues::argmax(Cell c) const {
  if (frame_ != nullptr && frame_->contains(c)) return frame_->argmax(c);
  return q_tr_->argmax(mdp_->state(c, coins_left_));
}

bool TimedQTables::contains(Cell c) const {
  return std::binary_search(cells_.begin(), cells_.end(), c);
}

std::size_t TimedQTables::index(Cell c) const {
  return static_cast<std::size_t>(std::lower_bound(cells_.begin(), cells_.end(), c) - cells_.begin());
}

std::size_t TimedQTables::argmax(int k, Cell c) const {
  const auto b = q_.begin() + static_cast<std::ptrdiff_t>(slot(k, c));
  return static_cast<std::size_t>(std::max_element(b, b + static_cast<std::ptrdiff_t>(actions_)) - b);
}

DynamicGame::DynamicGame(const Shield& shield, const StaticFrameProblem& frame, const StaticValues& terminal,
                         const Observation& observation, std::span<const ReachAtlas* const> atlases,
                         const DynamicGameSettings& settings)
    : shield_(shield),
      frame_(frame),
      terminal_(terminal),
      observation_(observation),
      settings_(settings),
      agent_(observation.agent),
      start_(observation.self) {
  const Scenario& sc = shield.scenario();
  const Grid& g = sc.grid();
  const int h = settings.horizon;
  PSHIELD_ASSERT(h >= 0 && h <= Horizons::kMax, "the dynamic horizon is out of range");
  LocalReach local = local_reach(g, sc.agents()[agent_].motion, start_, h);
  cells_ = std::move(local.cells);
  depth_ = std::move(local.depth);
  const Rewards& r = sc.rewards();
  switch (settings.penalty) {
    case DynamicGameSettings::Penalty::paper:
      shield_penalty_ = r.step;
      break;
    case DynamicGameSettings::Penalty::collision:
      shield_penalty_ = r.step + r.collision;
      break;
    case DynamicGameSettings::Penalty::obstacle:
      shield_penalty_ = r.step + r.obstacle;
      break;
  }
  // R_j(k | p_j) for every observed neighbour and k = 0 .. h, and the
  // threats: (target, neighbour, position) for every target in the shield's
  // assumed one-step reach of a position the neighbour may hold at step k.
  reach_.resize(static_cast<std::size_t>(h) + 1);
  threats_.resize(static_cast<std::size_t>(h) + 1);
  for (int k = 0; k <= h; ++k) {
    const WorstCaseSet set = worst_case_set(sc, observation, atlases, k);
    reach_[static_cast<std::size_t>(k)].assign(set.factors().begin(), set.factors().end());
    auto& out = threats_[static_cast<std::size_t>(k)];
    for (std::uint32_t n = 0; n < observation.neighbours.size(); ++n) {
      const std::size_t j = observation.neighbours[n].agent;
      const MotionModel m = shield.options().assumed_neighbour_model.value_or(sc.agents()[j].motion);
      for (Cell p : set.factors()[n]) {
        out.push_back({p, n, p});
        if (observation.neighbours[n].parked) continue;  // a parked neighbour forbids its cell only
        for (Action b : m.moves()) {
          if (const auto t = m.step(g, p, b)) out.push_back({*t, n, p});
        }
      }
    }
    std::stable_sort(out.begin(), out.end());
  }
}

std::size_t DynamicGame::depth_of(Cell c) const {
  const auto it = std::lower_bound(cells_.begin(), cells_.end(), c);
  return depth_[static_cast<std::size_t>(it - cells_.begin())];
}

bool DynamicGame::shielded_fast(int k, Cell c, std::size_t a, Cell target) const {
  const auto& threats = threats_[static_cast<std::size_t>(k)];
  auto it = std::lower_bound(threats.begin(), threats.end(), Threat{target, 0, 0});
  if (it == threats.end() || it->target != target) return false;
  const Scenario& sc = shield_.scenario();
  const AgentSpec& me = sc.agents()[agent_];
  const Grid& g = sc.grid();
  const Action move = frame_.action(a);
  for (; it != threats.end() && it->target == target; ++it) {
    if (it->from == c) continue;  // a neighbour on the agent's own cell is no state of the world
    if (me.motion.distance(g.coord(c), g.coord(it->from)) > me.sensing_range) continue;  // unseen there
    Neighbour one[] = {observation_.neighbours[it->neighbour]};                          // keeps its parked flag
    one[0].cell = it->from;
    const Observation o{static_cast<std::uint32_t>(agent_), c, one, observation_.coin_believed};
    if (!shield_.is_safe(o, move)) return true;
  }
  return false;
}

bool DynamicGame::shielded_reference(int k, Cell c, std::size_t a) const {
  const Scenario& sc = shield_.scenario();
  const AgentSpec& me = sc.agents()[agent_];
  const Grid& g = sc.grid();
  const Action move = frame_.action(a);
  const auto t = me.motion.step(g, c, move);
  if (!t) return false;  // a static constraint, not the neighbours
  {
    const Observation alone{static_cast<std::uint32_t>(agent_), c, {}, observation_.coin_believed};
    if (!shield_.is_safe(alone, move)) return false;  // a believed hazard: static too
  }
  const auto& factors = reach_[static_cast<std::size_t>(k)];
  for (std::size_t n = 0; n < factors.size(); ++n) {
    for (Cell p : factors[n]) {
      if (p == c) continue;
      if (me.motion.distance(g.coord(c), g.coord(p)) > me.sensing_range) continue;
      Neighbour one[] = {observation_.neighbours[n]};  // keeps its parked flag
      one[0].cell = p;
      const Observation o{static_cast<std::uint32_t>(agent_), c, one, observation_.coin_believed};
      if (!shield_.is_safe(o, move)) return true;
    }
  }
  return false;
}

DynamicGame::Outcome DynamicGame::step(int k, Cell c, std::size_t a) const {
  const StaticFrameProblem::Outcome o = frame_.step(c, a);
  if (!o.terminal && o.next == c) return {false, false, c, o.value};  // a static constraint: stays, pays it
  if (shielded_fast(k, c, a, o.next)) return {false, true, c, shield_penalty_};
  return {o.terminal, false, o.next, o.value};
}

bool DynamicGame::greedy_rollout_violates(bool static_too) const {
  Cell c = start_;
  for (int k = 0; k <= settings_.horizon; ++k) {
    const Outcome o = step(k, c, terminal_.argmax(c));
    if (o.shielded || (static_too && !o.terminal && o.next == c)) return true;
    if (o.terminal) return false;
    c = o.next;
  }
  return false;
}

TimedQTables DynamicGame::empty_tables() const {
  TimedQTables t;
  t.horizon_ = settings_.horizon;
  t.actions_ = terminal_.actions();
  t.cells_ = cells_;
  t.q_.resize(static_cast<std::size_t>(settings_.horizon + 1) * cells_.size() * t.actions_);
  for (int k = 0; k <= settings_.horizon; ++k) {
    for (Cell c : cells_) {
      for (std::size_t a = 0; a < t.actions_; ++a) t.q_[t.slot(k, c) + a] = terminal_.at(c, a);
    }
  }
  return t;
}

TimedQTables DynamicGame::solve_exact() const {
  TimedQTables t = empty_tables();
  const int h = settings_.horizon;
  const double gamma = settings_.gamma;
  for (int k = h; k >= 0; --k) {
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      if (depth_[i] > k) continue;  // not reachable by step k
      const Cell c = cells_[i];
      for (std::size_t a = 0; a < t.actions_; ++a) {
        const Outcome o = step(k, c, a);
        const double next = o.terminal ? 0.0 : (k == h ? terminal_.max(o.next) : t.max(k + 1, o.next));
        t.q_[t.slot(k, c) + a] = static_cast<float>(o.reward + gamma * next);
      }
    }
  }
  t.iterations = 1;
  return t;
}

TimedQTables DynamicGame::solve_sampled(Rng& rng) const {
  TimedQTables t = empty_tables();
  const int h = settings_.horizon;
  const std::size_t A = t.actions_;
  int calm = 0;
  int it = 0;
  for (; it < settings_.max_iterations && (it < settings_.min_iterations || calm < settings_.patience); ++it) {
    double change = 0;  // ||Q^0 - Q^0_prev||^2: only entries of layer 0 move in it
    Cell c = start_;
    for (int k = 0; k <= h; ++k) {
      const std::size_t a = rng.unit() < settings_.epsilon ? rng.below(A) : t.argmax(k, c);
      const Outcome o = step(k, c, a);
      const double next = o.terminal ? 0.0 : (k == h ? terminal_.max(o.next) : t.max(k + 1, o.next));
      float& q = t.q_[t.slot(k, c) + a];
      const double dq = settings_.alpha * (o.reward + settings_.gamma * next - q);
      q += static_cast<float>(dq);
      if (k == 0) change += dq * dq;
      if (o.terminal) break;
      c = o.next;
    }
    calm = change < settings_.threshold ? calm + 1 : 0;
  }
  t.iterations = it;
  return t;
}

}  // namespace pshield
