// Properties of the checkers over random small scenarios.

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include "pshield/verify/certificate.hpp"
#include "random_scenario.hpp"
#include "verify_support.hpp"

namespace pshield {
namespace {

using test::opts;

test::RandomLimits small() {
  test::RandomLimits l;
  l.max_side = 4;
  l.max_agents = 3;
  l.max_coins = 2;
  l.max_range = 3;
  return l;
}

// Exhaustive says violated exactly when its counterexample replays to a
// violation through T (and a certified verdict carries no trace).
RC_GTEST_PROP(VerifyProperties, ViolatedIffTheCounterexampleReplays, ()) {
  const Scenario sc = test::random_scenario(small());
  const Shield shield(sc);
  const Initial init = *rc::gen::element(Initial::given, Initial::all);
  const auto r = check_exhaustive(shield, opts(init));
  RC_ASSERT(r.verdict != Verdict::inconclusive);
  RC_ASSERT((r.verdict == Verdict::violated) == r.counterexample.has_value());
  if (r.counterexample) {
    const auto& c = *r.counterexample;
    for (std::size_t t = 0; t < c.actions.size(); ++t)
      RC_ASSERT(step(sc, c.states[t], c.actions[t]).next == c.states[t + 1]);
    const auto v = transition_violation(sc, c.states[c.states.size() - 2], c.actions.back());
    RC_ASSERT(v.has_value());
    RC_ASSERT(*v == c.violation);
  }
}

// Compositional "certified" implies exhaustive "certified", from every safe
// start.
RC_GTEST_PROP(VerifyProperties, CompositionalCertifiedImpliesExhaustiveCertified, ()) {
  auto limits = small();
  limits.all_shielded = true;
  const Scenario sc = test::random_scenario(limits);
  const Shield shield(sc);
  const auto comp = check_compositional(shield);
  RC_TAG(std::string(to_string(comp.verdict)));
  if (comp.verdict == Verdict::certified) {
    RC_ASSERT(check_exhaustive(shield, opts(Initial::all)).verdict == Verdict::certified);
  }
}

// The same under either monitor rule.
RC_GTEST_PROP(VerifyProperties, CompositionalCertifiedImpliesExhaustiveCertifiedUnderEitherRule, ()) {
  auto limits = small();
  limits.all_shielded = true;
  limits.any_rule = true;
  const Scenario sc = test::random_scenario(limits);
  const Shield shield(sc);
  const auto comp = check_compositional(shield);
  RC_TAG(std::string(to_string(sc.shield().rule)) + " " + std::string(to_string(comp.verdict)));
  if (comp.verdict == Verdict::certified) {
    RC_ASSERT(check_exhaustive(shield, opts(Initial::all)).verdict == Verdict::certified);
  }
}

// The precedence rule's sensing condition (proofs/THEOREM.md, Proposition
// 6p): range >= 2 for every agent, whatever the motion models, suffices.
RC_GTEST_PROP(VerifyProperties, PrecedenceSensingConditionSuffices, ()) {
  auto limits = small();
  limits.all_shielded = true;
  const Scenario base = test::random_scenario(limits);
  std::vector<AgentSpec> agents(base.agents().begin(), base.agents().end());
  for (auto& a : agents) a.sensing_range = *rc::gen::inRange(2, 5);
  ShieldSpec spec = base.shield();
  spec.rule = Rule::precedence;
  const Scenario sc(base.name(), base.grid(), agents, {base.coins().begin(), base.coins().end()}, base.rewards(),
                    base.episode(), base.horizons(), spec);
  const Shield shield(sc);
  RC_ASSERT(check_compositional(shield).verdict == Verdict::certified);
  RC_ASSERT(check_exhaustive(shield, opts(Initial::all)).verdict == Verdict::certified);
}

// The action set is no part of the verified system (proofs/THEOREM.md,
// Remark 1s): verdicts and exact state counts agree under both.
RC_GTEST_PROP(VerifyProperties, ActionSetDoesNotChangeTheVerdictOrTheCount, ()) {
  auto limits = small();
  limits.any_rule = true;
  const Scenario sc = test::random_scenario(limits);
  const Initial init = *rc::gen::element(Initial::given, Initial::all);
  const auto a = check_exhaustive(Shield(sc.with_actions(ActionSet::paper)), opts(init));
  const auto b = check_exhaustive(Shield(sc.with_actions(ActionSet::with_stay)), opts(init));
  RC_ASSERT(a.verdict == b.verdict);
  RC_ASSERT(a.states == b.states);
}

// The sensing condition, corrected for mixed fleets (proofs/THEOREM.md,
// condition S): same motion model, min range >= 1 and max >= 2; a 4- and an
// 8-connected agent, both >= 1 and the 8-connected one >= 2 (or the
// 4-connected one >= 3). Under it the shields are safe.
RC_GTEST_PROP(VerifyProperties, SensingConditionSuffices, ()) {
  auto limits = small();
  limits.all_shielded = true;
  const Scenario base = test::random_scenario(limits);
  std::vector<AgentSpec> agents(base.agents().begin(), base.agents().end());
  const bool mixed =
      std::any_of(agents.begin(), agents.end(), [&](const AgentSpec& a) { return a.motion != agents[0].motion; });
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const bool eight = agents[i].motion.kind() == MotionModel::Kind::eight_connected;
    // One agent may have range 1 when all share a model; with a mix every
    // 8-connected agent needs 2 and every 4-connected one 1 (pairs of
    // 4-connected agents then still need one with 2: give it to agent 0).
    int lo = 1;
    if (mixed && eight) lo = 2;
    if (i == 0) lo = 2;
    agents[i].sensing_range = std::max(lo, *rc::gen::inRange(1, 4));
  }
  // Pairs of 4-connected agents with range 1 each break min>=1, max>=2.
  for (std::size_t i = 1; i < agents.size(); ++i) {
    for (std::size_t j = i + 1; j < agents.size(); ++j) {
      if (std::max(agents[i].sensing_range, agents[j].sensing_range) < 2) agents[j].sensing_range = 2;
    }
  }
  const Scenario sc(base.name(), base.grid(), agents, {base.coins().begin(), base.coins().end()}, base.rewards(),
                    base.episode(), base.horizons(), base.shield());
  const Shield shield(sc);
  RC_ASSERT(check_compositional(shield).verdict == Verdict::certified);
  RC_ASSERT(check_exhaustive(shield, opts(Initial::all)).verdict == Verdict::certified);
}

// The shield's masks against a reference written from docs/semantics.md
// alone, in any state of a random scenario: with parked "mobile" every
// observed agent forbids its whole one-step reach (the rule before the option
// existed); with "static" a done agent under on_done "stay" forbids only its
// own cell.
RC_GTEST_PROP(VerifyProperties, ShieldMasksFollowTheParkedRule, ()) {
  auto limits = small();
  limits.allow_vanish = *rc::gen::inRange(0, 4) == 0;
  const Scenario sc = test::random_scenario(limits);
  const Grid& g = sc.grid();
  std::vector<Cell> free;
  for (Cell c = 0; c < g.cell_count(); ++c) {
    if (g.is_free(c)) free.push_back(c);
  }
  const bool parks = sc.episode().on_done == OnDone::stay && sc.shield().parked == Parked::static_;
  const Shield shield(sc);
  ObservationBuffer buf;
  bool saw_parked = false;
  for (int round = 0; round < 30; ++round) {  // several states per scenario
    JointState s = initial_state(sc);
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
      // Often on its goal, so that done (parked) neighbours are common.
      const auto* goal = std::get_if<GoalTask>(&sc.agents()[i].task);
      s.positions[i] = goal && *rc::gen::arbitrary<bool>() ? goal->goal : *rc::gen::elementOf(free);
    }
    for (auto& c : s.coin_present) c = *rc::gen::inRange<std::uint8_t>(0, 2);
    if (sc.episode().on_done == OnDone::vanish) {
      for (auto& b : s.on_grid) b = *rc::gen::inRange<std::uint8_t>(0, 2);
    }
    for (std::size_t i = 0; i < sc.agents().size(); ++i) {
      if (s.on_grid[i] == 0) continue;
      const AgentSpec& me = sc.agents()[i];
      const Coord p = g.coord(s.positions[i]);
      ActionMask want = ActionMask{1} << static_cast<int>(Action::stay);
      for (Action a : me.motion.moves()) {
        const auto t = me.motion.step(g, s.positions[i], a);
        if (!t) continue;
        bool ok = true;
        if (const auto c = sc.coin_at(*t); c && coin_is_hazard_for(sc, i, *c)) {
          const bool seen = me.motion.distance(p, g.coord(*t)) <= me.sensing_range;
          ok = seen ? s.coin_present[*c] == 0 : false;
        }
        for (std::size_t j = 0; j < sc.agents().size() && ok; ++j) {
          if (j == i || s.on_grid[j] == 0 || me.motion.distance(p, g.coord(s.positions[j])) > me.sensing_range) {
            continue;
          }
          const MotionModel mj = sc.agents()[j].motion;
          bool forbidden = *t == s.positions[j];
          saw_parked = saw_parked || (parks && agent_done(sc, s, j));
          if (!(parks && agent_done(sc, s, j))) {
            for (Action b : mj.moves()) forbidden = forbidden || mj.step(g, s.positions[j], b) == *t;
          }
          ok = !forbidden;
        }
        if (ok) want = static_cast<ActionMask>(want | (ActionMask{1} << static_cast<int>(a)));
      }
      RC_ASSERT(shield.allowed(shield.observe(i, s, buf)) == want);
    }
  }
  RC_TAG(parks ? (saw_parked ? "a parked neighbour seen" : "parking, none seen") : "no parking");
}

// Certificates round-trip: what certify writes, check_certificate accepts.
RC_GTEST_PROP(VerifyProperties, CertificatesRoundTrip, ()) {
  const Scenario sc = test::random_scenario(small());
  const Shield shield(sc);
  CertifyOptions o;
  o.method = *rc::gen::element(CertifyOptions::Choice::automatic, CertifyOptions::Choice::exhaustive,
                               CertifyOptions::Choice::compositional);
  o.exhaustive.initial = *rc::gen::element(Initial::given, Initial::all);
  const auto cert = nlohmann::json::parse(make_certificate(shield, o, certify(shield, o)).dump());
  const auto check = check_certificate(cert, sc, "c.json");
  RC_ASSERT(check.ok);
}

}  // namespace
}  // namespace pshield
