#pragma once
// The Dec-POMDP simulator of docs/semantics.md: synchronous steps in which every
// agent proposes from its own observation only, the shield filters each
// shielded agent's proposal (the runtime applies no action except through
// Shield::filter), and the step function T of models/world.hpp moves the
// world. Reports what the runtime issue asks per episode and records
// pshield-trace/1 traces.

#include <algorithm>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <vector>
#include "pshield/models/rng.hpp"

#include "pshield/models/world.hpp"
#include "pshield/synth/shield.hpp"

namespace pshield {

// A decentralized proposer: one instance per episode, asked once per active
// agent and step, seeing only that agent's observation. Any randomness must
// come from the generator it is given.
class Controller {
 public:
  virtual ~Controller() = default;
  [[nodiscard]] virtual std::string_view name() const = 0;
  virtual void reset(const Scenario& scenario, std::uint64_t seed) = 0;
  [[nodiscard]] virtual Action propose(std::size_t agent, const Observation& observation) = 0;

  // Whether propose() may run for different agents at once (it then keeps
  // all state per agent); run_episode uses threads only then.
  [[nodiscard]] virtual bool concurrent() const { return false; }
  // False for a method that runs without the shield (IQL): its proposals are
  // executed as they are, and the episode is marked unshielded.
  [[nodiscard]] virtual bool shielded() const { return true; }
  // Whether the last propose() for this agent activated the conflict
  // resolution protocol (Algorithm 2).
  [[nodiscard]] virtual bool protocol_activated(std::size_t /*agent*/) const { return false; }
};

// Proposes a uniformly random move of the agent's motion model (or stay):
// the adversary of the safety property tests.
class RandomController final : public Controller {
 public:
  [[nodiscard]] std::string_view name() const override { return "random"; }
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  [[nodiscard]] Action propose(std::size_t agent, const Observation& observation) override;

 private:
  std::vector<MotionModel> motion_;
  Rng rng_;
};

// Follows a shortest path to the goal (or the nearest own coin) on the static
// map, ignoring other agents, ties broken at random: the nominal policy of an
// agent trained alone, with the shield on top it is the paper's MIS baseline
// without learning.
class GreedyController final : public Controller {
 public:
  [[nodiscard]] std::string_view name() const override { return "greedy"; }
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  [[nodiscard]] Action propose(std::size_t agent, const Observation& observation) override;

 private:
  const Scenario* scenario_ = nullptr;
  std::vector<std::vector<std::vector<std::int32_t>>> distance_;  // per agent, per target: BFS distances
  std::vector<std::vector<Cell>> targets_;                        // per agent: goal or own coins
  Rng rng_;
};

// Whether agent i decides in state s: it is on the grid and not done
// (finished agents stay, vanished ones are gone).
[[nodiscard]] bool agent_active(const Scenario& scenario, const JointState& s, std::size_t i);

// The action the runtime applies for a proposal of agent o.agent: phi_i(o, a)
// (Shield::filter) for a shielded agent when the controller runs shielded,
// the proposal itself otherwise. run_episode and shielded_step apply actions
// only through it.
[[nodiscard]] Action deployed_action(const Shield& shield, const Observation& o, Action proposal,
                                     bool shielded_controller = true);

// One joint step with proposals made outside a Controller (the Python
// environment's): every active agent's proposal passes deployed_action on
// the agent's own observation, exactly as in run_episode; inactive agents
// stay; then T (models/world.hpp). `proposals` has one entry per agent, the
// entries of inactive agents are ignored.
struct ShieldedStep {
  StepResult world;
  std::vector<Action> actions;           // what was applied, per agent
  std::vector<std::uint8_t> active;      // 1: the agent decided in this step
  std::vector<std::uint8_t> intervened;  // 1: the shield replaced its proposal
};
[[nodiscard]] ShieldedStep shielded_step(const Shield& shield, const JointState& s, std::span<const Action> proposals,
                                         ObservationBuffer& buf, bool shielded_controller = true);
// The same step with the observations o_i(s) the caller already made with
// shield.observe (the Python environment keeps them, as it hands them to the
// policy): observations[i] must be o_i(s) for every active agent i; other
// entries are not read.
[[nodiscard]] ShieldedStep shielded_step(const Shield& shield, const JointState& s, std::span<const Action> proposals,
                                         std::span<const Observation> observations, bool shielded_controller = true);

struct EpisodeResult {
  double total_return = 0;
  std::optional<int> steps;         // until all done; none when max_steps was reached
  std::vector<bool> success;        // per agent
  std::vector<Cell> final_cells;    // per agent: where it stood at the end
  std::uint64_t collisions = 0;     // vertex conflicts and swaps attempted
  std::uint64_t unsafe_moves = 0;   // attempted moves into walls or hazards
  std::uint64_t interventions = 0;  // proposals the shield replaced by stay
  std::uint64_t agent_steps = 0;    // active agent-steps
  std::uint64_t protocol_activations = 0;
  // Per agent: sealed_off (below) at the end of the episode.
  std::vector<bool> sealed;
  bool shielded = true;         // false: the controller ran without the shield (IQL)
  double decision_seconds = 0;  // time spent proposing and filtering (T_dep)
  double max_step_seconds = 0;  // the slowest joint step's decisions

  // The share of agents done at the end.
  [[nodiscard]] double success_share() const {
    if (success.empty()) return 0;
    return static_cast<double>(std::count(success.begin(), success.end(), true)) / static_cast<double>(success.size());
  }
  // The agents sealed off at the end.
  [[nodiscard]] std::size_t sealed_count() const {
    return static_cast<std::size_t>(std::count(sealed.begin(), sealed.end(), true));
  }
};

// Per agent: whether it is sealed off at the end of an episode, that is, a
// goal task that is not done, and no sequence of its own moves on the map
// leads from where it stands (final_cells[i]) to its goal without entering a
// cell on which a done agent is parked (on_done "stay"; parked agents never
// move again, so no policy can bring it home any more). Such a loss is the
// order in which the agents arrived, not a jam: docs/benchmarks.md, "Sealed
// off". Under on_done "vanish", and for coin tasks, nobody is sealed off.
// `done` and `final_cells` have one entry per agent.
[[nodiscard]] std::vector<bool> sealed_off(const Scenario& scenario, std::span<const Cell> final_cells,
                                           const std::vector<bool>& done);

struct EpisodeOptions {
  std::uint64_t seed = 1;
  bool record_trace = false;
  // Threads for the agents' decisions within a step (a concurrent()
  // controller only); the result does not depend on it.
  int threads = 1;
};

struct Episode {
  EpisodeResult result;
  nlohmann::ordered_json trace;  // pshield-trace/1, when recorded
};

[[nodiscard]] Episode run_episode(const Shield& shield, Controller& controller, const EpisodeOptions& options);

}  // namespace pshield
