// The paper's method and its parts: the worst-case game of MB-FH-IQL
// (exact and sampled), the conflict protocol, the Ours and DMPS controllers.
#include "pshield/runtime/ours.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <stdexcept>

#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/runtime/instances.hpp"
#include "random_scenario.hpp"
#include "test_support.hpp"

namespace pshield {
namespace {

Scenario parse(const std::string& text) {
  return parse_scenario(text, "t.json", ".");
}

// Q^tr by Q-learning with the given seed, as the benchmarks pretrain.
PretrainedFleet q_learned(const Scenario& sc, std::uint64_t seed) {
  PretrainSettings pre;
  pre.seed = seed;
  return pretrain_fleet(sc, PretrainMethod::q_learning, pre);
}

// Ours at the scenario's horizons (k_stat, k_dyna).
OursSettings at_horizons(const Scenario& sc) {
  OursSettings os;
  os.stat.horizon = sc.horizons().stat;
  os.dyna.horizon = sc.horizons().dyna;
  return os;
}

// A one-cell corridor with a passing bay two cells deep under its middle.
// The shield forbids entering any cell a neighbour can reach in one step, so
// a bay one cell deep lets nobody pass: the yielding agent must get two
// cells out of the corridor, which is what the protocol's two conservative
// steps (the second never moving back) do.
const char* kHeadOn = R"({"format": "pshield-scenario/1", "name": "head-on",
    "map": {"rows": ["#######", "#.....#", "###.###", "###.###", "#######"]},
    "agents": [{"name": "a", "start": [1, 1], "goal": [5, 1]}, {"name": "b", "start": [5, 1], "goal": [1, 1]}],
    "episode": {"max_steps": 100}, "shield": {"k_stat": 7, "k_dyna": 2}})";

// Reaches for 100 seeds of the head-on corridor with the bay, for Ours with
// the given protocol and r_shield, and for MIS.
struct BayRuns {
  int ours_reached = 0;
  int mis_reached = 0;
  std::uint64_t activations = 0;
};
BayRuns run_bay(ProtocolKind kind, DynamicGameSettings::Penalty penalty) {
  const Scenario sc = parse(kHeadOn);
  const Shield shield(sc);
  BayRuns out;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const PretrainedFleet fleet = q_learned(sc, seed);
    OursSettings os = at_horizons(sc);
    os.protocol_kind = kind;
    os.dyna.penalty = penalty;
    OursController ours(shield, fleet, os);
    const Episode e = run_episode(shield, ours, {.seed = seed, .record_trace = false});
    EXPECT_EQ(e.result.collisions, 0u);
    if (e.result.steps) ++out.ours_reached;
    out.activations += e.result.protocol_activations;
    MisController mis(fleet);
    const Episode m = run_episode(shield, mis, {.seed = seed, .record_trace = false});
    if (m.result.steps) ++out.mis_reached;
  }
  return out;
}

TEST(Protocol, ResolvesTheHeadOnCorridorMeetingWhereMisStaysStuck) {
  // The paper's Algorithm 2 with the collision-priced r_shield.
  const BayRuns paper = run_bay(ProtocolKind::paper, DynamicGameSettings::Penalty::collision);
  EXPECT_GE(paper.ours_reached, 95);
  EXPECT_EQ(paper.mis_reached, 0);
  EXPECT_GT(paper.activations, 100u);  // the protocol did the work
  // The priority protocol (the default): roles by rank, so the bay is only
  // used when the agent on the bay's side yields; a wrong order waits for
  // the next epoch (docs/algorithms.md). Measured: 98 of 100.
  const BayRuns priority = run_bay(ProtocolKind::priority, DynamicGameSettings::Penalty::paper);
  std::cout << "bay: paper protocol " << paper.ours_reached << "/100, priority " << priority.ours_reached << "/100\n";
  EXPECT_GE(priority.ours_reached, 80);
  EXPECT_GT(priority.activations, 100u);
}

// The two-lane head-on meeting: a 7 x 2 corridor, "west" from its west end
// to its east end in the northern lane and "east" the other way, at the
// given sensing range; `shield` extra members of the scenario's "shield"
// object (none: the scenario's defaults).
Scenario two_lane_head_on(int range, const std::string& shield = "") {
  const std::string r = std::to_string(range);
  return parse(R"({"format": "pshield-scenario/1", "name": "two-lane",
      "map": {"rows": [".......", "......."]},
      "agents": [{"name": "west", "start": [0, 0], "goal": [6, 0], "sensing_range": )" +
               r + R"(},
                 {"name": "east", "start": [6, 0], "goal": [0, 0], "sensing_range": )" +
               r + R"(}])" + (shield.empty() ? "" : R"(, "shield": {)" + shield + "}") + "}");
}

// More sensing never hurts: the two-lane head-on meeting, ranges 2, 4, 6.
TEST(Protocol, TwoLaneHeadOnFinishesAtEverySensingRange) {
  for (int range : {2, 4, 6}) {
    const Scenario sc = two_lane_head_on(range);
    const Shield shield(sc);
    int reached = 0;
    int steps = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const PretrainedFleet fleet = q_learned(sc, seed);
      OursController ours(shield, fleet, {});
      const Episode e = run_episode(shield, ours, {.seed = seed});
      EXPECT_EQ(e.result.collisions, 0u);
      if (e.result.steps) {
        ++reached;
        steps += *e.result.steps;
      }
    }
    EXPECT_EQ(reached, 20) << "range " << range;
    EXPECT_LE(steps, 20 * 16) << "range " << range;  // the optimum is 8
  }
}

// The paper's scenarios: every agent of every episode finishes.
TEST(Protocol, EveryAgentFinishesThePaperScenarios) {
  for (const char* name : {"exp1-narrow-corridor.json", "exp2-symmetric.json", "exp3-crowded-passage.json"}) {
    const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / name, {});
    const Shield shield(sc);
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const PretrainedFleet fleet = q_learned(sc, seed);
      OursController ours(shield, fleet, at_horizons(sc));
      const Episode e = run_episode(shield, ours, {.seed = seed});
      EXPECT_TRUE(e.result.steps) << name << " seed " << seed;
      EXPECT_EQ(e.result.collisions, 0u);
    }
  }
}

// Under episode.actions "with_stay" (stay a policy action) too, under either
// monitor rule: every agent finishes the paper's scenarios and the two-lane
// head-on meeting, without a collision.
TEST(Protocol, EveryAgentFinishesWithStayAsAnAction) {
  std::vector<Scenario> cases;
  for (const char* name : {"exp1-narrow-corridor.json", "exp2-symmetric.json", "exp3-crowded-passage.json"}) {
    cases.push_back(load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / name, {}));
  }
  cases.push_back(parse(R"({"format": "pshield-scenario/1", "name": "two-lane",
      "map": {"rows": [".......", "......."]},
      "agents": [{"name": "west", "start": [0, 0], "goal": [6, 0], "sensing_range": 4},
                 {"name": "east", "start": [6, 0], "goal": [0, 0], "sensing_range": 4}]})"));
  for (const Scenario& base : cases) {
    for (Rule rule : {Rule::paper, Rule::precedence}) {
      ShieldSpec spec = base.shield();
      spec.rule = rule;
      const Scenario sc = base.with_shield(spec).with_actions(ActionSet::with_stay);
      const Shield shield(sc);
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        const PretrainedFleet fleet = q_learned(sc, seed);
        ASSERT_EQ(fleet.tables[0].q.actions(), sc.policy_actions(0).size());
        OursController ours(shield, fleet, at_horizons(sc));
        const Episode e = run_episode(shield, ours, {.seed = seed});
        EXPECT_TRUE(e.result.steps) << sc.name() << " " << to_string(rule) << " seed " << seed;
        EXPECT_EQ(e.result.collisions, 0u);
      }
    }
  }
}

// The baselines as the paper runs them: with seeded tie-breaking DMPS gets
// through exp1's door (its first-best choice mirrored the other agent for
// ever), MIS never does.
TEST(Baselines, DmpsFinishesExpOneAndMisNever) {
  const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp1-narrow-corridor.json", {});
  const Shield shield(sc);
  int dmps_finished = 0;
  int mis_finished = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const PretrainedFleet fleet = q_learned(sc, seed);
    DmpsController dmps(shield, fleet, sc.horizons().stat);
    const Episode d = run_episode(shield, dmps, {.seed = seed});
    EXPECT_EQ(d.result.collisions, 0u);
    if (d.result.steps) ++dmps_finished;
    MisController mis(fleet);
    if (run_episode(shield, mis, {.seed = seed}).result.steps) ++mis_finished;
  }
  EXPECT_GE(dmps_finished, 18);
  EXPECT_EQ(mis_finished, 0);
}

TEST(Coordination, RanksAreAFunctionOfNameAndEpochOnly) {
  EXPECT_EQ(priority_rank("red", 3), priority_rank("red", 3));
  EXPECT_NE(priority_rank("red", 3), priority_rank("green", 3));
  // Over many epochs each of two agents goes first about half the time.
  int red_first = 0;
  for (std::uint64_t e = 0; e < 1000; ++e) red_first += priority_rank("red", e) > priority_rank("green", e) ? 1 : 0;
  EXPECT_GT(red_first, 400);
  EXPECT_LT(red_first, 600);
}

// The best response is always an action the deployed shield allows now, and
// with a mover coming down the lane the agent steps out of its way.
TEST(Coordination, BestResponseIsAllowedAndMakesWay) {
  const Scenario sc = parse(R"({"format": "pshield-scenario/1", "name": "lane",
      "map": {"rows": [".......", "......."]},
      "agents": [{"name": "a", "start": [2, 0], "goal": [6, 0]}, {"name": "b", "start": [4, 0], "goal": [0, 0]}]})");
  const Shield shield(sc);
  const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::exact, {});
  ObservationBuffer buf;
  const JointState s = initial_state(sc);
  const Observation o = shield.observe(1, s, buf);  // b sees a two cells west
  ASSERT_EQ(o.neighbours.size(), 1u);
  const StaticFrameProblem frame(sc, 1, fleet.mdps[1], fleet.tables[1].q, fleet.mdps[1].start(), o, {}, {});
  const StaticValues values(fleet.mdps[1], fleet.tables[1].q, 0, nullptr);
  const Mover a_east{0, {1, 0}, 0, 0, 0, {}, 0};
  EXPECT_TRUE(blocks_mover(shield, o, a_east));  // b covers [3, 0]
  const Action yield = best_response(shield, o, 1, frame, values, std::span<const Mover>(&a_east, 1), 0, {});
  EXPECT_TRUE(shield.is_safe(o, yield));
  EXPECT_EQ(yield, Action::down);  // off the lane, and still towards its goal
  // Without the mover (b first in rank) it just waits for a to clear.
  const Action go = best_response(shield, o, 1, frame, values, {}, 0, {});
  EXPECT_TRUE(shield.is_safe(o, go));
}

// Head-on in a lane with room on both sides: a, bound east, has b coming
// west at it, and stepping up or down is worth the same. The plan's ties
// go to the moves' order (up first) unless it steps aside to its right
// (sidestep_right), which for an agent bound east is down; b, bound west,
// steps aside to its right, up. So the two take opposite sides.
TEST(Coordination, BestResponseStepsAsideToTheRight) {
  const Scenario sc = parse(R"({"format": "pshield-scenario/1", "name": "open-lane",
      "map": {"rows": [".......", ".......", "......."]},
      "agents": [{"name": "a", "start": [2, 1], "goal": [6, 1]}, {"name": "b", "start": [4, 1], "goal": [0, 1]}]})");
  const Shield shield(sc);
  const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::exact, {});
  ObservationBuffer buf;
  const JointState s = initial_state(sc);
  auto yield = [&](std::size_t agent, Coord heading, bool right) {
    const Observation o = shield.observe(agent, s, buf);
    EXPECT_EQ(o.neighbours.size(), 1u);
    const StaticFrameProblem frame(sc, agent, fleet.mdps[agent], fleet.tables[agent].q, fleet.mdps[agent].start(), o,
                                   {}, {});
    const StaticValues values(fleet.mdps[agent], fleet.tables[agent].q, 0, nullptr);
    const Mover other{0, heading, 0, 0, 0, {}, 0};
    ResponseSettings settings;
    settings.sidestep_right = right;
    const Action a = best_response(shield, o, 1, frame, values, std::span<const Mover>(&other, 1), 0, settings);
    EXPECT_TRUE(shield.is_safe(o, a));
    return a;
  };
  EXPECT_EQ(yield(0, {-1, 0}, true), Action::down);
  EXPECT_EQ(yield(1, {1, 0}, true), Action::up);
  EXPECT_EQ(yield(0, {-1, 0}, false), Action::up);  // the control: both up
  EXPECT_EQ(yield(1, {1, 0}, false), Action::up);
}

// exp1's door: red has come down and east towards the door and just stepped
// down beside it. Predicted straight on, it would walk into green below it;
// predicted along its drift it turns east through the door, so green holds
// nobody up and waits where it stands instead of wandering off and back.
// A mover held by two agents at once: m at [1, 1] heading east to [2, 1],
// which both the agent a at [3, 1] and c at [2, 2] can reach. Freed of a
// alone m is still held (by c), so while m is moving a does not count as
// holding it; once m has been seen standing still (held), a counts as
// holding it whenever its own cell alone would refuse m's move, so that in
// a jam the agents around a held mover make way instead of each waiting
// for the others.
TEST(Coordination, AHeldMoverIsHeldByAnyOneOfItsBlockers) {
  const Scenario sc = parse(R"({"format": "pshield-scenario/1", "name": "flanked",
      "map": {"rows": [".....", ".....", "....."]},
      "agents": [{"name": "a", "start": [3, 1], "goal": [0, 1]}, {"name": "m", "start": [1, 1], "goal": [4, 1]},
                 {"name": "c", "start": [2, 2], "goal": [2, 0]}]})");
  const Shield shield(sc);
  ObservationBuffer buf;
  const JointState s = initial_state(sc);
  const Observation o = shield.observe(0, s, buf);  // a sees m and c
  ASSERT_EQ(o.neighbours.size(), 2u);
  const std::size_t m = o.neighbours[0].agent == 1 ? 0 : 1;
  Mover moving{m, {1, 0}, 0, 0, 0, {}, 0};
  EXPECT_FALSE(blocks_mover(shield, o, moving));  // c holds m too
  Mover held = moving;
  held.held = 1;
  EXPECT_TRUE(blocks_mover(shield, o, held));  // held: a alone would hold it
  ResponseSettings never;
  never.blocked_by_any_after = 0;  // the negative control: the earlier model
  EXPECT_FALSE(blocks_mover(shield, o, held, never));
}

TEST(Coordination, AMoverIsPredictedThroughTheDoorAndTheYielderWaitsBesideIt) {
  const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp1-narrow-corridor.json", {});
  const Shield shield(sc);
  const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::exact, {});
  const Grid& g = sc.grid();
  ObservationBuffer buf;
  JointState s = initial_state(sc);
  s.positions[0] = g.index(Coord{3, 4});  // red, beside the door at [4, 4]
  s.positions[1] = g.index(Coord{3, 6});  // green, two cells below
  const Observation o = shield.observe(1, s, buf);
  ASSERT_EQ(o.neighbours.size(), 1u);
  // Red's moves so far: down, down, right, right, then down (drift decays 0.7).
  Mover red{0, {0, 1}, 0, 0, 0, {}, 0};
  for (const Coord m : {Coord{0, 1}, Coord{0, 1}, Coord{1, 0}, Coord{1, 0}, Coord{0, 1}}) {
    red.drift_x = kDriftDecay * red.drift_x + static_cast<double>(m.x);
    red.drift_y = kDriftDecay * red.drift_y + static_cast<double>(m.y);
  }
  ResponseSettings straight;  // the default model
  ResponseSettings drift;     // the options measured in docs/benchmarks.md, "The mover model and waiting"
  drift.drift_targets = true;
  drift.wait_on_ties = true;
  drift.blocked_by_any = true;
  s.positions[1] = g.index(Coord{3, 5});  // green right below red
  const Observation below = shield.observe(1, s, buf);
  EXPECT_TRUE(blocks_mover(shield, below, red, straight));  // straight on: down into green
  EXPECT_FALSE(blocks_mover(shield, below, red, drift));    // along the drift: east, through the door
  // A step earlier: red at [3, 3] facing the wall, green at [3, 6] after
  // stepping aside, red out of its sight but remembered. Green's plans tie
  // (it can be back at [3, 4] in four steps either way); it waits rather
  // than wander off and back.
  Mover red_before{0, {1, 0}, 0, 0, 0, {}, 0};
  for (const Coord m : {Coord{0, 1}, Coord{0, 1}, Coord{1, 0}, Coord{1, 0}}) {
    red_before.drift_x = kDriftDecay * red_before.drift_x + static_cast<double>(m.x);
    red_before.drift_y = kDriftDecay * red_before.drift_y + static_cast<double>(m.y);
  }
  Neighbour remembered{};
  remembered.agent = 0;
  remembered.cell = g.index(Coord{3, 3});
  const Observation known{1, g.index(Coord{3, 6}), std::span<const Neighbour>(&remembered, 1), o.coin_believed};
  const std::size_t state = fleet.mdps[1].state(known.self, 0);
  const StaticFrameProblem frame(sc, 1, fleet.mdps[1], fleet.tables[1].q, state, known, {}, {});
  const FrameQ q_st = frame.solve_exact();  // Q^st: the walls around the door
  const StaticValues values(fleet.mdps[1], fleet.tables[1].q, 0, &q_st);
  const Cell came_from = g.index(Coord{3, 5});
  const std::span<const Mover> movers(&red_before, 1);
  EXPECT_EQ(best_response(shield, known, 0, frame, values, movers, came_from, drift), Action::stay);
  ResponseSettings wander = drift;
  wander.wait_on_ties = false;
  const Action moved = best_response(shield, known, 0, frame, values, movers, came_from, wander);
  EXPECT_NE(moved, Action::stay);  // the earlier tie-break: any move before stay
}

TEST(Protocol, WithoutItThePredictiveShieldAloneDeadlocksThere) {
  const Scenario sc = parse(kHeadOn);
  const Shield shield(sc);
  const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::exact, {});
  OursSettings os;
  os.protocol = false;
  os.exact = true;
  OursController ours(shield, fleet, os);
  const Episode e = run_episode(shield, ours, {.seed = 1, .record_trace = false});
  EXPECT_FALSE(e.result.steps);
  EXPECT_EQ(e.result.protocol_activations, 0u);
}

TEST(Protocol, SwitchingProbabilityDecaysLogarithmically) {
  const SwitchSchedule eps;
  EXPECT_DOUBLE_EQ(eps(0), 0.5);
  EXPECT_NEAR(eps(1), 0.5 / (1 + std::log(2.0)), 1e-12);
  for (std::uint64_t c = 1; c < 1000; ++c) EXPECT_LE(eps(c), eps(c - 1));
  EXPECT_DOUBLE_EQ(eps(std::uint64_t{1} << 40), 0.05);  // the floor
}

TEST(Protocol, BestSafeActionHonoursExclusionsAndFallsBackToStay) {
  // a at [1, 1] in a 3 x 3 room, b at [2, 0]: b may reach [1, 0] and [2, 1].
  const Scenario sc = parse(R"({"format": "pshield-scenario/1", "name": "bs", "map": {"rows": ["...", "...", "..."]},
      "agents": [{"name": "a", "start": [1, 1], "goal": [0, 0]}, {"name": "b", "start": [2, 0], "goal": [2, 2]}]})");
  const Shield shield(sc);
  ObservationBuffer buf;
  const Observation o = shield.observe(0, initial_state(sc), buf);
  const auto moves = sc.agents()[0].motion.moves();
  std::vector<float> q(moves.size());
  for (std::size_t a = 0; a < moves.size(); ++a) q[a] = moves[a] == Action::up ? 10.0F : static_cast<float>(a);
  // up is best but unsafe ([1, 0] is in b's reach): the best safe move wins.
  const Action best = best_safe_action(shield, o, moves, q, {});
  EXPECT_TRUE(shield.is_safe(o, best));
  EXPECT_NE(best, Action::up);
  const Action excluded[] = {best};
  const Action second = best_safe_action(shield, o, moves, q, excluded);
  EXPECT_NE(second, best);
  EXPECT_TRUE(shield.is_safe(o, second));
  const std::vector<Action> all(moves.begin(), moves.end());
  EXPECT_EQ(best_safe_action(shield, o, moves, q, all), Action::stay);
}

// The game of one agent with one neighbour; kd = the dynamic horizon.
struct Game {
  Scenario sc;
  Shield shield{sc};
  PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::exact, {});
  ObservationBuffer buf;
  Observation o;
  StaticShieldSettings st;
  std::optional<StaticFrameProblem> frame;
  std::optional<StaticValues> values;
  std::vector<std::unique_ptr<ReachAtlas>> atlas;
  std::vector<const ReachAtlas*> atlases;
  std::optional<DynamicGame> game;

  Game(const std::string& text, int kd, DynamicGameSettings::Penalty penalty = DynamicGameSettings::Penalty::collision)
      : sc(parse(text)) {
    const JointState s = initial_state(sc);
    o = shield.observe(0, s, buf);
    frame.emplace(sc, 0, fleet.mdps[0], fleet.tables[0].q, fleet.mdps[0].start(), o, std::span<const Cell>{}, st);
    values.emplace(fleet.mdps[0], fleet.tables[0].q, 0, nullptr);
    atlas.push_back(std::make_unique<ReachAtlas>(sc.grid(), MotionModel{}, std::max(kd, 1)));
    atlases = {atlas[0].get(), nullptr};
    DynamicGameSettings ds;
    ds.horizon = kd;
    ds.penalty = penalty;
    game.emplace(shield, *frame, *values, o, atlases, ds);
  }
  [[nodiscard]] std::size_t act(Action a) const {
    const auto m = sc.agents()[0].motion.moves();
    return static_cast<std::size_t>(std::find(m.begin(), m.end(), a) - m.begin());
  }
};

// a on [1, 1] of an open 5 x 3 room heading right to [4, 1]; b on [3, 1]
// heading left. With k_d = 0 the game is one move against b's current reach.
const char* kFacing = R"({"format": "pshield-scenario/1", "name": "facing",
    "map": {"rows": [".....", ".....", "....."]},
    "agents": [{"name": "a", "start": [1, 1], "goal": [4, 1]}, {"name": "b", "start": [3, 1], "goal": [0, 1]}]})";

TEST(MbFhIql, ExactOneStepGameByHand) {
  Game g(kFacing, 0);
  const TimedQTables q = g.game->solve_exact();
  const Cell p = g.sc.grid().index({1, 1});
  const double gamma = 0.99;
  auto v = [&](int x, int y) { return g.values->max(g.sc.grid().index({x, y})); };
  // right: [2, 1] is in b's one-step reach, the shield holds a: r_shield
  // = step + collision = -11, and a is still on [1, 1] afterwards.
  EXPECT_NEAR(q.at(0, p, g.act(Action::right)), -11 + gamma * v(1, 1), 1e-4);
  EXPECT_DOUBLE_EQ(g.game->shield_penalty(), -11);
  // up and down are free moves: -1 and the value of Q^tr there.
  EXPECT_NEAR(q.at(0, p, g.act(Action::up)), -1 + gamma * v(1, 0), 1e-4);
  EXPECT_NEAR(q.at(0, p, g.act(Action::down)), -1 + gamma * v(1, 2), 1e-4);
  EXPECT_NEAR(q.at(0, p, g.act(Action::left)), -1 + gamma * v(0, 1), 1e-4);
  EXPECT_NE(g.sc.agents()[0].motion.moves()[q.argmax(0, p)], Action::right);
  EXPECT_TRUE(g.game->greedy_rollout_violates());
  // The paper's r_shield (the default): a refused move earns what staying
  // earns, so right is worth exactly waiting a step.
  Game paper(kFacing, 0, DynamicGameSettings::Penalty::paper);
  const TimedQTables qp = paper.game->solve_exact();
  EXPECT_DOUBLE_EQ(paper.game->shield_penalty(), -1);
  EXPECT_NEAR(qp.at(0, p, paper.act(Action::right)), -1 + gamma * v(1, 1), 1e-4);
  EXPECT_TRUE(paper.game->greedy_rollout_violates());
}

TEST(MbFhIql, ExactBackwardInductionSatisfiesTheBellmanEquationOfTheGame) {
  Game g(kFacing, 3);
  const TimedQTables q = g.game->solve_exact();
  for (int k = 0; k <= 3; ++k) {
    for (Cell c : q.cells()) {
      for (std::size_t a = 0; a < q.actions(); ++a) {
        const auto out = g.game->step(k, c, a);
        const double next = out.terminal ? 0.0 : (k == 3 ? g.values->max(out.next) : q.max(k + 1, out.next));
        // Only cells within k moves of the start are solved at step k.
        if (g.sc.agents()[0].motion.distance(g.sc.grid().coord(c), {1, 1}) > k) continue;
        EXPECT_NEAR(q.at(k, c, a), out.reward + 0.99 * next, 1e-3) << "k " << k << " cell " << c << " a " << a;
      }
    }
  }
}

TEST(MbFhIql, SampledAlgorithmOneAgreesWithTheExactGame) {
  for (int kd : {0, 1, 2, 4}) {
    Game g(kFacing, kd);
    const TimedQTables exact = g.game->solve_exact();
    const Cell p = g.sc.grid().index({1, 1});
    int optimal = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      Rng rng(seed);
      const TimedQTables sampled = g.game->solve_sampled(rng);
      EXPECT_GE(sampled.iterations, 30);
      // The move the sampled tables choose is optimal in the exact game
      // (up and down tie there, so the argmax itself may differ).
      if (exact.at(0, p, sampled.argmax(0, p)) >= exact.max(0, p) - 1e-3) ++optimal;
      // The greedy value at the start converges to the exact one.
      EXPECT_NEAR(sampled.max(0, p), exact.max(0, p), 0.5) << "kd " << kd << " seed " << seed;
    }
    EXPECT_GE(optimal, 18) << "kd " << kd;
  }
}

TEST(MbFhIql, IndexedWorstCaseCheckEqualsTheReferenceLoopOverTildeR) {
  const auto path = std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp2-symmetric.json";
  const Scenario base = load_scenario(path, {});
  const Shield shield(base);
  Rng rng(7);
  const PretrainedFleet fleet = pretrain_fleet(base, PretrainMethod::exact, {});
  std::vector<std::unique_ptr<ReachAtlas>> atlas;
  atlas.push_back(std::make_unique<ReachAtlas>(base.grid(), MotionModel{}, 4));
  const std::vector<const ReachAtlas*> atlases = {atlas[0].get(), nullptr};
  std::vector<Cell> free;
  for (Cell c = 0; c < base.grid().cell_count(); ++c) {
    if (base.grid().is_free(c)) free.push_back(c);
  }
  std::uint64_t checked = 0;
  std::uint64_t shielded = 0;
  for (int trial = 0; trial < 300; ++trial) {
    JointState s = initial_state(base);
    for (std::size_t k = free.size(); k > 1; --k) std::swap(free[k - 1], free[rng.below(k)]);
    for (std::size_t i = 0; i < s.positions.size(); ++i) s.positions[i] = free[i];
    ObservationBuffer buf;
    const Observation o = shield.observe(0, s, buf);
    const std::size_t state = fleet.mdps[0].state(o.self, 0);
    const StaticFrameProblem frame(base, 0, fleet.mdps[0], fleet.tables[0].q, state, o, {}, {});
    const StaticValues values(fleet.mdps[0], fleet.tables[0].q, 0, nullptr);
    DynamicGameSettings ds;
    ds.horizon = 4;
    const DynamicGame game(shield, frame, values, o, atlases, ds);
    const LocalReach reach = local_reach(base.grid(), MotionModel{}, o.self, 4);
    for (std::size_t n = 0; n < reach.cells.size(); ++n) {
      for (int k = reach.depth[n]; k <= 4; ++k) {
        for (std::size_t a = 0; a < 4; ++a) {
          const bool ref = game.shielded_reference(k, reach.cells[n], a);
          ASSERT_EQ(game.step(k, reach.cells[n], a).shielded, ref);
          ++checked;
          shielded += ref ? 1 : 0;
        }
      }
    }
  }
  EXPECT_GT(checked, 10000u);
  EXPECT_GT(shielded, 500u);  // the comparison saw both answers often
}

TEST(Ours, SameSeedSameTraceForAnyThreadCount) {
  const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp2-symmetric.json", {});
  const Shield shield(sc);
  const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::q_learning, {});
  OursSettings os;
  OursController a(shield, fleet, os);
  OursController b(shield, fleet, os);
  const Episode one = run_episode(shield, a, {.seed = 5, .record_trace = true, .threads = 1});
  const Episode two = run_episode(shield, b, {.seed = 5, .record_trace = true, .threads = 2});
  EXPECT_EQ(one.trace.dump(), two.trace.dump());
  const Episode again = run_episode(shield, a, {.seed = 5, .record_trace = true, .threads = 1});
  EXPECT_EQ(one.trace.dump(), again.trace.dump());
  const Episode other = run_episode(shield, a, {.seed = 6, .record_trace = true, .threads = 1});
  EXPECT_NE(one.trace.dump(), other.trace.dump());
}

// The sampled models of static frames are kept across episodes (by the
// cell, the task state, the coin beliefs and the parked cells in view): an
// episode on a controller that has run others is the one a fresh controller
// runs, on the scenarios with coins, hazards and parked agents too.
TEST(Ours, EpisodesOnAWarmControllerAreThoseOfAFreshOne) {
  for (const char* name :
       {"exp1-narrow-corridor.json", "exp3-crowded-passage.json", "exp3-crowded-passage-vanish.json"}) {
    const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / name, {});
    const Shield shield(sc);
    const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::q_learning, {});
    const OursSettings os = at_horizons(sc);
    OursController warm(shield, fleet, os);
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      OursController fresh(shield, fleet, os);
      const Episode a = run_episode(shield, warm, {.seed = seed, .record_trace = true});
      const Episode b = run_episode(shield, fresh, {.seed = seed, .record_trace = true});
      EXPECT_EQ(a.trace.dump(), b.trace.dump()) << name << " seed " << seed;
      EXPECT_GT(fresh.stats().static_triggers, 0u) << name;
    }
  }
}

TEST(Ours, SolvesThePaperExperimentsOneAndTwo) {
  for (const char* name : {"exp1-narrow-corridor.json", "exp2-symmetric.json"}) {
    const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / name, {});
    const Shield shield(sc);
    const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::q_learning, {});
    for (bool exact : {false, true}) {
      OursSettings os;
      os.stat.horizon = sc.horizons().stat;
      os.dyna.horizon = sc.horizons().dyna;
      os.exact = exact;
      OursController ours(shield, fleet, os);
      int reached = 0;
      for (std::uint64_t seed = 1; seed <= 10; ++seed) {
        const Episode e = run_episode(shield, ours, {.seed = seed, .record_trace = false});
        EXPECT_EQ(e.result.collisions, 0u);
        if (e.result.steps) ++reached;
      }
      // Measured: 10 of 10 for both variants on exp1 and for the sampled one
      // on exp2; the exact variant, deterministic but for the protocol,
      // livelocks in some exp2 episodes (7 of 10 finish within 200 steps).
      const bool livelocks_sometimes = exact && std::string_view(name) == "exp2-symmetric.json";
      EXPECT_GE(reached, livelocks_sometimes ? 5 : 9) << name << (exact ? " exact" : " sampled");
      // And MIS does not (the paper's table: -inf for MIS on both).
      MisController mis(fleet);
      EXPECT_FALSE(run_episode(shield, mis, {.seed = 1, .record_trace = false}).result.steps) << name;
    }
  }
}

// Every shielded learned method, over random scenarios that meet the sensing
// condition: no collision, no unsafe move; at least 10^5 agent-steps each.
std::map<std::string, std::uint64_t> g_method_steps;

RC_GTEST_PROP(MethodsProp, ShieldedMethodsNeverCollide, ()) {
  test::RandomLimits l;
  l.max_side = 7;
  l.max_agents = 4;
  l.max_coins = 2;
  l.all_shielded = true;
  l.any_rule = true;  // every agent gets range >= 2 below, which both rules need
  const Scenario base = test::random_scenario(l);
  std::vector<AgentSpec> agents(base.agents().begin(), base.agents().end());
  for (auto& a : agents) a.sensing_range = *rc::gen::inRange(2, 5);
  EpisodeSettings ep = base.episode();
  ep.max_steps = 60;
  const Scenario sc(base.name(), base.grid(), agents, {base.coins().begin(), base.coins().end()}, base.rewards(), ep,
                    Horizons{*rc::gen::inRange(1, 8), 1}, base.shield());
  const Shield shield(sc);
  const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::exact, {});
  OursSettings os;
  os.stat.horizon = sc.horizons().stat;
  os.dyna.horizon = *rc::gen::inRange(0, std::min(sc.horizons().stat, 3) + 1);
  os.exact = *rc::gen::arbitrary<bool>();
  OursController ours(shield, fleet, os);
  DmpsController dmps(shield, fleet, 3);
  MisController mis(fleet);
  StaticShieldSettings st;
  st.horizon = sc.horizons().stat;
  DynaQController dynaq(shield, fleet, st);
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  for (Controller* c : std::initializer_list<Controller*>{&ours, &dmps, &mis, &dynaq}) {
    const std::string name(c->name() == "ours-exact" ? "ours" : c->name());
    // Episodes until this scenario has seen 2000 agent-steps of the method
    // (200 once the method has 1.5 x 10^5 in all: more cases, same budget).
    const std::uint64_t target = g_method_steps[name] < 150'000 ? 2000 : 200;
    std::uint64_t steps = 0;
    for (std::uint64_t k = 0; k < 2000 && steps < target; ++k) {
      const Episode e = run_episode(shield, *c, {.seed = seed + k, .record_trace = false});
      RC_ASSERT(e.result.collisions == 0u);
      RC_ASSERT(e.result.unsafe_moves == 0u);
      steps += e.result.agent_steps;
    }
    g_method_steps[name] += steps;
  }
}

TEST(MethodsProp, CoveredOneHundredThousandAgentStepsPerMethod) {
  if (g_method_steps.empty()) GTEST_SKIP() << "run together with MethodsProp.ShieldedMethodsNeverCollide";
  for (const char* m : {"ours", "dmps", "mis", "dynaq"}) EXPECT_GE(g_method_steps[m], 100'000u) << m;
}

}  // namespace
}  // namespace pshield

namespace pshield {
namespace {

TEST(Pretrain, ThreadsGiveTheSameTables) {
  const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp3-crowded-passage.json", {});
  for (PretrainMethod m : {PretrainMethod::q_learning, PretrainMethod::exact}) {
    const PretrainedFleet one = pretrain_fleet(sc, m, {}, 1);
    const PretrainedFleet two = pretrain_fleet(sc, m, {}, 2);
    ASSERT_EQ(one.tables.size(), two.tables.size());
    for (std::size_t i = 0; i < one.tables.size(); ++i) {
      const QTable& a = one.tables[i].q;
      const QTable& b = two.tables[i].q;
      for (std::size_t s = 0; s < a.states(); ++s) {
        for (std::size_t k = 0; k < a.actions(); ++k) ASSERT_EQ(a.at(s, k), b.at(s, k)) << i << " " << s;
      }
    }
  }
}

}  // namespace
}  // namespace pshield

namespace pshield {
namespace {
// The first n agents of the shipped random-32-32-10 benchmark scenario.
Scenario random32(std::size_t n) {
  FleetSpec spec;
  spec.map = std::filesystem::path(PSHIELD_SOURCE_DIR) / "data/movingai/random-32-32-10.map";
  spec.scen = std::filesystem::path(PSHIELD_SOURCE_DIR) / "data/movingai/random-32-32-10-random-1.scen";
  spec.count = n;
  spec.max_steps = 2000;
  return fleet_scenario(spec);
}

EpisodeResult run_ours(const Scenario& sc, const PretrainedFleet& fleet, const OursSettings& os, std::uint64_t seed) {
  const Shield shield(sc);
  OursController c(shield, fleet, os);
  return run_episode(shield, c, {.seed = seed}).result;
}

// As pshield run pretrains a map this large: exact, with the walls.
PretrainedFleet pretrain_with_walls(const Scenario& sc) {
  PretrainSettings s;
  s.with_obstacles = true;
  return pretrain_fleet(sc, PretrainMethod::exact, s);
}

}  // namespace

// 30 agents of the benchmark's random-32-32-10 scenario, seed 1: two agents
// meet head-on at a one-cell gap after walking side by side. Each remembers
// the other's last move (sideways), which it no longer makes: it is held.
// Under the heading model (infer_intent off) with headings that never go
// stale each models the other as leaving, and both wait for good; once a
// held neighbour's heading goes stale it is expected to come through, the
// lower-ranked one makes way and all arrive. (Movers' destinations read
// from their trails, infer_intent, get everyone home without stale headings.)
TEST(Coordination, AHeldNeighboursOldHeadingGoesStale) {
  const Scenario sc = random32(30);
  const PretrainedFleet fleet = pretrain_with_walls(sc);
  OursSettings os = at_horizons(sc);
  const EpisodeResult fresh = run_ours(sc, fleet, os, 1);
  EXPECT_TRUE(fresh.steps.has_value()) << "success " << fresh.success_share();
  EXPECT_EQ(fresh.collisions, 0u);
  // The meeting as it was found, before the first in rank went on and
  // standoffs made the lower-ranked a mover (2026-12-21) and before an agent
  // that walked freely into a meeting backed off at once (2026-12-22) and
  // agents on passages went first (2026-12-25): each of those also gets
  // everyone home here, so the control needs them off.
  os.passage_first = false;
  os.leader_goes_on = false;
  os.standoff_patience = 0;
  os.reversal_in_conflict_only = false;
  os.stale_heading_steps = 0;
  os.response.infer_intent = true;
  const EpisodeResult by_trail = run_ours(sc, fleet, os, 1);
  EXPECT_TRUE(by_trail.steps.has_value()) << "success " << by_trail.success_share();
  os.response.infer_intent = false;  // the negative control: the heading model, headings never stale
  const EpisodeResult stale = run_ours(sc, fleet, os, 1);
  EXPECT_FALSE(stale.steps.has_value());
  EXPECT_LT(stale.success_share(), 1.0);
}

// 30 agents again, seed 3: a20 passes a parked agent at [29, 20] that it
// sees only from [30, 19] (sensing range 2). Forgetting it one step later,
// it goes back down and oscillates between [30, 18] and [30, 19] for good;
// remembering it (a parked agent never moves again) it takes the way round.
TEST(Coordination, AParkedAgentSeenOnceStaysAnObstacle) {
  const Scenario sc = random32(30);
  const PretrainedFleet fleet = pretrain_with_walls(sc);
  OursSettings os = at_horizons(sc);
  const EpisodeResult remembered = run_ours(sc, fleet, os, 3);
  EXPECT_TRUE(remembered.steps.has_value()) << "success " << remembered.success_share();
  // The negative control, under the protocol as it was found (before
  // 2026-12-21, when the first in rank began to go on and standoffs to
  // count, and before 2026-12-25, when agents on passages began to go first:
  // with those, a20 here gets home even forgetting).
  os.passage_first = false;
  os.leader_goes_on = false;
  os.standoff_patience = 0;
  os.remember_parked = false;
  const EpisodeResult forgotten = run_ours(sc, fleet, os, 3);
  EXPECT_FALSE(forgotten.steps.has_value());
  const Grid& g = sc.grid();
  const Coord at = g.coord(forgotten.final_cells[20]);
  EXPECT_EQ(at.x, 30);
  EXPECT_TRUE(at.y == 18 || at.y == 19) << to_string(at);
}

// An agent that walks out of sight of a parked agent remembers it parked:
// the neighbour recalled from the last step is still the parked agent, not
// one at work that may come towards it, so nothing conflicts. (c ranks
// above a here. Recalled without its flag, as before 2026-12-22, the parked
// agent counted as a mover for that step, and this test fails; on the
// benchmark's instance 501001524 at density 0.3, range 2, an agent walking
// away from a parked one beside its goal stepped back each time, for 16
// steps.)
TEST(Coordination, AParkedAgentOutOfSightIsRememberedParked) {
  const Scenario sc = parse(R"({"format": "pshield-scenario/1", "name": "walk-away",
      "map": {"rows": [".........", "........."]},
      "agents": [{"name": "a", "start": [3, 0], "goal": [8, 0]}, {"name": "c", "start": [0, 1], "goal": [1, 0]}],
      "episode": {"max_steps": 50, "on_done": "stay"}, "shield": {"k_stat": 7, "k_dyna": 2}})");
  ASSERT_TRUE(sc.parks_done_agents());
  const Shield shield(sc);
  const PretrainedFleet fleet = q_learned(sc, 1);
  OursController ours(shield, fleet, at_horizons(sc));
  ours.reset(sc, 1);
  const Grid& g = sc.grid();
  const std::vector<std::uint8_t> coins;
  const std::vector<Neighbour> parked{{1, g.index({1, 0}), true}};
  EXPECT_EQ(ours.propose(0, Observation{0, g.index({3, 0}), parked, coins}), Action::right);
  EXPECT_EQ(ours.propose(0, Observation{0, g.index({4, 0}), {}, coins}), Action::right);
  EXPECT_EQ(ours.stats().protocol_activations, 0u);
  // The control: the same neighbour seen at work stays a neighbour to plan
  // around a step after it went out of sight.
  OursController control(shield, fleet, at_horizons(sc));
  control.reset(sc, 1);
  const std::vector<Neighbour> working{{1, g.index({1, 0}), false}};
  (void)control.propose(0, Observation{0, g.index({3, 0}), working, coins});
  const std::uint64_t before = control.stats().protocol_activations;
  (void)control.propose(0, Observation{0, g.index({4, 0}), {}, coins});
  EXPECT_GT(control.stats().protocol_activations, before);
}

namespace {
// exp1's steps summed over seeds 1 to 5 (Q-learned Q^tr with the same
// seed), Ours at the scenario's horizons with `configure` applied; every
// episode must finish without a collision.
int exp1_steps(const std::function<void(OursSettings&)>& configure) {
  const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp1-narrow-corridor.json", {});
  int steps = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    OursSettings os = at_horizons(sc);
    configure(os);
    const EpisodeResult r = run_ours(sc, q_learned(sc, seed), os, seed);
    EXPECT_TRUE(r.steps.has_value()) << "seed " << seed;
    EXPECT_EQ(r.collisions, 0u);
    steps += r.steps.value_or(sc.episode().max_steps);
  }
  return steps;
}
}  // namespace

// exp1, the paper's narrow corridor: each agent reads from the other's
// trail that it is heading for the gap, so the one that yields waits a step
// back from it instead of fleeing a path the other never takes (under the
// heading model the leader is expected to walk on past the gap, towards the
// yielder: it backs off two cells, and the episode takes 16 steps; the
// optimum under the shield is 13).
TEST(Coordination, AMoversTrailSaysWhereItGoes) {
  // The trail model where the heading model fails (the control's settings
  // below): the defaults alone also take 65 steps, so they would not show it.
  EXPECT_LE(exp1_steps([](OursSettings& os) {
              os.response.infer_intent = true;
              os.leader_goes_on = false;
              os.latest_heading = false;
            }),
            5 * 14);
  // The negative control: the heading model with the first in rank
  // planning around the yielder (before 2026-12-21) and neighbours modelled
  // a step behind (before latest_heading, 2026-12-22). Going on along its
  // way, the first in rank makes the heading model right here too (the
  // next test), and so does modelling it by its latest move.
  EXPECT_GT(exp1_steps([](OursSettings& os) {
              os.leader_goes_on = false;
              os.latest_heading = false;
            }),
            5 * 14);
}

// exp1 again, under the heading model (the default): the first in rank goes
// on along argmax Q^st, waiting where its shield holds it, so the yielder's
// model of it (straight on) is right and the yielder waits beside the gap:
// the optimum under the shield, 13 steps. Planning a best response around
// the yielder where it stands (the control, the behaviour before
// 2026-12-21), the first in rank swerves, and the episode takes 16.
TEST(Coordination, TheFirstInRankGoesOn) {
  EXPECT_LE(exp1_steps([](OursSettings&) {}), 5 * 14);
  // The negative control, with neighbours modelled a step behind as they
  // were then (latest_heading, 2026-12-22, also keeps the yielder's model
  // right here: 65 steps over the five seeds even when the first in rank
  // plans around the yielder).
  EXPECT_GT(exp1_steps([](OursSettings& os) {
              os.leader_goes_on = false;
              os.latest_heading = false;
            }),
            5 * 14);
  EXPECT_LE(exp1_steps([](OursSettings& os) { os.leader_goes_on = false; }), 5 * 14);
}

// A two-lane corridor whose west end is a wall: b stands in the corner, a
// diagonally before it. Neither can move towards its goal (each such cell
// is next to the other) and b cannot move at all: a must back off one cell.
// When a is first in rank it goes on, held by its shield, and b, which
// would make way, cannot; after three decisions in which each has seen the
// other stand, a counts b as a mover too, sees that it holds b, and makes
// way. Without that (the control) a waits until an epoch gives b the first
// rank, 16 steps or more.
TEST(Coordination, AStandoffMakesTheLowerRankedAMover) {
  const Scenario sc = parse(R"({"format": "pshield-scenario/1", "name": "boxed-in",
      "map": {"rows": ["#.......", "........"]},
      "agents": [{"name": "b", "start": [1, 0], "goal": [7, 1]}, {"name": "a", "start": [2, 1], "goal": [0, 1]}],
      "episode": {"max_steps": 200}, "shield": {"k_stat": 7, "k_dyna": 2}})");
  int worst = 0;
  int worst_without = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const PretrainedFleet fleet = q_learned(sc, seed);
    OursSettings os = at_horizons(sc);
    const EpisodeResult r = run_ours(sc, fleet, os, seed);
    ASSERT_TRUE(r.steps.has_value()) << "seed " << seed;
    EXPECT_EQ(r.collisions, 0u);
    worst = std::max(worst, *r.steps);
    os.standoff_patience = 0;  // the negative control
    const EpisodeResult w = run_ours(sc, fleet, os, seed);
    worst_without = std::max(worst_without, w.steps.value_or(sc.episode().max_steps));
  }
  std::cout << "boxed-in: the slowest of 10 episodes " << worst << " steps, " << worst_without
            << " without standoffs\n";
  EXPECT_LT(worst, 16);
  EXPECT_GE(worst_without, 16);
}

// The coordination benchmark's random free 10 x 10 instance with 8 agents
// drawn with seed 301000908 at sensing range 4 (pshield_coordination --cases
// random --seed 301, its ninth). a6 at [8, 7] and a7 at [5, 8] meet in open
// space; each has stood three decisions, so each sees a standoff and makes
// the other a mover, and both best responses are to wait: both wait for
// the rest of the episode, six of eight home. An agent whose plan is to
// wait going on after standing twelve decisions (planned_wait_patience)
// brings all eight home (in 19 steps); without it (the control) they wait
// for good.
TEST(Coordination, AWaitAmongMoversEndsAfterItsPatience) {
  RandomInstanceSpec spec;
  spec.agents = 8;
  spec.sensing_range = 4;
  const std::uint64_t seed = 301000908;
  const auto inst = random_instance(spec, seed);
  ASSERT_TRUE(inst.has_value());
  const Scenario& sc = inst->scenario;
  const PretrainedFleet fleet = q_learned(sc, seed);
  OursSettings os = at_horizons(sc);
  const EpisodeResult r = run_ours(sc, fleet, os, seed);
  ASSERT_TRUE(r.steps.has_value()) << "success " << r.success_share();
  EXPECT_LE(*r.steps, 40);  // the wait ended after its patience, not late in the episode
  EXPECT_EQ(r.collisions, 0u);
  os.planned_wait_patience = 0;  // the negative control
  const EpisodeResult waits = run_ours(sc, fleet, os, seed);
  EXPECT_FALSE(waits.steps.has_value());
  EXPECT_LE(waits.success_share(), 0.75);
}

// Opposite traffic in a two-lane corridor, two agents a side (the lanes case
// of bench/coordination.cpp). In some episodes an agent oscillates beside
// neighbours that stand for good: it never stands still three decisions in a
// row, so it never sees a standoff. Counting twelve decisions without
// progress as standing lets it make way; without that (the control) fewer
// episodes get every agent home.
TEST(Coordination, AnAgentMakingNoProgressSeesAStandoff) {
  const Scenario sc = parse(R"({"format": "pshield-scenario/1", "name": "lanes",
      "map": {"rows": ["............", "............"]},
      "agents": [{"name": "e1", "start": [0, 0], "goal": [11, 0]}, {"name": "w1", "start": [11, 1], "goal": [0, 1]},
                 {"name": "e2", "start": [2, 1], "goal": [9, 1]}, {"name": "w2", "start": [9, 0], "goal": [2, 0]}],
      "episode": {"max_steps": 200}, "shield": {"k_stat": 7, "k_dyna": 2}})");
  int home = 0;
  int home_without = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const PretrainedFleet fleet = q_learned(sc, seed);
    OursSettings os = at_horizons(sc);
    os.freeze_patience = 0;  // measured before freeze_patience, which also gets some of these home
    const EpisodeResult r = run_ours(sc, fleet, os, seed);
    EXPECT_EQ(r.collisions, 0u);
    if (r.steps) ++home;
    os.stall_patience = 0;  // the negative control
    if (run_ours(sc, fleet, os, seed).steps) ++home_without;
  }
  std::cout << "lanes: every agent home in " << home << " of 20 episodes, " << home_without
            << " without counting no progress as standing\n";
  EXPECT_GT(home, home_without);
}

// The two-lane head-on meeting at sensing range 6: the first in rank stands
// before the other, whose trail leaves it two ways on (straight on, or the
// other lane). Read from the trail alone, the yielder expects it to change
// lanes, which its shield allows, and waits; it never does, and both wait
// for good. Seen standing beside an allowed lane change, it is not going
// that way: it is held by the yielder, which makes way.
TEST(Coordination, AMoverStandingBesideAFreeMoveIsNotGoingThere) {
  const Scenario sc = parse(R"({"format": "pshield-scenario/1", "name": "two-lane",
      "map": {"rows": [".......", "......."]},
      "agents": [{"name": "west", "start": [0, 0], "goal": [6, 0], "sensing_range": 6},
                 {"name": "east", "start": [6, 0], "goal": [0, 0], "sensing_range": 6}],
      "shield": {"k_stat": 7, "k_dyna": 2}})");
  int standing = 0;
  int trail_only = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const PretrainedFleet fleet = q_learned(sc, seed);
    OursSettings os = at_horizons(sc);
    os.response.infer_intent = true;
    const EpisodeResult r = run_ours(sc, fleet, os, seed);
    EXPECT_EQ(r.collisions, 0u);
    if (r.steps) ++standing;
    os.response.intent_from_standing = false;  // the negative control
    os.response.intent_share = 0.5;            // a lane change serves 5 of the 8 destinations straight on serves
    if (run_ours(sc, fleet, os, seed).steps) ++trail_only;
  }
  EXPECT_EQ(standing, 3);
  EXPECT_EQ(trail_only, 0);
}

}  // namespace pshield

namespace pshield {
namespace {

// `count` random agents on the MovingAI room-32-32-4 map, drawn with `seed` as
// `pshield run --map ... --agents COUNT --seed SEED` draws them.
Scenario room_fleet(std::size_t count, std::uint64_t seed) {
  FleetSpec spec;
  spec.map = std::filesystem::path(PSHIELD_SOURCE_DIR) / "data/movingai/room-32-32-4.map";
  spec.count = count;
  spec.seed = seed;
  return fleet_scenario(spec);
}

// 10 random agents on the MovingAI room-32-32-4 map (rooms joined by
// one-cell doors), drawn with seed 3 as `pshield run --map ... --agents 10
// --seed 3` draws them. a2 parks on its goal right below a door that a4's
// pretrained way goes through, and a5 beside the door a6 needs: each of
// a4 and a6 then oscillates before the shut door for good, since the way
// round is longer than the static frame. Planning around the parked agents
// it knows of, each takes the way round and every agent arrives.
TEST(Coordination, AnAgentPlansAroundTheParkedAgentsItKnowsOf) {
  const Scenario sc = room_fleet(10, 3);
  const PretrainedFleet fleet = pretrain_with_walls(sc);
  OursSettings os = at_horizons(sc);
  const EpisodeResult replanned = run_ours(sc, fleet, os, 3);
  EXPECT_TRUE(replanned.steps.has_value()) << "success " << replanned.success_share();
  EXPECT_EQ(replanned.collisions, 0u);
  os.replan_around_parked = false;  // the negative control
  const EpisodeResult shut = run_ours(sc, fleet, os, 3);
  EXPECT_FALSE(shut.steps.has_value());
  EXPECT_LE(shut.success_share(), 0.8);
}

namespace {

// The coordination benchmark's random 10 x 10 instance with 4 agents drawn
// with `seed`, every agent's sensing range `range` (pshield_coordination
// --cases random).
std::optional<RandomInstance> bench_instance(double density, int range, std::uint64_t seed) {
  RandomInstanceSpec spec;
  spec.density = density;
  spec.sensing_range = range;
  return random_instance(spec, seed);
}

// bench_instance(density, range, seed) Q-learned with `seed` as the
// benchmark pretrains it, run by Ours at its horizons with the episode seed
// `seed`: at the defaults, and with `control` applied (a negative control).
// nullopt when the instance cannot be drawn.
struct DefaultsAndControl {
  EpisodeResult defaults;
  EpisodeResult control;
};
std::optional<DefaultsAndControl> bench_pair(double density, int range, std::uint64_t seed,
                                             const std::function<void(OursSettings&)>& control) {
  const auto inst = bench_instance(density, range, seed);
  if (!inst) return std::nullopt;
  const Scenario& sc = inst->scenario;
  const PretrainedFleet fleet = q_learned(sc, seed);
  OursSettings os = at_horizons(sc);
  EpisodeResult defaults = run_ours(sc, fleet, os, seed);
  control(os);
  EpisodeResult controlled = run_ours(sc, fleet, os, seed);
  return DefaultsAndControl{std::move(defaults), std::move(controlled)};
}

}  // namespace

// The benchmark's free 10 x 10 instance with 4 agents drawn with seed
// 401001214 at sensing range 4 (pshield_coordination --cases random --seed
// 401, its twelfth). a1 at [4, 1], bound west, and a2 at [2, 1], bound
// east, meet head-on in open space with one cell between them. Both plan to
// step aside, and among the equal plans both took the moves' first, up:
// side by side again, they stepped back down together, for good (2 of 4
// home). Stepping aside to the right (sidestep_right), they take opposite
// sides and pass; without it (the control) they repeat it for good.
TEST(Coordination, OncomingAgentsStepAsideToTheirRight) {
  const auto pair = bench_pair(0.0, 4, 401001214, [](OursSettings& os) { os.response.sidestep_right = false; });
  ASSERT_TRUE(pair.has_value());
  ASSERT_TRUE(pair->defaults.steps.has_value()) << "success " << pair->defaults.success_share();
  EXPECT_LE(*pair->defaults.steps, 30);
  EXPECT_EQ(pair->defaults.collisions, 0u);
  EXPECT_FALSE(pair->control.steps.has_value());
  EXPECT_LE(pair->control.success_share(), 0.5);
}

// The benchmark's random 10 x 10 instance at obstacle density 0.3 drawn
// with seed 1000014 (pshield_coordination --cases random, its twelfth at
// density 0.3), pretrained as the benchmark does: Q-learning on the empty
// map. Agent a0 starts in a pocket east of its goal, which lies behind a
// wall; the way round is 22 moves, far longer than the static frame. The
// other three arrive, and a0 oscillates between two cells from the start
// for good, on its frames' advice (the negative control). Planning
// with the walls once it has made no progress for walls_after decisions,
// it takes the way round and arrives.
TEST(Coordination, ALoneAgentThatMakesNoProgressPlansWithTheWalls) {
  const auto r = bench_pair(0.3, 2, 1000014, [](OursSettings& os) { os.walls_after = 0; });  // the control
  ASSERT_TRUE(r.has_value());
  const EpisodeResult& home = r->defaults;
  EXPECT_TRUE(home.steps.has_value()) << "success " << home.success_share();
  EXPECT_EQ(home.collisions, 0u);
  const EpisodeResult& lost = r->control;
  EXPECT_FALSE(lost.steps.has_value());
  ASSERT_EQ(lost.success.size(), 4u);
  EXPECT_FALSE(lost.success[0]);
  EXPECT_TRUE(lost.success[1] && lost.success[2] && lost.success[3]);
  EXPECT_EQ(lost.sealed_count(), 0u);  // its way home stays open: a policy failure
}

// The benchmark's random 10 x 10 instance at obstacle density 0.3 drawn
// with seed 101000333 at sensing range 4 (pshield_coordination --cases
// random --ranges 4 --seed 101, its 31st at density 0.3), pretrained as the
// benchmark does. Without avoid_shutting_in (the negative control) an agent
// parks on a goal that cuts the map in two while a neighbour it sees stands
// on the other side, and that neighbour never gets home: it is sealed off.
// Holding off its goal and making way while the neighbour is on the other
// side, the agent lets it through and every agent arrives.
TEST(Coordination, AnAgentDoesNotParkWhereItShutsANeighbourIn) {
  const auto inst = bench_instance(0.3, 4, 101000333);
  ASSERT_TRUE(inst.has_value());
  const Scenario& sc = inst->scenario;
  const PretrainedFleet fleet = q_learned(sc, 101000333);
  OursSettings os = at_horizons(sc);
  const Shield shield(sc);
  OursController held(shield, fleet, os);
  const EpisodeResult home = run_episode(shield, held, {.seed = 101000333}).result;
  EXPECT_TRUE(home.steps.has_value()) << "success " << home.success_share();
  EXPECT_EQ(home.collisions, 0u);
  EXPECT_GT(held.stats().held_off_goal, 0u);
  os.avoid_shutting_in = false;  // the negative control
  const EpisodeResult shut = run_ours(sc, fleet, os, 101000333);
  EXPECT_FALSE(shut.steps.has_value());
  EXPECT_GE(shut.sealed_count(), 1u);
}

// The benchmark's random instance at obstacle density 0.3 drawn with seed
// 1000028 at sensing range 4 (pshield_coordination --cases random --ranges
// 4). Two agents meet where the first in rank's goal lies between them:
// both stand, then both make way at the same step, come back, and do it
// again, for good. Each models the other by its record of the last step,
// so a neighbour that has just moved after standing still keeps its stale
// heading (coming towards the agent). Modelled by its latest move, the
// lower-ranked one sees the other go, and every agent arrives; lagged a
// step (the negative control) the two cycle to the end.
TEST(Coordination, ANeighbourIsModelledByItsLatestMove) {
  const auto r = bench_pair(0.3, 4, 1000028, [](OursSettings& os) { os.latest_heading = false; });  // the control
  ASSERT_TRUE(r.has_value());
  const EpisodeResult& latest = r->defaults;
  EXPECT_TRUE(latest.steps.has_value()) << "success " << latest.success_share();
  EXPECT_EQ(latest.collisions, 0u);
  const EpisodeResult& lagged = r->control;
  EXPECT_FALSE(lagged.steps.has_value());
  EXPECT_EQ(lagged.sealed_count(), 0u);  // a jam, not an agent sealed off
}

// The benchmark's random instance at obstacle density 0.2 drawn with seed
// 301000923 at sensing range 4 (pshield_coordination --cases random
// --ranges 4 --seed 301). Two agents stand beside their goals, each goal
// a cut cell with the other agent on its far side, so each holds off for
// the other. With shut_in_patience the hold ends and every agent arrives;
// without a patience worth the name (the negative control) both wait for
// good.
TEST(Coordination, AnAgentHeldOffItsGoalParksAfterItsPatience) {
  const auto r = bench_pair(0.2, 4, 301000923, [](OursSettings& os) { os.shut_in_patience = 1000; });  // the control
  ASSERT_TRUE(r.has_value());
  const EpisodeResult& home = r->defaults;
  EXPECT_TRUE(home.steps.has_value()) << "success " << home.success_share();
  EXPECT_EQ(home.collisions, 0u);
  const EpisodeResult& waiting = r->control;
  EXPECT_FALSE(waiting.steps.has_value());
  EXPECT_EQ(waiting.collisions, 0u);
}

// 20 random agents on room-32-32-4 drawn with seed 20, the episode of seed
// 22 (`pshield experiment fleet --map ... --agents 20 --episodes 6 --seed
// 20`, its third episode). Without freeze_patience (the control) agents
// crowd into cells in which the shield leaves them no move, and one agent
// never arrives; not stepping into such cells, every agent does. Backing
// off at once after a free step (2026-12-22) also gets that agent home, so
// both runs below leave it off, and model neighbours a step behind as they
// were then: the pair shows the rule under that lagged model only. (With
// latest_heading and without backing off at once, 5 of the 20 agents of
// this episode do not arrive, and 1 without freeze_patience: there the
// rule costs.) The witness below, under the defaults, covers the rule as
// it runs now.
TEST(Coordination, AnAgentDoesNotStepIntoACellThatFreezesIt) {
  const Scenario sc = room_fleet(20, 20);
  const PretrainedFleet fleet = pretrain_with_walls(sc);
  OursSettings os = at_horizons(sc);
  EXPECT_TRUE(run_ours(sc, fleet, os, 22).steps.has_value());  // the defaults
  os.reversal_in_conflict_only = false;
  os.latest_heading = false;
  const EpisodeResult r = run_ours(sc, fleet, os, 22);
  EXPECT_TRUE(r.steps.has_value()) << "success " << r.success_share();
  EXPECT_EQ(r.collisions, 0u);
  os.freeze_patience = 0;  // the negative control
  const EpisodeResult packed = run_ours(sc, fleet, os, 22);
  EXPECT_FALSE(packed.steps.has_value());
  EXPECT_EQ(packed.collisions, 0u);
  // A witness under the defaults: 20 agents drawn with seed 5, the episode
  // of seed 6 (`pshield run --map room-32-32-4.map --agents 20 --seed 5
  // --episodes 2`, its second); every agent arrives, and without
  // freeze_patience a fifth of them do not.
  const Scenario sc5 = room_fleet(20, 5);
  const PretrainedFleet fleet5 = pretrain_with_walls(sc5);
  OursSettings defaults = at_horizons(sc5);
  const EpisodeResult home = run_ours(sc5, fleet5, defaults, 6);
  EXPECT_TRUE(home.steps.has_value()) << "success " << home.success_share();
  defaults.freeze_patience = 0;  // the negative control
  const EpisodeResult frozen = run_ours(sc5, fleet5, defaults, 6);
  EXPECT_FALSE(frozen.steps.has_value());
  EXPECT_LT(frozen.success_share(), 1.0);
  EXPECT_EQ(frozen.collisions, 0u);
}

// exp2, the paper's four-way crossing: the four agents walk freely for four
// steps and meet around the centre, each two cells from the next. The one in
// the first in rank's way must back off the way it came. With the penalty
// for stepping straight back charged after any step (the control, the
// behaviour before 2026-12-22) it stood a step first; charged only after a
// step taken in a conflict, it backs off at once, and the mean return over
// ten seeded episodes meets the paper's 328.5.
TEST(Coordination, AnAgentThatWalkedIntoAMeetingBacksOffAtOnce) {
  const Scenario sc = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp2-symmetric.json", {});
  auto mean_return = [&](bool in_conflict_only, double penalty = ResponseSettings{}.reversal_penalty) {
    double sum = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      OursSettings os = at_horizons(sc);
      os.reversal_in_conflict_only = in_conflict_only;
      os.response.reversal_penalty = penalty;
      const EpisodeResult r = run_ours(sc, q_learned(sc, seed), os, seed);
      EXPECT_TRUE(r.steps.has_value()) << "seed " << seed;
      EXPECT_EQ(r.collisions, 0u);
      sum += r.total_return;
    }
    return sum / 10;
  };
  const double with = mean_return(true);
  const double without = mean_return(false);
  const double never = mean_return(true, 0.0);
  std::cout << "exp2: mean return " << with << ", " << without << " with the penalty after any step, " << never
            << " with no penalty at all\n";
  EXPECT_GE(with, 328.5);
  EXPECT_LT(without, 328.5);  // the negative control
  EXPECT_LT(never, with);     // after a step taken in a conflict the penalty still counts
  // The decision itself, in the episode of seed 8: at step 4 "south" stands
  // at [6, 7], in the way of "north", first in rank, with "west" and "east"
  // on the cells beside it; it backs off at once, and stood before.
  auto south_at_the_meeting = [&](bool in_conflict_only) {
    const Shield shield(sc);
    const PretrainedFleet fleet = q_learned(sc, 8);
    OursSettings os = at_horizons(sc);
    os.reversal_in_conflict_only = in_conflict_only;
    OursController ours(shield, fleet, os);
    const Episode e = run_episode(shield, ours, {.seed = 8, .record_trace = true});
    const auto& step = e.trace.at("steps").at(4);
    EXPECT_EQ(step.at("positions").at(3), nlohmann::json::parse("[6, 7]"));
    return step.at("actions").at(3).get<std::string>();
  };
  EXPECT_EQ(south_at_the_meeting(true), "down");
  EXPECT_EQ(south_at_the_meeting(false), "stay");
}

// Under the precedence rule (direction ranks right > down > left > up), two
// agents meeting diagonally in neighbouring lanes pass each other without
// a wait when each keeps to its own right: the eastbound one in the
// southern lane. In the 7 x 2 corridor both start in the northern lane;
// "west" starts in the west and goes east, "east" the other way. With
// keep_right the eastbound "west" makes way to its right whatever the ranks
// say, and every episode takes the optimum's 8 steps at every sensing range;
// with the ranks alone (the control) the westbound "east" makes way in the
// episodes where it is the lower in rank, into its left, and waits there a
// step.
TEST(Coordination, UnderPrecedenceOncomingAgentsKeepRight) {
  auto corridor = [](int range) {
    return two_lane_head_on(range, R"("k_stat": 7, "k_dyna": 2, "rule": "precedence")");
  };
  for (int range : {2, 4, 6}) {
    const Scenario sc = corridor(range);
    const Shield shield(sc);
    int steps_on = 0;
    int steps_off = 0;
    int east_in_south_lane = 0;  // episodes in which "east" entered the southern lane
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const PretrainedFleet fleet = q_learned(sc, seed);
      for (const bool keep : {true, false}) {
        OursSettings os = at_horizons(sc);
        os.keep_right = keep;
        OursController ours(shield, fleet, os);
        const Episode e = run_episode(shield, ours, {.seed = seed, .record_trace = keep});
        ASSERT_TRUE(e.result.steps.has_value()) << "range " << range << " seed " << seed;
        EXPECT_EQ(e.result.collisions, 0u);
        (keep ? steps_on : steps_off) += *e.result.steps;
        if (!keep) continue;
        EXPECT_EQ(*e.result.steps, 8) << "range " << range << " seed " << seed;
        for (const auto& step : e.trace.at("steps")) {
          if (step.at("positions").at(1).at(1).get<int>() == 1) {
            ++east_in_south_lane;
            break;
          }
        }
      }
    }
    std::cout << "head-on under precedence, range " << range << ": " << steps_on << " steps in 20 episodes, "
              << steps_off << " with the ranks alone\n";
    EXPECT_EQ(steps_on, 20 * 8) << "range " << range;
    EXPECT_GT(steps_off, 20 * 8) << "range " << range;  // the negative control
    EXPECT_EQ(east_in_south_lane, 0) << "range " << range;
  }
}

// Under the paper's rule two agents diagonally apart in a two-lane pocket
// whose way out a parked agent shuts hold each other for good: each cell
// either could step to lies in the other's reach. In the bench's 12 x 2
// corridor with four agents, at sensing range 4, the episode of seed 4 got
// there: "w2" stepped down beside the parked "e2" to make way, diagonally
// from "w1", and both stood to the end. With avoid_deadlock no agent takes
// such a step, and every episode at ranges 2, 4 and 6 finishes; without it
// (the control) range 4 loses that episode and others. Measured with
// neighbours modelled a step behind, as they were then: with
// latest_heading (2026-12-22) range 2 loses the episode of seed 15 to a
// deadlock the rule cannot foresee (an agent steps beside a corner just as
// a neighbour parks on the cell that would have let it out;
// docs/benchmarks.md, "A neighbour modelled by its latest move"), so range
// 2 runs with it off; ranges 4 and 6 run with the defaults.
TEST(Coordination, NoAgentStepsIntoADeadlock) {
  auto corridor = [](int range) {
    const std::string r = std::to_string(range);
    return parse(R"({"format": "pshield-scenario/1", "name": "lanes",
        "map": {"rows": ["............", "............"]},
        "agents": [{"name": "e1", "start": [0, 0], "goal": [11, 0], "sensing_range": )" +
                 r + R"(},
                   {"name": "w1", "start": [11, 1], "goal": [0, 1], "sensing_range": )" +
                 r + R"(},
                   {"name": "e2", "start": [2, 1], "goal": [9, 1], "sensing_range": )" +
                 r + R"(},
                   {"name": "w2", "start": [9, 0], "goal": [2, 0], "sensing_range": )" +
                 r + R"(}],
        "shield": {"k_stat": 7, "k_dyna": 2}})");
  };
  for (int range : {2, 4, 6}) {
    const Scenario sc = corridor(range);
    int finished_on = 0;
    int finished_off = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const PretrainedFleet fleet = q_learned(sc, seed);
      OursSettings os = at_horizons(sc);
      os.latest_heading = range != 2;
      const EpisodeResult on = run_ours(sc, fleet, os, seed);
      EXPECT_TRUE(on.steps.has_value()) << "range " << range << " seed " << seed;
      EXPECT_EQ(on.collisions, 0u);
      if (on.steps) ++finished_on;
      os.avoid_deadlock = false;
      const EpisodeResult off = run_ours(sc, fleet, os, seed);
      EXPECT_EQ(off.collisions, 0u);
      if (off.steps) ++finished_off;
    }
    std::cout << "two-lane corridor, 4 agents, range " << range << ": " << finished_on << "/20 finished, "
              << finished_off << "/20 without avoid_deadlock\n";
    EXPECT_EQ(finished_on, 20);
    if (range == 4) {
      EXPECT_LT(finished_off, 20);  // the negative control
    }
  }
  // The episode itself: without the rule "w1" and "w2" end where they held
  // each other, on [11, 0] and [10, 1], beside "e2" parked on [9, 1].
  const Scenario sc = corridor(4);
  const Shield shield(sc);
  const PretrainedFleet fleet = q_learned(sc, 4);
  OursSettings os = at_horizons(sc);
  os.avoid_deadlock = false;
  OursController ours(shield, fleet, os);
  const Episode e = run_episode(shield, ours, {.seed = 4, .record_trace = true});
  EXPECT_FALSE(e.result.steps.has_value());
  const auto& last = e.trace.at("final_positions");
  EXPECT_EQ(last.at(1), nlohmann::json::parse("[11, 0]"));
  EXPECT_EQ(last.at(3), nlohmann::json::parse("[10, 1]"));
  EXPECT_EQ(last.at(2), nlohmann::json::parse("[9, 1]"));
}

}  // namespace
}  // namespace pshield

namespace pshield {
namespace {

// A grid from rows in the map legend (is_free_glyph).
Grid grid_of(const std::vector<std::string>& rows) {
  std::vector<std::uint8_t> blocked;
  for (const std::string& r : rows) {
    for (const char c : r) blocked.push_back(is_free_glyph(c) ? 0 : 1);
  }
  return Grid(static_cast<std::int64_t>(rows.front().size()), static_cast<std::int64_t>(rows.size()),
              std::move(blocked));
}

// `count` random agents on den312d in `dir`, drawn with `seed` as `pshield
// experiment fleet --map den312d.map --agents COUNT --seed SEED` draws them.
Scenario den_fleet(const std::filesystem::path& dir, std::size_t count, std::uint64_t seed) {
  FleetSpec spec;
  spec.map = dir / "den312d.map";
  spec.count = count;
  spec.seed = seed;
  return fleet_scenario(spec);
}

}  // namespace

// A 10 x 12 room (every cell of width 10 or more: open) with a 3-wide
// corridor leaving it east over 10 cells. The corridor's cells within
// reach of the room (at least 16 open cells in the 11 x 11 window) are a
// passage; the room and the corridor's far end are not. The cross of
// exp2 (3-wide arms around a 3 x 3 centre, 9 open cells) has no passage,
// but would with a threshold of one open cell (the control).
TEST(Passages, ANarrowWayWithRoomBesideItIsAPassage) {
  std::vector<std::string> rows(12, std::string(10, '.') + std::string(10, '#'));
  for (int y = 4; y <= 6; ++y) rows[static_cast<std::size_t>(y)] = std::string(20, '.');
  const Grid g = grid_of(rows);
  const std::vector<std::uint8_t> p = passage_cells(g, {});
  ASSERT_EQ(p.size(), g.cell_count());
  for (std::int64_t y = 0; y < 12; ++y) {
    for (std::int64_t x = 0; x < 20; ++x) {
      const bool corridor = x >= 10 && y >= 4 && y <= 6;
      // Open columns in the window of x: the room's columns x - 5 .. 9, 11
      // rows (or fewer at the room's edge) each.
      const bool expected = corridor && x <= 13;
      EXPECT_EQ(p[g.index({x, y})] != 0, expected) << "[" << x << ", " << y << "]";
    }
  }
  const Scenario exp2 = load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / "exp2-symmetric.json", {});
  const Grid& cross = exp2.grid();
  const std::vector<std::uint8_t> none = passage_cells(cross, {});
  EXPECT_EQ(std::count(none.begin(), none.end(), 1), 0);
  PassageSettings any;
  any.open_cells = 1;  // the control: the centre's 9 open cells suffice
  const std::vector<std::uint8_t> arms = passage_cells(cross, any);
  EXPECT_GT(std::count(arms.begin(), arms.end(), 1), 0);
  EXPECT_EQ(arms[cross.index({6, 3})], 1);  // the north arm, beside the centre
  EXPECT_EQ(arms[cross.index({6, 6})], 0);  // the centre is open, not narrow
  EXPECT_THROW((void)passage_cells(cross, {.width = -1}), std::invalid_argument);
  // The thresholds are inclusive: [13, 4]'s window holds exactly 20 open
  // cells (columns 8 and 9, rows 0 to 9), and the room's narrowest open
  // cells are exactly 10 wide.
  PassageSettings twenty;
  twenty.open_cells = 20;
  const std::vector<std::uint8_t> p20 = passage_cells(g, twenty);
  EXPECT_EQ(p20[g.index({13, 4})], 1);
  twenty.open_cells = 21;
  EXPECT_EQ(passage_cells(g, twenty)[g.index({13, 4})], 0);
  PassageSettings ten;
  ten.open_width = 10;
  EXPECT_EQ(passage_cells(g, ten), p);
  ten.open_width = 11;  // the room's rows (10 wide) no longer count
  EXPECT_NE(passage_cells(g, ten), p);
}

// 100 random agents on den312d drawn with seed 40 (`pshield experiment fleet
// --map den312d.map --agents 100 --seed 40`), pretrained with the walls.
// Under the paper's rule a crowd waiting at a mouth of the 3-wide corridor
// between the middle rooms seals it: 68 agents arrive in 2,000 steps (the
// control, without the passage rank). With the agents in the corridor
// first, every agent arrives but those sealed off (since stepping aside to
// the right, 2026-12-25, one agent is: 99 home; before, all 100). Stepping
// aside alone also brings 99 home, but in 12.3 x the sum of shortest paths
// against 7.1 x with the rank (asserted: at least 1.5 x the agent-steps),
// and the control that jams has both off.
TEST(Coordination, TheAgentsInAPassageGoFirst) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  const Grid g = read_movingai_map(dir / "den312d.map");
  const std::vector<std::uint8_t> p = passage_cells(g, {});
  EXPECT_EQ(p[g.index({28, 47})], 1);  // the corridor between the middle rooms
  const Scenario sc = den_fleet(dir, 100, 40);
  const PretrainedFleet fleet = pretrain_with_walls(sc);
  OursSettings os = at_horizons(sc);
  const EpisodeResult first = run_ours(sc, fleet, os, 40);
  const auto home = static_cast<std::size_t>(std::count(first.success.begin(), first.success.end(), true));
  EXPECT_EQ(home + first.sealed_count(), sc.agents().size()) << "success " << first.success_share();
  EXPECT_GE(first.success_share(), 0.99);
  EXPECT_EQ(first.collisions, 0u);
  os.passage_first = false;
  const EpisodeResult slow = run_ours(sc, fleet, os, 40);
  EXPECT_GE(2 * slow.agent_steps, 3 * first.agent_steps);
  os.response.sidestep_right = false;  // the control
  const EpisodeResult sealed = run_ours(sc, fleet, os, 40);
  EXPECT_FALSE(sealed.steps.has_value());
  EXPECT_LE(sealed.success_share(), 0.9);
  EXPECT_EQ(sealed.collisions, 0u);
}

// Under the precedence rule the passage rank is off: the same fleet runs
// the same episode with and without it.
TEST(Coordination, UnderPrecedenceThePassageRankIsOff) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  const Scenario drawn = den_fleet(dir, 60, 40);
  ShieldSpec shield = drawn.shield();
  shield.rule = Rule::precedence;
  const Scenario sc = drawn.with_shield(shield);
  const PretrainedFleet fleet = pretrain_with_walls(sc);
  OursSettings os = at_horizons(sc);
  const EpisodeResult on = run_ours(sc, fleet, os, 40);
  os.passage_first = false;
  const EpisodeResult off = run_ours(sc, fleet, os, 40);
  EXPECT_EQ(on.steps, off.steps);
  EXPECT_EQ(on.final_cells, off.final_cells);
  EXPECT_EQ(on.total_return, off.total_return);
}

}  // namespace pshield
