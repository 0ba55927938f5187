#include "pshield/runtime/simulator.hpp"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include "pshield/models/movingai.hpp"
#include "pshield/models/scenario_io.hpp"
#include "random_scenario.hpp"
#include "test_support.hpp"

namespace pshield {
namespace {

Scenario example(const char* name) {
  return load_scenario(std::filesystem::path(PSHIELD_EXAMPLES_DIR) / name, MapSearchPath{});
}

TEST(Simulator, ShieldedRandomAgentsNeverCollideOnThePaperScenarios) {
  std::uint64_t agent_steps = 0;
  for (const char* name : {"exp1-narrow-corridor.json", "exp2-symmetric.json", "exp3-crowded-passage.json"}) {
    const Shield shield(example(name));
    RandomController random;
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
      const Episode ep = run_episode(shield, random, {.seed = seed, .record_trace = false});
      EXPECT_EQ(ep.result.collisions, 0u) << name << " seed " << seed;
      EXPECT_EQ(ep.result.unsafe_moves, 0u) << name << " seed " << seed;
      agent_steps += ep.result.agent_steps;
    }
  }
  EXPECT_GE(agent_steps, 50'000u);
}

// The same shields, unshielded: the counters do see collisions and walls.
TEST(Simulator, UnshieldedRandomAgentsDoCollide) {
  const Scenario base = example("exp2-symmetric.json");
  std::vector<AgentSpec> agents(base.agents().begin(), base.agents().end());
  for (auto& a : agents) a.shielded = false;
  const Shield shield(Scenario(base.name(), base.grid(), agents, {}, base.rewards(), base.episode(), base.horizons()));
  RandomController random;
  std::uint64_t collisions = 0;
  std::uint64_t unsafe = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Episode ep = run_episode(shield, random, {.seed = seed, .record_trace = false});
    collisions += ep.result.collisions;
    unsafe += ep.result.unsafe_moves;
    EXPECT_EQ(ep.result.interventions, 0u);
  }
  EXPECT_GT(collisions, 0u);
  EXPECT_GT(unsafe, 0u);
}

TEST(Simulator, SameSeedSameTraceByteForByte) {
  const Shield shield(example("exp3-crowded-passage.json"));
  RandomController a;
  RandomController b;
  const std::string t1 = run_episode(shield, a, {.seed = 7, .record_trace = true}).trace.dump();
  const std::string t2 = run_episode(shield, b, {.seed = 7, .record_trace = true}).trace.dump();
  const std::string t3 = run_episode(shield, a, {.seed = 8, .record_trace = true}).trace.dump();
  EXPECT_EQ(t1, t2);
  EXPECT_NE(t1, t3);
  GreedyController g;
  EXPECT_EQ(run_episode(shield, g, {.seed = 3, .record_trace = true}).trace.dump(),
            run_episode(shield, g, {.seed = 3, .record_trace = true}).trace.dump());
}

TEST(Simulator, GreedyAloneTakesAShortestPath) {
  const Scenario sc = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "one", "map": {"rows": ["#######", "#.....#", "#.###.#", "#.....#", "#######"]},
          "agents": [{"name": "a", "start": [1, 1], "goal": [5, 3]}]})",
      "one.json", ".");
  const Shield shield(sc);
  GreedyController g;
  const Episode ep = run_episode(shield, g, {.seed = 1, .record_trace = true});
  ASSERT_TRUE(ep.result.steps);
  EXPECT_EQ(*ep.result.steps, 6);
  EXPECT_DOUBLE_EQ(ep.result.total_return, 100 - 6);
  EXPECT_TRUE(ep.result.success[0]);
  EXPECT_EQ(ep.trace["steps"].size(), 6u);
  EXPECT_EQ(ep.trace["final_positions"][0], nlohmann::json::parse("[5, 3]"));
  EXPECT_EQ(ep.trace["format"], "pshield-trace/1");
}

TEST(Simulator, InterventionsAreCountedAndTraced) {
  // Head-on in a one-cell corridor: the shield holds both greedy agents.
  const Scenario sc = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "head-on", "map": {"rows": ["#####", "#...#", "#####"]},
          "agents": [{"name": "a", "start": [1, 1], "goal": [3, 1]}, {"name": "b", "start": [3, 1], "goal": [1, 1]}],
          "episode": {"max_steps": 10}})",
      "h.json", ".");
  const Shield shield(sc);
  GreedyController g;
  const Episode ep = run_episode(shield, g, {.seed = 1, .record_trace = true});
  EXPECT_FALSE(ep.result.steps);  // livelock: the cap is reached
  EXPECT_EQ(ep.result.interventions, 20u);
  EXPECT_EQ(ep.result.collisions, 0u);
  EXPECT_EQ(ep.trace["steps"][0]["events"][0]["kind"], "shield_intervention");
}

// Over random scenarios that meet the sensing condition (proofs/THEOREM.md,
// condition S: every range >= 2 satisfies it for any mix of motion models),
// shielded random agents never collide; at least 10^5 agent-steps in all.
std::uint64_t g_agent_steps = 0;

// shielded_step (the Python environment's step) with a controller's
// proposals, asked as run_episode asks them, walks run_episode's trace.
TEST(ShieldedStep, WalksRunEpisodesTrace) {
  for (const char* name : {"exp1-narrow-corridor.json", "exp2-symmetric.json", "exp3-crowded-passage-vanish.json"}) {
    const Shield shield(example(name));
    const Scenario& sc = shield.scenario();
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      RandomController random;
      const Episode ep = run_episode(shield, random, {.seed = seed, .record_trace = true});
      random.reset(sc, seed);
      JointState s = initial_state(sc);
      ObservationBuffer buf;
      std::uint64_t interventions = 0;
      for (const auto& recorded : ep.trace["steps"]) {
        std::vector<Action> proposals(sc.agents().size(), Action::stay);
        for (std::size_t i = 0; i < proposals.size(); ++i) {
          if (agent_active(sc, s, i)) proposals[i] = random.propose(i, shield.observe(i, s, buf));
        }
        const ShieldedStep r = shielded_step(shield, s, proposals, buf);
        // The same with the observations made beforehand (the Python environment's way).
        std::vector<ObservationBuffer> bufs(proposals.size());
        std::vector<Observation> observations(proposals.size());
        for (std::size_t i = 0; i < proposals.size(); ++i) {
          observations[i].agent = static_cast<std::uint32_t>(i);
          if (s.on_grid[i] != 0) observations[i] = shield.observe(i, s, bufs[i]);
        }
        const ShieldedStep kept = shielded_step(shield, s, proposals, observations);
        ASSERT_EQ(kept.actions, r.actions);
        ASSERT_EQ(kept.world.next, r.world.next);
        for (std::size_t i = 0; i < proposals.size(); ++i) {
          ASSERT_EQ(to_string(r.actions[i]), recorded["actions"][i].get<std::string>()) << name << " seed " << seed;
          interventions += r.intervened[i];
        }
        s = r.world.next;
      }
      EXPECT_EQ(interventions, ep.result.interventions) << name << " seed " << seed;
      for (std::size_t i = 0; i < s.positions.size(); ++i) {
        const Coord c = sc.grid().coord(s.positions[i]);
        EXPECT_EQ(ep.trace["final_positions"][i], nlohmann::ordered_json::array({c.x, c.y})) << name;
      }
    }
  }
}

// The mutant: without the shield the same step lets two agents meet.
TEST(ShieldedStep, FiltersAHeadOnMoveThatUnshieldedCollides) {
  const Shield shield(load_scenario(
      std::filesystem::path(PSHIELD_SOURCE_DIR) / "tests/data/good/two_agents_see_each_other.json", MapSearchPath{}));
  const Scenario& sc = shield.scenario();
  JointState s = initial_state(sc);
  s.positions = {sc.grid().index({1, 1}), sc.grid().index({3, 1})};
  const std::vector<Action> head_on = {Action::right, Action::left};
  ObservationBuffer buf;
  const ShieldedStep shielded = shielded_step(shield, s, head_on, buf);
  EXPECT_EQ(shielded.actions, (std::vector<Action>{Action::stay, Action::stay}));
  EXPECT_EQ(shielded.intervened, (std::vector<std::uint8_t>{1, 1}));
  EXPECT_TRUE(shielded.world.conflicts.empty());
  const ShieldedStep unshielded = shielded_step(shield, s, head_on, buf, /*shielded_controller=*/false);
  EXPECT_EQ(unshielded.actions, head_on);
  EXPECT_EQ(unshielded.world.conflicts.size(), 1u);
  // Observations handed in must be each agent's own.
  std::vector<ObservationBuffer> bufs(2);
  const std::vector<Observation> swapped = {shield.observe(1, s, bufs[1]), shield.observe(0, s, bufs[0])};
  EXPECT_THROW((void)shielded_step(shield, s, head_on, swapped), std::logic_error);
}

RC_GTEST_PROP(SimulatorProp, ShieldedAgentsNeverCollide, ()) {
  test::RandomLimits l;
  l.max_side = 8;
  l.max_agents = 5;
  l.all_shielded = true;
  const Scenario base = test::random_scenario(l);
  std::vector<AgentSpec> agents(base.agents().begin(), base.agents().end());
  for (auto& a : agents) a.sensing_range = *rc::gen::inRange(2, 5);
  EpisodeSettings ep = base.episode();
  ep.max_steps = 200;
  const Shield shield(Scenario(base.name(), base.grid(), agents, {base.coins().begin(), base.coins().end()},
                               base.rewards(), ep, base.horizons()));
  RandomController random;
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  // Episodes until this scenario has seen 3000 agent-steps (or 300 episodes).
  std::uint64_t steps = 0;
  for (std::uint64_t k = 0; k < 300 && steps < 3000; ++k) {
    const Episode e = run_episode(shield, random, {.seed = seed + k, .record_trace = false});
    RC_ASSERT(e.result.collisions == 0u);
    RC_ASSERT(e.result.unsafe_moves == 0u);
    steps += e.result.agent_steps;
  }
  g_agent_steps += steps;
}

TEST(SimulatorProp, CoveredAtLeastOneHundredThousandAgentSteps) {
  // Runs after the property above (same binary, declaration order).
  if (g_agent_steps == 0) GTEST_SKIP() << "run together with SimulatorProp.ShieldedAgentsNeverCollide";
  EXPECT_GE(g_agent_steps, 100'000u);
}

// On well-formed instances (generate_scen's well_formed) nobody is ever
// sealed off, whatever the policy; on random goals of the same maze the
// same policy does seal agents off (the property is not vacuous).
TEST(SealedOff, NeverOnWellFormedInstances) {
  PSHIELD_REQUIRE_MOVINGAI(dir);
  const Grid g = read_movingai_map(dir / "maze-32-32-2.map");
  std::size_t sealed_plain = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    for (const bool well_formed : {true, false}) {
      const auto entries = generate_scen(g, "maze-32-32-2.map", 60, seed, well_formed);
      std::vector<AgentSpec> agents;
      for (std::size_t i = 0; i < entries.size(); ++i) {
        AgentSpec a;
        a.name = "a" + std::to_string(i);
        a.start = g.index(entries[i].start);
        a.task = GoalTask{g.index(entries[i].goal)};
        agents.push_back(std::move(a));
      }
      EpisodeSettings episode;
      episode.max_steps = 400;
      const Shield shield(Scenario("maze", g, agents, {}, {}, episode));
      GreedyController greedy;
      const EpisodeResult r = run_episode(shield, greedy, {.seed = seed}).result;
      if (well_formed) {
        EXPECT_EQ(r.sealed_count(), 0u) << "seed " << seed;
      } else {
        sealed_plain += r.sealed_count();
      }
    }
  }
  EXPECT_GT(sealed_plain, 0u);
}

}  // namespace
}  // namespace pshield

#include "pshield/runtime/baselines.hpp"

namespace pshield {
namespace {

// The head-on meeting of the runtime issue: a corridor with one passing bay.
// MIS (greedy on Q^tr, stay as backup) deadlocks for every seed.
TEST(Mis, StaysStuckInAHeadOnCorridorMeeting) {
  const Scenario sc = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "head-on", "map": {"rows": ["#######", "#.....#", "###.###", "#######"]},
          "agents": [{"name": "a", "start": [1, 1], "goal": [5, 1]}, {"name": "b", "start": [5, 1], "goal": [1, 1]}],
          "episode": {"max_steps": 100}})",
      "head-on.json", ".");
  const Shield shield(sc);
  int reached = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    PretrainSettings settings;
    settings.seed = seed;
    const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::q_learning, settings);
    MisController mis(fleet);
    const Episode ep = run_episode(shield, mis, {.seed = seed, .record_trace = false});
    EXPECT_EQ(ep.result.collisions, 0u);
    if (ep.result.steps) ++reached;
  }
  EXPECT_EQ(reached, 0);
}

TEST(Mis, AloneItFollowsItsTrainedPolicyToTheGoal) {
  const Scenario sc = parse_scenario(
      R"({"format": "pshield-scenario/1", "name": "one", "map": {"rows": ["......", "......", "......"]},
          "agents": [{"name": "a", "start": [0, 0], "goal": [5, 2]}]})",
      "one.json", ".");
  const Shield shield(sc);
  const PretrainedFleet fleet = pretrain_fleet(sc, PretrainMethod::exact, {});
  MisController mis(fleet);
  const Episode ep = run_episode(shield, mis, {.seed = 1, .record_trace = false});
  ASSERT_TRUE(ep.result.steps);
  EXPECT_EQ(*ep.result.steps, 7);
  EXPECT_GT(fleet.seconds, 0.0);
}

}  // namespace
// sealed_off: an agent whose every way home crosses a parked agent is sealed
// off; one with a way around, or whose blocker is not done, or under
// on_done "vanish", is not. Diagonal moves pass between parked agents (only
// walls cut corners), so an 8-connected agent slips through where a
// 4-connected one is sealed off.
TEST(SealedOff, ParkedAgentsCutEveryWayHome) {
  // Row 0 is a corridor; row 1 is open only at its ends, a way round.
  const Grid corridor(5, 1, std::vector<std::uint8_t>(5, 0));
  auto agent = [&](const Grid& g, const char* name, Coord start, Coord goal, MotionModel m = {}) {
    AgentSpec a;
    a.name = name;
    a.start = g.index(start);
    a.task = GoalTask{g.index(goal)};
    a.motion = m;
    return a;
  };
  const std::vector<AgentSpec> two{agent(corridor, "parked", {2, 0}, {2, 0}), agent(corridor, "east", {0, 0}, {4, 0})};
  const Scenario sc("corridor", corridor, two, {});
  const std::vector<Cell> cells{corridor.index({2, 0}), corridor.index({1, 0})};
  EXPECT_EQ(sealed_off(sc, cells, {true, false}), (std::vector<bool>{false, true}));
  // Negative controls: the blocker not done; the goal on the near side;
  // parked agents gone (vanish).
  EXPECT_EQ(sealed_off(sc, cells, {false, false}), (std::vector<bool>{false, false}));
  const std::vector<AgentSpec> near{two[0], agent(corridor, "east", {0, 0}, {1, 0})};
  EXPECT_EQ(sealed_off(Scenario("near", corridor, near, {}), std::vector<Cell>{cells[0], corridor.index({0, 0})},
                       {true, false}),
            (std::vector<bool>{false, false}));
  EpisodeSettings vanish;
  vanish.on_done = OnDone::vanish;
  EXPECT_EQ(sealed_off(Scenario("vanish", corridor, two, {}, {}, vanish), cells, {true, false}),
            (std::vector<bool>{false, false}));
  // A way round: the same corridor with an open second row.
  const Grid loop(5, 2, std::vector<std::uint8_t>(10, 0));
  const std::vector<AgentSpec> round{agent(loop, "parked", {2, 0}, {2, 0}), agent(loop, "east", {0, 0}, {4, 0})};
  EXPECT_EQ(sealed_off(Scenario("loop", loop, round, {}), std::vector<Cell>{loop.index({2, 0}), loop.index({1, 0})},
                       {true, false}),
            (std::vector<bool>{false, false}));
  // Two parked agents diagonal across a 2 x 2 square.
  const Grid square(2, 2, std::vector<std::uint8_t>(4, 0));
  for (const auto kind : {MotionModel::Kind::four_connected, MotionModel::Kind::eight_connected}) {
    const std::vector<AgentSpec> three{agent(square, "p", {1, 0}, {1, 0}), agent(square, "q", {0, 1}, {0, 1}),
                                       agent(square, "x", {0, 0}, {1, 1}, MotionModel(kind))};
    const bool sealed = sealed_off(Scenario("square", square, three, {}),
                                   std::vector<Cell>{square.index({1, 0}), square.index({0, 1}), square.index({0, 0})},
                                   {true, true, false})[2];
    EXPECT_EQ(sealed, kind == MotionModel::Kind::four_connected);
  }
}

// run_episode reports it: on the corridor, an agent parked at once on the
// middle cell seals off the one behind it for good.
TEST(SealedOff, RunEpisodeReportsIt) {
  const Grid corridor(5, 1, std::vector<std::uint8_t>(5, 0));
  std::vector<AgentSpec> agents(2);
  agents[0].name = "parked";
  agents[0].start = corridor.index({1, 0});
  agents[0].task = GoalTask{corridor.index({2, 0})};
  agents[1].name = "east";
  agents[1].start = corridor.index({0, 0});
  agents[1].task = GoalTask{corridor.index({4, 0})};
  EpisodeSettings short_episode;
  short_episode.max_steps = 20;
  const Shield shield(Scenario("corridor", corridor, agents, {}, {}, short_episode));
  GreedyController greedy;
  const EpisodeResult r = run_episode(shield, greedy, {.seed = 1}).result;
  EXPECT_FALSE(r.steps.has_value());
  EXPECT_EQ(r.success, (std::vector<bool>{true, false}));
  EXPECT_EQ(r.sealed, (std::vector<bool>{false, true}));
  EXPECT_EQ(r.sealed_count(), 1u);
}

}  // namespace pshield
