#include "pshield/verify/exhaustive.hpp"
#include "pshield/verify/compositional.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <new>
#include <stdexcept>

#include "pshield/models/scenario_io.hpp"
#include "test_support.hpp"
#include "verify_support.hpp"

namespace pshield {
namespace {

using test::opts;

using test::good;

Scenario inline_scenario(const std::string& body) {
  return parse_scenario(R"({"format": "pshield-scenario/1", "name": "t", )" + body + "}", "t.json", ".");
}

// The trace replays through T: every step leads to the next state, and the
// last transition breaks the property as the counterexample says.
void expect_replays(const Scenario& sc, const Counterexample& cex) {
  ASSERT_EQ(cex.states.size(), cex.actions.size() + 1);
  ASSERT_FALSE(cex.actions.empty());
  for (std::size_t t = 0; t + 1 < cex.states.size(); ++t) {
    EXPECT_EQ(step(sc, cex.states[t], cex.actions[t]).next, cex.states[t + 1]) << "step " << t;
    if (t + 2 < cex.states.size()) {
      EXPECT_FALSE(transition_violation(sc, cex.states[t], cex.actions[t]));
    }
  }
  const auto v = transition_violation(sc, cex.states[cex.states.size() - 2], cex.actions.back());
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, cex.violation);
}

// The real shield, until its allowed() has been asked `after` times; then
// it throws (as a search that runs out of memory in a worker does).
template <typename E>
class ThrowingShield {
 public:
  ThrowingShield(Shield real, int after) : real_(std::move(real)), left_(std::make_shared<std::atomic<int>>(after)) {}
  const Scenario& scenario() const { return real_.scenario(); }
  ThrowingShield restricted_to(std::span<const std::size_t> agents) const {
    ThrowingShield out(real_.restricted_to(agents), 0);
    out.left_ = left_;
    return out;
  }
  Observation observe(std::size_t i, const JointState& s, ObservationBuffer& buf) const {
    return real_.observe(i, s, buf);
  }
  ActionMask allowed(const Observation& o) const {
    if (left_->fetch_sub(1) <= 0) throw E("injected");
    return real_.allowed(o);
  }

 private:
  Shield real_;
  std::shared_ptr<std::atomic<int>> left_;
};

struct InjectedBadAlloc : std::bad_alloc {
  explicit InjectedBadAlloc(const char*) {}
};

// An exception in a worker thread reaches the caller (it used to call
// std::terminate): out of memory as pshield.verify.E001, anything else as
// itself, on one thread and on two.
TEST(Exhaustive, AWorkerThatThrowsStopsTheSearchCleanly) {
  const Scenario sc = good("two_agents_see_each_other.json");
  for (unsigned threads : {1U, 2U, 4U}) {
    for (int after : {0, 3, 50}) {
      SCOPED_TRACE("threads " + std::to_string(threads) + ", after " + std::to_string(after));
      const ThrowingShield<InjectedBadAlloc> oom(Shield(sc), after);
      test::expect_error([&] { (void)check_exhaustive(oom, opts(Initial::all, threads)); }, errc::verify_budget);
      const ThrowingShield<std::logic_error> bug(Shield(sc), after);
      EXPECT_THROW((void)check_exhaustive(bug, opts(Initial::all, threads)), std::logic_error);
    }
  }
}

TEST(Exhaustive, TwoAgentsThatSeeEachOtherAreSafe) {
  const Shield shield(good("two_agents_see_each_other.json"));
  for (Initial init : {Initial::given, Initial::all}) {
    const auto r = check_exhaustive(shield, opts(init));
    EXPECT_EQ(r.verdict, Verdict::certified) << to_string(init);
    EXPECT_FALSE(r.counterexample);
    EXPECT_GT(r.states, 1u);
    EXPECT_EQ(r.level_sizes.back(), r.states);
  }
}

TEST(Exhaustive, TwoBlindAgentsTwoCellsApartCollide) {
  const Scenario sc = good("blind_agents_two_apart_collide.json");
  const auto r = check_exhaustive(Shield(sc), opts());
  ASSERT_EQ(r.verdict, Verdict::violated);
  ASSERT_TRUE(r.counterexample);
  EXPECT_EQ(r.counterexample->violation.kind, ViolationKind::vertex_conflict);
  EXPECT_EQ(r.counterexample->violation.cell, sc.grid().index({2, 1}));
  EXPECT_EQ(r.counterexample->actions.size(), 1u);  // shortest: the first step
  expect_replays(sc, *r.counterexample);
}

TEST(Exhaustive, BlindAgentWalksIntoANeighbourThatStays) {
  const Scenario sc = good("blind_agent_walks_into_staying_neighbour.json");
  const auto r = check_exhaustive(Shield(sc), opts());
  ASSERT_EQ(r.verdict, Verdict::violated);
  const auto& cex = *r.counterexample;
  EXPECT_EQ(cex.violation.kind, ViolationKind::vertex_conflict);
  EXPECT_EQ(cex.actions[0][0], Action::right);  // the blind agent moves
  EXPECT_EQ(cex.actions[0][1], Action::stay);   // the one that sees it stays
  expect_replays(sc, cex);
}

TEST(Exhaustive, CountsAreExactOnAHandCountedInstance) {
  // One agent on ". .": W_0 (all) = both cells; from each, stay or move.
  const Scenario one =
      inline_scenario(R"("map": {"rows": [".."]}, "agents": [{"name": "a", "start": [0, 0], "goal": [1, 0]}])");
  const auto r = check_exhaustive(Shield(one), opts(Initial::all));
  EXPECT_EQ(r.states, 2u);
  // From [0,0]: stay, right. From [1,0] the agent is at its goal: done, only stay.
  EXPECT_EQ(r.transitions, 3u);
  EXPECT_EQ(r.depth, 0u);
  // Two agents on "...", both seeing (range 2): from the given start A..B
  // A can only go right when B cannot reach that cell.
  const Scenario two = inline_scenario(
      R"("map": {"rows": ["..."]}, "agents": [{"name": "a", "start": [0, 0], "goal": [2, 0]}, {"name": "b", "start": [2, 0], "goal": [0, 0]}])");
  const auto g = check_exhaustive(Shield(two), opts());
  // Every agent sees the other and the middle cell is in both reach sets:
  // both must stay forever.
  EXPECT_EQ(g.verdict, Verdict::certified);
  EXPECT_EQ(g.states, 1u);
  EXPECT_EQ(g.transitions, 1u);
  EXPECT_EQ(g.level_sizes, (std::vector<std::uint64_t>{1}));
}

TEST(Exhaustive, LevelsGrowToTheFixpoint) {
  const Scenario sc = good("two_agents_see_each_other.json");
  const auto r = check_exhaustive(Shield(sc), opts());
  ASSERT_EQ(r.level_sizes.size(), r.depth + 1);
  for (std::size_t t = 1; t < r.level_sizes.size(); ++t) EXPECT_GT(r.level_sizes[t], r.level_sizes[t - 1]);
  EXPECT_EQ(r.level_sizes.front(), 1u);
}

TEST(Exhaustive, ThreadsGiveTheSameFigures) {
  for (const char* name :
       {"two_agents_see_each_other.json", "coin_hazard_passage.json", "blind_agents_two_apart_collide.json"}) {
    const Shield shield(good(name));
    const auto a = check_exhaustive(shield, opts(Initial::all, 1));
    const auto b = check_exhaustive(shield, opts(Initial::all, 2));
    EXPECT_EQ(a.verdict, b.verdict) << name;
    EXPECT_EQ(a.states, b.states) << name;
    EXPECT_EQ(a.transitions, b.transitions) << name;
    EXPECT_EQ(a.level_sizes, b.level_sizes) << name;
    ASSERT_EQ(a.counterexample.has_value(), b.counterexample.has_value());
    if (a.counterexample) {
      EXPECT_EQ(a.counterexample->states, b.counterexample->states);
    }
  }
  // Large enough (about 250,000 states) for both threads to take chunks.
  const Scenario open = inline_scenario(
      R"("map": {"rows": ["........", "........", "........", "........", "........", "........", "........", "........"]},
         "agents": [{"name": "a", "start": [0, 0], "goal": [7, 7]}, {"name": "b", "start": [7, 0], "goal": [0, 7]},
                    {"name": "c", "start": [3, 3], "goal": [4, 0]}])");
  const Shield big(open);
  for (Initial init : {Initial::given, Initial::all}) {
    const auto a = check_exhaustive(big, opts(init, 1));
    const auto b = check_exhaustive(big, opts(init, 2));
    EXPECT_GT(a.states, 200'000u);
    EXPECT_EQ(a.states, b.states);
    EXPECT_EQ(a.transitions, b.transitions);
    EXPECT_EQ(a.level_sizes, b.level_sizes);
  }
}

TEST(Exhaustive, StateBudgetStopsBeforeAllocating) {
  const Shield shield(good("two_agents_see_each_other.json"));
  const std::string err =
      test::expect_error([&] { (void)check_exhaustive(shield, opts(Initial::given, 1, 10)); }, errc::verify_budget);
  EXPECT_NE(err.find("--method compositional"), std::string::npos);
}

TEST(Exhaustive, CoinsAndVanishingAgentsAreTracked) {
  const Scenario sc = good("coin_hazard_passage.json");
  const auto r = check_exhaustive(Shield(sc), opts());
  EXPECT_EQ(r.verdict, Verdict::certified);
  // The red agent collects coins: some reachable states lack them.
  EXPECT_GT(r.states, 10u);
  const Scenario v = inline_scenario(
      R"("map": {"rows": ["...."]}, "agents": [{"name": "a", "start": [0, 0], "goal": [1, 0], "sensing_range": 2}], "episode": {"on_done": "vanish"})");
  const auto rv = check_exhaustive(Shield(v), opts());
  // [0,0] on the grid, then [1,0] vanished: two states.
  EXPECT_EQ(rv.states, 2u);
}

TEST(TransitionViolation, NamesEachClause) {
  const Scenario sc = inline_scenario(
      R"("map": {"rows": ["#...", "...."]}, "agents": [{"name": "a", "start": [1, 0], "goal": [2, 1], "sensing_range": 0},
         {"name": "b", "start": [2, 0], "goal": [1, 1], "sensing_range": 0}, {"name": "c", "start": [3, 1], "coins": "red"}],
         "coins": [{"at": [3, 0], "color": "red"}])");
  const JointState s = initial_state(sc);
  using A = Action;
  EXPECT_EQ(transition_violation(sc, s, std::vector{A::left, A::stay, A::stay})->kind, ViolationKind::blocked_cell);
  EXPECT_EQ(transition_violation(sc, s, std::vector{A::stay, A::right, A::stay})->kind, ViolationKind::hazard);
  EXPECT_EQ(transition_violation(sc, s, std::vector{A::right, A::left, A::stay})->kind, ViolationKind::swap);
  EXPECT_EQ(transition_violation(sc, s, std::vector{A::right, A::stay, A::stay})->kind, ViolationKind::vertex_conflict);
  EXPECT_FALSE(transition_violation(sc, s, std::vector{A::down, A::down, A::up}));
}

}  // namespace
}  // namespace pshield

namespace pshield {
namespace {

// The sufficient condition of docs/semantics.md (min range >= 1, max >= 2)
// holds for fleets of one motion model; for a 4- and an 8-connected agent it
// is not enough
// (proofs/THEOREM.md): at Manhattan 3 and Chebyshev 2 neither sees the other,
// and both can step onto [1, 0].
TEST(Exhaustive, MixedMotionPairMeetingTheFourConnectedConditionCollides) {
  const Scenario sc = good("mixed_motion_pair_collides.json");
  const auto r = check_exhaustive(Shield(sc), opts());
  ASSERT_EQ(r.verdict, Verdict::violated);
  EXPECT_EQ(r.counterexample->violation.kind, ViolationKind::vertex_conflict);
  EXPECT_EQ(r.counterexample->violation.cell, sc.grid().index({1, 0}));
  expect_replays(sc, *r.counterexample);
  EXPECT_EQ(check_compositional(Shield(sc)).verdict, Verdict::inconclusive);
}

}  // namespace
}  // namespace pshield

namespace pshield {
namespace {

TEST(Exhaustive, SkippingCompleteLayersKeepsEveryFigure) {
  const Scenario sc = inline_scenario(
      R"("map": {"rows": ["....", ".#..", "...."]}, "agents": [{"name": "a", "start": [0, 0], "goal": [3, 2]},
         {"name": "b", "start": [3, 0], "goal": [0, 2]}, {"name": "c", "start": [0, 2], "goal": [3, 0], "sensing_range": 3}])");
  const Shield shield(sc);
  for (Initial init : {Initial::given, Initial::all}) {
    ExhaustiveOptions fast = opts(init);
    ExhaustiveOptions slow = opts(init);
    slow.skip_complete_layers = false;
    const auto a = check_exhaustive(shield, fast);
    const auto b = check_exhaustive(shield, slow);
    EXPECT_EQ(a.states, b.states);
    EXPECT_EQ(a.transitions, b.transitions);
    EXPECT_EQ(a.level_sizes, b.level_sizes);
    EXPECT_LE(a.enumerated, b.enumerated);
    EXPECT_EQ(b.enumerated, b.transitions);  // every successor generated once per transition
  }
}

}  // namespace
}  // namespace pshield

namespace pshield {
namespace {

TEST(Exhaustive, ImplicitFrontiersGiveTheSameFiguresAndTrace) {
  for (const char* name :
       {"two_agents_see_each_other.json", "coin_hazard_passage.json", "mixed_motion_pair_collides.json"}) {
    const Shield shield(good(name));
    for (Initial init : {Initial::given, Initial::all}) {
      for (unsigned threads : {1U, 2U}) {
        ExhaustiveOptions a = opts(init, threads);
        ExhaustiveOptions b = opts(init, threads);
        b.frontier_cap = 1;  // every level beyond one state is scanned
        const auto ra = check_exhaustive(shield, a);
        const auto rb = check_exhaustive(shield, b);
        EXPECT_EQ(ra.verdict, rb.verdict) << name;
        EXPECT_EQ(ra.states, rb.states) << name;
        EXPECT_EQ(ra.transitions, rb.transitions) << name;
        EXPECT_EQ(ra.level_sizes, rb.level_sizes) << name;
        ASSERT_EQ(ra.counterexample.has_value(), rb.counterexample.has_value());
        if (ra.counterexample) {
          EXPECT_EQ(ra.counterexample->states, rb.counterexample->states);
        }
      }
    }
  }
}

}  // namespace
}  // namespace pshield
