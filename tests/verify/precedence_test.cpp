// The precedence rule (docs/semantics.md, "The precedence rule"): a mobile
// neighbour forbids its own cell and a cell both could enter only when its
// move into it outranks the agent's own. The exhaustive check is held against
// an independent brute force written from that text alone; a one-cell bay in
// a corridor lets one agent pass another under precedence but not under the
// paper rule, both certified; the sensing condition (rho >= 2 for both) is
// tight: with rho 1 for one agent the verifier finds the collision.

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "pshield/models/scenario_io.hpp"
#include "pshield/synth/winning.hpp"
#include "pshield/verify/compositional.hpp"
#include "pshield/verify/exhaustive.hpp"
#include "verify_support.hpp"

namespace pshield {
namespace {

using test::good;
using test::opts;

Scenario with(const Scenario& sc, Rule r) {
  ShieldSpec spec = sc.shield();
  spec.rule = r;
  return sc.with_shield(spec);
}

Scenario with_ranges(const Scenario& sc, int r0, int r1) {
  std::vector<AgentSpec> agents(sc.agents().begin(), sc.agents().end());
  agents[0].sensing_range = r0;
  agents[1].sensing_range = r1;
  return Scenario(sc.name(), sc.grid(), agents, {sc.coins().begin(), sc.coins().end()}, sc.rewards(), sc.episode(),
                  sc.horizons(), sc.shield());
}

// ---- An independent brute force: 4-connected goal agents, no coins,
// on_done "stay", parked "static", written from docs/semantics.md. ----
struct BruteAgent {
  int sx, sy, gx, gy, rho;
};
struct BruteResult {
  std::uint64_t states = 0;
  std::uint64_t transitions = 0;
  bool all_done_reached = false;
  bool safe = true;
};
using Pos = std::pair<int, int>;

// E > S > W > N (the diagonals do not occur for 4-connected agents).
int rank4(Pos d) {
  if (d == Pos{1, 0}) return 4;
  if (d == Pos{0, 1}) return 3;
  if (d == Pos{-1, 0}) return 2;
  if (d == Pos{0, -1}) return 1;
  return 0;
}

BruteResult brute_force(const std::vector<std::string>& rows, const std::vector<BruteAgent>& agents, bool precedence) {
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
    if (done(s, i)) return out;
    for (Pos d : dirs) {
      const Pos t{s[i].first + d.first, s[i].second + d.second};
      if (!free(t)) continue;
      bool ok = true;
      for (std::size_t j = 0; j < n; ++j) {
        if (j == i || dist(s[i], s[j]) > agents[i].rho) continue;
        if (t == s[j]) {
          ok = false;  // the neighbour's own cell, parked or not
        } else if (!done(s, j) && dist(t, s[j]) == 1) {
          // t is free and next to p_j: j could enter it.
          const Pos theirs{t.first - s[j].first, t.second - s[j].second};
          ok = ok && precedence && rank4(d) > rank4(theirs);
        }
      }
      if (ok) out.push_back(t);
    }
    return out;
  };
  std::set<std::vector<Pos>> seen;
  std::vector<std::vector<Pos>> frontier;
  {
    std::vector<Pos> s;
    for (const auto& a : agents) s.push_back({a.sx, a.sy});
    seen.insert(s);
    frontier.push_back(s);
  }
  BruteResult r;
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
      for (std::uint64_t m = 0; m < product; ++m) {
        std::uint64_t rest = m;
        std::vector<Pos> t(n);
        for (std::size_t i = 0; i < n; ++i) {
          t[i] = choice[i][rest % choice[i].size()];
          rest /= choice[i].size();
        }
        bool conflict = false;
        for (std::size_t i = 0; i < n; ++i) {
          for (std::size_t j = i + 1; j < n; ++j) {
            if (t[i] == t[j] || (t[i] == s[j] && t[j] == s[i])) conflict = true;
          }
        }
        if (conflict) {
          r.safe = false;
          continue;
        }
        if (seen.insert(t).second) next.push_back(t);
      }
    }
    frontier = std::move(next);
  }
  r.states = seen.size();
  return r;
}

const std::vector<std::string> kBayRows{"#########", "#.......#", "####.####", "#########"};
const std::vector<BruteAgent> kBayAgents{{1, 1, 7, 1, 2}, {4, 2, 1, 1, 2}};
const std::vector<std::string> kLoopRows{"#######", "#.....#", "#.#.#.#", "#.....#", "#######"};
const std::vector<BruteAgent> kLoopAgents{{1, 1, 5, 3, 2}, {5, 3, 1, 1, 2}};

bool all_done_reachable(const Shield& shield) {
  const JointGraph g = build_joint_graph(shield, Initial::given);
  for (const JointState& s : g.states) {
    bool all = true;
    for (std::size_t i = 0; i < s.positions.size(); ++i) all = all && agent_done(shield.scenario(), s, i);
    if (all) return true;
  }
  return false;
}

bool allows(const Shield& sh, const JointState& s, std::size_t i, Action a) {
  ObservationBuffer buf;
  return sh.is_safe(sh.observe(i, s, buf), a);
}

TEST(Precedence, DefaultIsPaperAndTheOptionRoundTrips) {
  const Scenario paper = good("two_agents_see_each_other.json");
  EXPECT_EQ(paper.shield().rule, Rule::paper);
  const Scenario prec = good("two_agents_precedence.json");
  EXPECT_EQ(prec.shield().rule, Rule::precedence);
  EXPECT_EQ(with(paper, Rule::precedence).shield().rule, Rule::precedence);
  EXPECT_NE(canonical_scenario_text(prec), canonical_scenario_text(paper));
  EXPECT_NE(canonical_scenario_text(prec).find(R"("rule":"precedence")"), std::string::npos);
  EXPECT_EQ(parse_scenario(save_scenario_text(prec), "again.json", "."), prec);
  EXPECT_EQ(to_string(Rule::paper), "paper");
  EXPECT_EQ(rule_from_string("precedence"), Rule::precedence);
  EXPECT_FALSE(rule_from_string("polite"));
}

TEST(Precedence, DirectionRanksAreATotalOrderWithOrthogonalsFirst) {
  std::set<int> ranks;
  for (Action a : {Action::up, Action::down, Action::left, Action::right, Action::up_left, Action::up_right,
                   Action::down_left, Action::down_right}) {
    ranks.insert(direction_rank(delta(a)));
  }
  EXPECT_EQ(ranks.size(), 8u);
  EXPECT_EQ(direction_rank(delta(Action::stay)), 0);
  EXPECT_GT(direction_rank(delta(Action::right)), direction_rank(delta(Action::down)));
  EXPECT_GT(direction_rank(delta(Action::down)), direction_rank(delta(Action::left)));
  EXPECT_GT(direction_rank(delta(Action::left)), direction_rank(delta(Action::up)));
  EXPECT_GT(direction_rank(delta(Action::up)), direction_rank(delta(Action::down_right)));
  EXPECT_GT(direction_rank(delta(Action::down_right)), direction_rank(delta(Action::down_left)));
  EXPECT_GT(direction_rank(delta(Action::down_left)), direction_rank(delta(Action::up_left)));
  EXPECT_GT(direction_rank(delta(Action::up_left)), direction_rank(delta(Action::up_right)));
  EXPECT_EQ(direction_rank(delta(Action::up_right)), 1);
}

TEST(Precedence, MasksBesideTheBayAndOneCellBehind) {
  const Scenario sc = good("bay_corridor_precedence.json");
  const Grid& g = sc.grid();
  const Shield prec(sc);
  const Shield paper(with(sc, Rule::paper));
  JointState s = initial_state(sc);
  // "through" at [3, 1], "bayer" in the bay [4, 2]: [4, 1] is in bayer's reach.
  s.positions[0] = g.index({3, 1});
  EXPECT_TRUE(allows(prec, s, 0, Action::right));    // E (rank 8) beats bayer's N (5)
  EXPECT_FALSE(allows(paper, s, 0, Action::right));  // the paper rule: never next to a mobile neighbour
  EXPECT_FALSE(allows(prec, s, 1, Action::up));      // bayer yields
  EXPECT_FALSE(allows(paper, s, 1, Action::up));
  // Following one cell behind: bayer at [5, 1], through moves from [3, 1] to [4, 1].
  s.positions[1] = g.index({5, 1});
  EXPECT_TRUE(allows(prec, s, 0, Action::right));  // E beats bayer's W
  EXPECT_FALSE(allows(paper, s, 0, Action::right));
  EXPECT_FALSE(allows(prec, s, 1, Action::left));  // and bayer may not come back into it
  // The neighbour's own cell is forbidden under either rule.
  s.positions[0] = g.index({4, 1});
  EXPECT_FALSE(allows(prec, s, 0, Action::right));
  EXPECT_FALSE(allows(paper, s, 0, Action::right));
  EXPECT_FALSE(allows(prec, s, 1, Action::left));
}

TEST(Precedence, TheTwoArgumentForbidsIsTheConservativeWorstCase) {
  const Scenario sc = good("bay_corridor_precedence.json");
  const Grid& g = sc.grid();
  for (const Rule rule : {Rule::paper, Rule::precedence}) {
    const Shield sh(with(sc, rule));
    for (Cell q = 0; q < g.cell_count(); ++q) {
      if (!g.is_free(q)) continue;
      for (const bool parked : {false, true}) {
        const Neighbour n{1, q, parked};
        for (Cell self = 0; self < g.cell_count(); ++self) {
          if (!g.is_free(self) || self == q) continue;
          for (Cell t = 0; t < g.cell_count(); ++t) {
            if (!g.is_free(t)) continue;
            if (sh.forbids(n, self, t)) {
              EXPECT_TRUE(sh.forbids(n, t));
            }
            if (rule == Rule::paper) {
              EXPECT_EQ(sh.forbids(n, self, t), sh.forbids(n, t));
            }
          }
        }
      }
    }
  }
}

TEST(Precedence, TheBayLetsOneAgentPassOnlyUnderPrecedence) {
  const Scenario sc = good("bay_corridor_precedence.json");
  const Shield prec(sc);
  const Shield paper(with(sc, Rule::paper));
  const BruteResult bp = brute_force(kBayRows, kBayAgents, true);
  const BruteResult bq = brute_force(kBayRows, kBayAgents, false);
  ASSERT_TRUE(bp.safe);
  ASSERT_TRUE(bq.safe);
  const auto rp = check_exhaustive(prec, opts());
  const auto rq = check_exhaustive(paper, opts());
  EXPECT_EQ(rp.verdict, Verdict::certified);
  EXPECT_EQ(rq.verdict, Verdict::certified);
  EXPECT_EQ(rp.states, bp.states);
  EXPECT_EQ(rp.transitions, bp.transitions);
  EXPECT_EQ(rq.states, bq.states);
  EXPECT_EQ(rq.transitions, bq.transitions);
  EXPECT_GT(rp.states, rq.states);
  // Both finish only under precedence: "through" passes the bay while
  // "bayer" waits in it; under the paper rule it can never pass.
  EXPECT_TRUE(bp.all_done_reached);
  EXPECT_FALSE(bq.all_done_reached);
  EXPECT_TRUE(all_done_reachable(prec));
  EXPECT_FALSE(all_done_reachable(paper));
  for (const Initial init : {Initial::given, Initial::all}) {
    EXPECT_EQ(check_exhaustive(prec, opts(init)).verdict, Verdict::certified);
    EXPECT_EQ(check_exhaustive(paper, opts(init)).verdict, Verdict::certified);
  }
  EXPECT_EQ(check_compositional(prec).verdict, Verdict::certified);
  EXPECT_EQ(check_compositional(paper).verdict, Verdict::certified);
}

TEST(Precedence, BruteForceAgreesOnTheLoop) {
  const Scenario sc = good("two_agents_precedence.json");
  for (const Rule rule : {Rule::paper, Rule::precedence}) {
    SCOPED_TRACE(std::string(to_string(rule)));
    const BruteResult b = brute_force(kLoopRows, kLoopAgents, rule == Rule::precedence);
    ASSERT_TRUE(b.safe);
    const auto r = check_exhaustive(Shield(with(sc, rule)), opts());
    EXPECT_EQ(r.verdict, Verdict::certified);
    EXPECT_EQ(r.states, b.states);
    EXPECT_EQ(r.transitions, b.transitions);
  }
}

TEST(Precedence, RangeOneForOneAgentIsACounterexample) {
  // The paper rule is certified with ranges (2, 1); the precedence rule is
  // not: agent b, lower-ranked and two cells away, does not see a.
  const Scenario sc = good("two_agents_precedence.json");
  for (const auto& [r0, r1] : {std::pair{2, 1}, std::pair{1, 2}, std::pair{1, 1}}) {
    SCOPED_TRACE(std::to_string(r0) + "," + std::to_string(r1));
    const Scenario narrow = with_ranges(sc, r0, r1);
    EXPECT_EQ(check_exhaustive(Shield(with(narrow, Rule::paper)), opts()).verdict,
              r0 + r1 >= 3 ? Verdict::certified : Verdict::violated);
    const auto r = check_exhaustive(Shield(narrow), opts());
    ASSERT_EQ(r.verdict, Verdict::violated);
    ASSERT_TRUE(r.counterexample);
    EXPECT_EQ(r.counterexample->violation.kind, ViolationKind::vertex_conflict);
    std::vector<BruteAgent> agents = kLoopAgents;
    agents[0].rho = r0;
    agents[1].rho = r1;
    EXPECT_FALSE(brute_force(kLoopRows, agents, true).safe);
    EXPECT_NE(check_compositional(Shield(narrow)).verdict, Verdict::certified);
  }
  // Range 2 for both: certified both ways.
  EXPECT_EQ(check_exhaustive(Shield(sc), opts(Initial::all)).verdict, Verdict::certified);
  EXPECT_EQ(check_compositional(Shield(sc)).verdict, Verdict::certified);
}

TEST(Precedence, TheShippedRangeOneScenariosFailUnderPrecedence) {
  // diagonal_agents_eight_connected has ranges (1, 2): fine for the paper
  // rule (S), not for precedence (P); the SPIN cross-check agrees.
  const Scenario diag = good("diagonal_agents_eight_connected.json");
  EXPECT_EQ(check_exhaustive(Shield(diag), opts()).verdict, Verdict::certified);
  EXPECT_EQ(check_exhaustive(Shield(with(diag, Rule::precedence)), opts()).verdict, Verdict::violated);
  EXPECT_NE(check_compositional(Shield(with(diag, Rule::precedence))).verdict, Verdict::certified);
  // With range 2 for both it is certified under precedence as well.
  EXPECT_EQ(check_exhaustive(Shield(with(with_ranges(diag, 2, 2), Rule::precedence)), opts(Initial::all)).verdict,
            Verdict::certified);
}

TEST(Precedence, EightConnectedAndMixedPairsWithRangeTwo) {
  // rho >= 2 for both agents suffices for every pair of motion models
  // (THEOREM.md, Lemma 5p), checked here on an open room from every start.
  const Scenario base = good("two_agents_precedence.json");
  const Grid room(5, 4, std::vector<std::uint8_t>(20, 0));
  for (const auto& [m0, m1] : {std::pair{MotionModel::Kind::four_connected, MotionModel::Kind::eight_connected},
                               std::pair{MotionModel::Kind::eight_connected, MotionModel::Kind::eight_connected},
                               std::pair{MotionModel::Kind::eight_connected, MotionModel::Kind::four_connected}}) {
    std::vector<AgentSpec> agents(base.agents().begin(), base.agents().end());
    agents[0].motion = MotionModel(m0);
    agents[1].motion = MotionModel(m1);
    agents[0].start = room.index({0, 0});
    agents[0].task = GoalTask{room.index({4, 3})};
    agents[1].start = room.index({4, 3});
    agents[1].task = GoalTask{room.index({0, 0})};
    const Scenario sc("room", room, agents, {}, base.rewards(), base.episode(), base.horizons(), base.shield());
    SCOPED_TRACE(std::string(agents[0].motion.name()) + " with " + std::string(agents[1].motion.name()));
    EXPECT_EQ(check_exhaustive(Shield(sc), opts(Initial::all)).verdict, Verdict::certified);
    EXPECT_EQ(check_compositional(Shield(sc)).verdict, Verdict::certified);
    EXPECT_EQ(check_exhaustive(Shield(with_ranges(sc, 2, 1)), opts(Initial::all)).verdict, Verdict::violated);
  }
}

}  // namespace
}  // namespace pshield
