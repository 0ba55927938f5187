// Parked neighbours (docs/semantics.md, "Parked neighbours"): under on_done
// "stay" with shield.parked "static" a finished agent forbids only its own
// cell. The exhaustive check is held against an independent brute force
// written from that text alone, the compositional check's parked
// configurations are counted, and a goal beside a parked agent is reachable
// under "static" but not under "mobile", both certified.

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "flawed_shields.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/synth/reach.hpp"
#include "pshield/synth/winning.hpp"
#include "pshield/verify/compositional.hpp"
#include "pshield/verify/exhaustive.hpp"
#include "verify_support.hpp"

namespace pshield {
namespace {

using test::good;
using test::opts;

Scenario with(const Scenario& sc, Parked p) {
  return sc.with_shield(ShieldSpec{p});
}

// ---- An independent brute force: 4-connected goal agents, no coins,
// on_done "stay", straight from docs/semantics.md. ----
struct BruteAgent {
  int sx, sy, gx, gy, rho;
};
struct BruteResult {
  std::uint64_t states = 0;
  std::uint64_t transitions = 0;
  std::vector<std::uint64_t> level_sizes;
  bool all_done_reached = false;
  bool safe = true;
};
using Pos = std::pair<int, int>;

BruteResult brute_force(const std::vector<std::string>& rows, const std::vector<BruteAgent>& agents, bool parked_static,
                        bool initial_all) {
  const int h = static_cast<int>(rows.size());
  const int w = static_cast<int>(rows[0].size());
  auto free = [&](Pos p) {
    return p.first >= 0 && p.first < w && p.second >= 0 && p.second < h &&
           rows[static_cast<std::size_t>(p.second)][static_cast<std::size_t>(p.first)] == '.';
  };
  auto dist = [](Pos a, Pos b) { return std::abs(a.first - b.first) + std::abs(a.second - b.second); };
  const std::size_t n = agents.size();
  auto done = [&](const std::vector<Pos>& s, std::size_t i) { return s[i] == Pos{agents[i].gx, agents[i].gy}; };
  const std::array<Pos, 4> dirs{{{0, -1}, {0, 1}, {-1, 0}, {1, 0}}};
  auto targets = [&](const std::vector<Pos>& s, std::size_t i) {
    std::vector<Pos> out{s[i]};
    if (done(s, i)) return out;  // a finished agent only stays
    for (Pos d : dirs) {
      const Pos t{s[i].first + d.first, s[i].second + d.second};
      if (!free(t)) continue;
      bool ok = true;
      for (std::size_t j = 0; j < n; ++j) {
        if (j == i || dist(s[i], s[j]) > agents[i].rho) continue;
        // Parked: only p_j is forbidden. Mobile: R_j(1 | p_j), p_j and its
        // free 4-neighbours (t is free, so distance 1 means reachable).
        ok = ok && (parked_static && done(s, j) ? t != s[j] : dist(t, s[j]) > 1);
      }
      if (ok) out.push_back(t);
    }
    return out;
  };
  std::set<std::vector<Pos>> seen;
  std::vector<std::vector<Pos>> frontier;
  if (initial_all) {
    std::vector<Pos> cells;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (free({x, y})) cells.push_back({x, y});
      }
    }
    std::vector<Pos> s(n);
    auto fill = [&](auto&& self, std::size_t i) -> void {
      if (i == n) {
        if (seen.insert(s).second) frontier.push_back(s);
        return;
      }
      for (Pos c : cells) {
        bool taken = false;
        for (std::size_t j = 0; j < i; ++j) taken = taken || s[j] == c;
        if (taken) continue;
        s[i] = c;
        self(self, i + 1);
      }
    };
    fill(fill, 0);
  } else {
    std::vector<Pos> s;
    for (const auto& a : agents) s.push_back({a.sx, a.sy});
    seen.insert(s);
    frontier.push_back(s);
  }
  BruteResult r;
  r.level_sizes.push_back(seen.size());
  while (!frontier.empty()) {
    std::vector<std::vector<Pos>> next;
    for (const auto& s : frontier) {
      bool all_done = true;
      for (std::size_t i = 0; i < n; ++i) all_done = all_done && done(s, i);
      r.all_done_reached = r.all_done_reached || all_done;
      std::vector<std::vector<Pos>> choice(n);
      std::uint64_t product = 1;
      for (std::size_t i = 0; i < n; ++i) {
        choice[i] = targets(s, i);
        product *= choice[i].size();
      }
      r.transitions += product;
      std::vector<std::size_t> k(n, 0);
      for (std::uint64_t m = 0; m < product; ++m) {
        std::uint64_t rest = m;
        std::vector<Pos> t(n);
        for (std::size_t i = 0; i < n; ++i) {
          t[i] = choice[i][rest % choice[i].size()];
          rest /= choice[i].size();
        }
        for (std::size_t i = 0; i < n; ++i) {
          for (std::size_t j = i + 1; j < n; ++j) {
            if (t[i] == t[j] || (t[i] == s[j] && t[j] == s[i])) r.safe = false;
          }
        }
        if (seen.insert(t).second) next.push_back(t);
      }
    }
    if (!next.empty()) r.level_sizes.push_back(seen.size());
    frontier = std::move(next);
  }
  r.states = seen.size();
  return r;
}

// goal_beside_parked_agent.json: "parker" is done on its start [2, 1];
// "visitor" must reach [1, 1], next to it.
const std::vector<std::string> kBesideRows{"######", "#....#", "#....#", "######"};
const std::vector<BruteAgent> kBesideAgents{{2, 1, 2, 1, 2}, {4, 2, 1, 1, 2}};

bool all_done_reachable(const Shield& shield) {
  const JointGraph g = build_joint_graph(shield, Initial::given);
  for (const JointState& s : g.states) {
    bool all = true;
    for (std::size_t i = 0; i < s.positions.size(); ++i) all = all && agent_done(shield.scenario(), s, i);
    if (all) return true;
  }
  return false;
}

TEST(Parked, DefaultIsStaticAndMobileIsOptIn) {
  const Scenario sc = good("goal_beside_parked_agent.json");
  EXPECT_EQ(sc.shield().parked, Parked::static_);
  EXPECT_TRUE(sc.parks_done_agents());
  EXPECT_FALSE(with(sc, Parked::mobile).parks_done_agents());
  EXPECT_NE(with(sc, Parked::mobile), sc);
}

TEST(Parked, ObserveFlagsOnlyDoneAgentsAndOnlyUnderStatic) {
  const Scenario sc = good("goal_beside_parked_agent.json");
  JointState s = initial_state(sc);
  s.positions[1] = sc.grid().index({3, 1});  // visitor next to parker
  ObservationBuffer buf;
  for (const Parked p : {Parked::static_, Parked::mobile}) {
    const Shield shield(with(sc, p));
    const Observation of_visitor = shield.observe(1, s, buf);
    ASSERT_EQ(of_visitor.neighbours.size(), 1u);
    EXPECT_EQ(of_visitor.neighbours[0].parked, p == Parked::static_);  // parker is done
    const Observation of_parker = shield.observe(0, s, buf);
    ASSERT_EQ(of_parker.neighbours.size(), 1u);
    EXPECT_FALSE(of_parker.neighbours[0].parked);  // visitor is not done
  }
}

TEST(Parked, StaticForbidsOnlyTheParkedCell) {
  const Scenario sc = good("goal_beside_parked_agent.json");
  JointState s = initial_state(sc);
  s.positions[1] = sc.grid().index({3, 2});  // below-right of parker [2, 1]
  ObservationBuffer buf;
  const Shield stat(sc);
  const Shield mob(with(sc, Parked::mobile));
  // Up to [3, 1] and left to [2, 2] are next to parker: fine when parked.
  EXPECT_TRUE(stat.is_safe(stat.observe(1, s, buf), Action::up));
  EXPECT_TRUE(stat.is_safe(stat.observe(1, s, buf), Action::left));
  EXPECT_FALSE(mob.is_safe(mob.observe(1, s, buf), Action::up));
  EXPECT_FALSE(mob.is_safe(mob.observe(1, s, buf), Action::left));
  // Into the parked cell itself: never.
  s.positions[1] = sc.grid().index({3, 1});
  EXPECT_FALSE(stat.is_safe(stat.observe(1, s, buf), Action::left));
  EXPECT_FALSE(mob.is_safe(mob.observe(1, s, buf), Action::left));
  // Under on_done "vanish" there is nobody to park: the option does nothing.
  const Scenario vanish(sc.name(), sc.grid(), {sc.agents().begin(), sc.agents().end()}, {}, sc.rewards(),
                        EpisodeSettings{sc.episode().max_steps, OnDone::vanish}, sc.horizons(), ShieldSpec{});
  EXPECT_FALSE(vanish.parks_done_agents());
}

TEST(Parked, WorstCaseSetOfAParkedNeighbourIsItsCell) {
  const Scenario sc = good("goal_beside_parked_agent.json");
  const ReachAtlas atlas(sc.grid(), MotionModel{}, 3);
  const ReachAtlas* atlases[] = {&atlas, nullptr};
  const Cell p = sc.grid().index({2, 1});
  for (const bool parked : {true, false}) {
    const Neighbour n[] = {{0, p, parked}};
    const std::uint8_t none[] = {0};
    const Observation o{1, sc.grid().index({4, 2}), n, std::span<const std::uint8_t>(none, 0)};
    for (int k = 0; k <= 3; ++k) {
      const WorstCaseSet w = worst_case_set(sc, o, atlases, k);
      ASSERT_EQ(w.factors().size(), 1u);
      if (parked) {
        ASSERT_EQ(w.factors()[0].size(), 1u);
        EXPECT_EQ(w.factors()[0][0], p);
      } else {
        EXPECT_EQ(w.factors()[0].size(), atlas.reach(p, k).size());
      }
    }
  }
}

TEST(Parked, GoalBesideAParkedAgentIsReachableOnlyUnderStatic) {
  const Scenario sc = good("goal_beside_parked_agent.json");
  for (const Initial init : {Initial::given, Initial::all}) {
    SCOPED_TRACE(init == Initial::given ? "given" : "all");
    const bool all = init == Initial::all;
    const BruteResult bs = brute_force(kBesideRows, kBesideAgents, true, all);
    const BruteResult bm = brute_force(kBesideRows, kBesideAgents, false, all);
    ASSERT_TRUE(bs.safe);
    ASSERT_TRUE(bm.safe);
    const auto rs = check_exhaustive(Shield(sc), opts(init));
    const auto rm = check_exhaustive(Shield(with(sc, Parked::mobile)), opts(init));
    EXPECT_EQ(rs.verdict, Verdict::certified);
    EXPECT_EQ(rm.verdict, Verdict::certified);
    EXPECT_EQ(rs.states, bs.states);
    EXPECT_EQ(rs.transitions, bs.transitions);
    EXPECT_EQ(rs.level_sizes, bs.level_sizes);
    EXPECT_EQ(rm.states, bm.states);
    EXPECT_EQ(rm.transitions, bm.transitions);
    EXPECT_EQ(rm.level_sizes, bm.level_sizes);
    EXPECT_GE(rs.states, rm.states);
    EXPECT_GT(rs.transitions, rm.transitions);
  }
  // From the given start: the visitor walks round parker under static (7
  // cells), and is shut in three cells under mobile.
  EXPECT_EQ(check_exhaustive(Shield(sc), opts()).states, 7u);
  EXPECT_EQ(check_exhaustive(Shield(with(sc, Parked::mobile)), opts()).states, 3u);
  EXPECT_TRUE(brute_force(kBesideRows, kBesideAgents, true, false).all_done_reached);
  EXPECT_FALSE(brute_force(kBesideRows, kBesideAgents, false, false).all_done_reached);
  EXPECT_TRUE(all_done_reachable(Shield(sc)));
  EXPECT_FALSE(all_done_reachable(Shield(with(sc, Parked::mobile))));
  // Both certified compositionally too.
  EXPECT_EQ(check_compositional(Shield(sc)).verdict, Verdict::certified);
  EXPECT_EQ(check_compositional(Shield(with(sc, Parked::mobile))).verdict, Verdict::certified);
}

TEST(Parked, BruteForceAgreesOnAScenarioWhereAgentsFinishOnTheWay) {
  // Both agents start off their goals, so they park during the run.
  const Scenario sc = good("two_agents_see_each_other.json");
  const std::vector<std::string> rows{"#######", "#.....#", "#.#.#.#", "#.....#", "#######"};
  const std::vector<BruteAgent> agents{{1, 1, 5, 3, 2}, {5, 3, 1, 1, 2}};
  for (const Initial init : {Initial::given, Initial::all}) {
    for (const Parked p : {Parked::static_, Parked::mobile}) {
      SCOPED_TRACE(std::string(init == Initial::given ? "given " : "all ") + std::string(to_string(p)));
      const BruteResult b = brute_force(rows, agents, p == Parked::static_, init == Initial::all);
      ASSERT_TRUE(b.safe);
      const auto r = check_exhaustive(Shield(with(sc, p)), opts(init));
      EXPECT_EQ(r.verdict, Verdict::certified);
      EXPECT_EQ(r.states, b.states);
      EXPECT_EQ(r.transitions, b.transitions);
      EXPECT_EQ(r.level_sizes, b.level_sizes);
    }
  }
}

TEST(Parked, TheBruteForceSeesAViolationWhenOneIsThere) {
  // A blind visitor (rho 0) walks into parker under either option: the
  // brute force is not vacuous, and neither is the exhaustive check.
  std::vector<BruteAgent> blind = kBesideAgents;
  blind[1].rho = 0;
  EXPECT_FALSE(brute_force(kBesideRows, blind, true, false).safe);
  EXPECT_FALSE(brute_force(kBesideRows, blind, false, false).safe);
  const Scenario sc = good("goal_beside_parked_agent.json");
  std::vector<AgentSpec> agents(sc.agents().begin(), sc.agents().end());
  agents[1].sensing_range = 0;
  const Scenario blind_sc(sc.name(), sc.grid(), agents, {}, sc.rewards(), sc.episode(), sc.horizons());
  EXPECT_EQ(check_exhaustive(Shield(blind_sc), opts()).verdict, Verdict::violated);
  EXPECT_EQ(check_exhaustive(Shield(with(blind_sc, Parked::mobile)), opts()).verdict, Verdict::violated);
  // The compositional check fails the (mobile, parked) configuration.
  const CompositionalResult c = check_compositional(Shield(blind_sc));
  EXPECT_EQ(c.verdict, Verdict::inconclusive);
}

TEST(Parked, CompositionalChecksTheParkedFlagOfObserve) {
  // Here flagging the visitor parked is harmless (parker never moves, so the
  // exhaustive check certifies), and the pair configurations, whose flags the
  // check sets itself, would pass: only the premise on observe() sees it.
  const Scenario sc = good("goal_beside_parked_agent.json");
  const test::FlawedShield mutant(Shield(sc), test::Flaw::parks_everyone);
  EXPECT_EQ(check_exhaustive(mutant, opts()).verdict, Verdict::certified);
  const CompositionalResult r = check_compositional(mutant);
  EXPECT_EQ(r.verdict, Verdict::inconclusive);
  EXPECT_NE(r.reason.find("flags agent \"visitor\" parked"), std::string::npos) << r.reason;
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_FALSE(r.pairs[0].witness);
}

TEST(Parked, CompositionalCountsTheParkedConfigurations) {
  const Scenario sc = good("goal_beside_parked_agent.json");
  const CompositionalResult rs = check_compositional(Shield(sc));
  const CompositionalResult rm = check_compositional(Shield(with(sc, Parked::mobile)));
  ASSERT_EQ(rs.verdict, Verdict::certified);
  ASSERT_EQ(rm.verdict, Verdict::certified);
  ASSERT_EQ(rs.pairs.size(), 1u);
  ASSERT_EQ(rm.pairs.size(), 1u);
  // Ordered pairs of distinct free cells within Chebyshev distance 2 on the
  // 4 x 2 room, counted here directly.
  std::uint64_t cell_pairs = 0;
  for (int x1 = 1; x1 <= 4; ++x1) {
    for (int y1 = 1; y1 <= 2; ++y1) {
      for (int x2 = 1; x2 <= 4; ++x2) {
        for (int y2 = 1; y2 <= 2; ++y2) {
          if ((x1 != x2 || y1 != y2) && std::abs(x1 - x2) <= 2 && std::abs(y1 - y2) <= 2) ++cell_pairs;
        }
      }
    }
  }
  EXPECT_EQ(rm.pairs[0].configurations, cell_pairs);
  EXPECT_EQ(rm.pairs[0].parked_configurations, 0u);
  EXPECT_EQ(rs.pairs[0].configurations, 3 * cell_pairs);  // (mobile, mobile), (mobile, parked), (parked, mobile)
  EXPECT_EQ(rs.pairs[0].parked_configurations, 2 * cell_pairs);
  EXPECT_EQ(rs.configurations - rm.configurations, 2 * cell_pairs);
}

}  // namespace
}  // namespace pshield
