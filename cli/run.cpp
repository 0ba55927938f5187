#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "command.hpp"
#include "controllers.hpp"
#include "format.hpp"
#include "performance.hpp"
#include "policy.hpp"
#include "progress.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/scenario_io.hpp"
#include "run_summary.hpp"

namespace pshield::cli {

void register_run(CLI::App& app, Common& common, Action& action) {
  struct Options {
    std::string scenario;
    std::string method = "ours";
    std::string protocol = "priority";
    std::string r_shield = "paper";
    std::string pretrain = "auto";
    bool with_obstacles = false;
    int episodes = 10;
    std::uint64_t seed = 1;
    std::string trace;
    std::string policy;
    bool json = false;
    bool exact = false;
    bool no_protocol = false;
    int k_stat = 0;
    int k_dyna = -1;
    int threads = 1;
    Overrides overrides;
    std::string map;   // --map: a fleet from a MovingAI map instead of a scenario file
    std::string scen;  // --scen: its agents (default: random, drawn with --seed)
    std::size_t agents = 0;
    int sensing_range = 2;
    int max_steps = 2000;
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "run", "Run shielded episodes in the simulator and report return, steps, success, collisions, T_pre and T_dep");
  auto* scenario_opt = sub->add_option("scenario", opts->scenario, "Scenario file (.json); or --map and --agents");
  auto* map_opt =
      sub->add_option("--map", opts->map,
                      "Run a fleet on this MovingAI .map instead of a scenario file (searched like scen-gen's map)")
          ->excludes(scenario_opt);
  sub->add_option("--scen", opts->scen, "With --map: take the first --agents agents of this MovingAI .scen")
      ->needs(map_opt);
  sub->add_option("--agents", opts->agents,
                  "With --map: the fleet's size (without --scen, that many random agents, drawn with --seed as "
                  "scen-gen --seed draws them)")
      ->needs(map_opt)
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--sensing-range", opts->sensing_range, "With --map: every agent's sensing range")
      ->needs(map_opt)
      ->check(CLI::Range(0, AgentSpec::kMaxSensingRange))
      ->capture_default_str();
  sub->add_option("--max-steps", opts->max_steps, "With --map: the episode's max_steps")
      ->needs(map_opt)
      ->check(CLI::Range(1, EpisodeSettings::kMaxSteps))
      ->capture_default_str();
  sub->add_option("--method", opts->method,
                  "ours (predictive shield with MB-FH-IQL and the conflict protocol), mis (greedy on the pretrained "
                  "Q-table, shield with stay), dynaq (Dyna-Q shield: re-plan on the local frame when the greedy "
                  "rollout is unsafe), dmps (finite-horizon local planner), greedy (shortest path on the static map), "
                  "iql (joint independent Q-learning, unshielded), random (uniform proposals)")
      ->check(CLI::IsMember({"ours", "mis", "dynaq", "dmps", "iql", "greedy", "random"}))
      ->capture_default_str();
  sub->add_option("--policy", opts->policy, "A pshield-policy/1 from pshield train (default: train first)");
  add_pretrain_option(*sub, opts->pretrain,
                      "Without --policy, how Q^tr is learned: auto (q-learning on maps of fewer than 1024 cells, exact "
                      "with the walls on maps of 1024 cells or more), q-learning or exact (dynamic programming)");
  sub->add_flag("--with-obstacles", opts->with_obstacles, "Pretrain on the real map instead of an empty one");
  sub->add_option("--episodes", opts->episodes, "Number of episodes")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  sub->add_option("--seed", opts->seed, "Seed of episode 0 (episode k uses seed + k); same seed, same trace")
      ->capture_default_str();
  sub->add_option("--trace", opts->trace, "Write the pshield-trace/1 of episode 0 to this file");
  sub->add_flag("--json", opts->json, "Print one JSON object instead of a table");
  sub->add_flag("--exact", opts->exact,
                "ours: solve the static and dynamic games by exact dynamic programming instead of sampled Q-learning");
  sub->add_flag("--no-protocol", opts->no_protocol, "ours: the predictive shield without the conflict protocol");
  sub->add_option("--protocol", opts->protocol,
                  "ours: how the conflict protocol breaks symmetry: priority (roles from ranks of the agents' names, "
                  "the others make way) or paper (Algorithm 2's two-step branches drawn with a decaying probability)")
      ->check(CLI::IsMember(kProtocolValues))
      ->capture_default_str();
  sub->add_option("--r-shield", opts->r_shield,
                  "ours: the reward of a move the worst case refuses in MB-FH-IQL: paper (r_step, the paper's "
                  "definition) or collision (r_step + r_collision)")
      ->check(CLI::IsMember({"paper", "collision"}))
      ->capture_default_str();
  sub->add_option("--k-stat", opts->k_stat, "Static horizon (default: the scenario's shield.k_stat)")
      ->check(CLI::Range(1, Horizons::kMax));
  sub->add_option("--k-dyna", opts->k_dyna, "Dynamic horizon (default: the scenario's shield.k_dyna)")
      ->check(CLI::Range(0, Horizons::kMax));
  add_threads_option(
      *sub, opts->threads,
      "Threads for pretraining and for the agents' decisions in a step (the results do not depend on it)");
  add_override_options(*sub, opts->overrides, true);
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    if (opts->scenario.empty() && opts->map.empty()) throw CLI::RequiredError("a scenario file or --map");
    if (!opts->map.empty() && opts->agents == 0) throw CLI::RequiredError("--agents (with --map)");
    action = [opts, &common]() -> int {
      const MapSearchPath search = common.search_path();
      auto load = [&]() -> Scenario {
        if (opts->map.empty()) return load_scenario(opts->scenario, search);
        FleetSpec spec;
        spec.map = search.resolve(opts->map, ".", "<command line>", "--map");
        if (!opts->scen.empty()) spec.scen = search.resolve(opts->scen, ".", "<command line>", "--scen");
        spec.count = opts->agents;
        spec.seed = opts->seed;
        spec.sensing_range = opts->sensing_range;
        spec.max_steps = opts->max_steps;
        return fleet_scenario(spec);
      };
      // --actions changes the tables, so a policy belongs to the scenario with it.
      const Scenario as_written = with_actions_override(load(), opts->overrides.actions);
      const Scenario scenario =
          with_rule_override(with_parked_override(as_written, opts->overrides.parked), opts->overrides.rule);
      const Shield shield(scenario);
      std::optional<TrainedPolicy> policy;
      std::unique_ptr<Controller> controller;
      const int k_stat = opts->k_stat > 0 ? opts->k_stat : scenario.horizons().stat;
      const int k_dyna = opts->k_dyna >= 0 ? opts->k_dyna : scenario.horizons().dyna;
      const bool learned = method_is_learned(opts->method);
      if (learned) {
        if (!opts->policy.empty()) {
          // A policy belongs to the scenario file as written; --parked and
          // --rule only change what the shields forbid.
          policy = load_policy(opts->policy, as_written, opts->threads);
          if ((policy->request.method == "iql") != (opts->method == "iql")) {
            throw Error(errc::policy_mismatch, {opts->policy, "/method", 0, 0},
                        "a policy trained with --method " + policy->request.method + " cannot run --method " +
                            opts->method + " (iql runs iql tables; the others run the single-agent tables)");
          }
        } else {
          PolicyRequest request;
          request.method = opts->method == "iql" ? "iql" : "ours";
          request.pretrain = opts->pretrain;
          request.with_obstacles = opts->with_obstacles;
          request.seed = opts->seed;
          request.threads = opts->threads;
          ProgressLine training(common.quiet || opts->json);
          policy = train_policy(scenario, request, [&training](std::size_t done, std::size_t total, const char* unit) {
            training.update("run: training", done, total, unit);
          });
        }
      }
      const double t_pre = policy ? policy->seconds() : 0.0;
      controller =
          make_controller(opts->method, shield, policy ? &*policy : nullptr,
                          {.k_stat = k_stat,
                           .k_dyna = k_dyna,
                           .exact = opts->exact,
                           .protocol = !opts->no_protocol,
                           .protocol_kind = opts->protocol == "paper" ? ProtocolKind::paper : ProtocolKind::priority,
                           .penalty = opts->r_shield == "collision" ? DynamicGameSettings::Penalty::collision
                                                                    : DynamicGameSettings::Penalty::paper});
      nlohmann::ordered_json episodes = nlohmann::ordered_json::array();
      double sum_return = 0;
      double sum_success = 0;
      double sum_dep = 0;
      double sum_steps = 0;
      int finished = 0;
      std::uint64_t collisions = 0;
      std::uint64_t interventions = 0;
      std::uint64_t activations = 0;
      RunSummary summary(scenario, opts->method, controller->shielded(), t_pre);
      ProgressLine progress(common.quiet || opts->json);
      for (int e = 0; e < opts->episodes; ++e) {
        progress.update("run", static_cast<std::uint64_t>(e), static_cast<std::uint64_t>(opts->episodes), "episodes");
        const Episode ep = run_episode(shield, *controller,
                                       {.seed = opts->seed + static_cast<std::uint64_t>(e),
                                        .record_trace = e == 0 && !opts->trace.empty(),
                                        .threads = opts->threads});
        if (e == 0 && !opts->trace.empty()) write_output(opts->trace, ep.trace.dump(1) + "\n");
        const EpisodeResult& r = ep.result;
        const double success = r.success_share();
        nlohmann::ordered_json figures = episode_figures(r, opts->seed + static_cast<std::uint64_t>(e));
        figures["sealed"] = r.sealed_count();
        figures["t_pre_s"] = t_pre;
        figures["t_dep_s"] = r.decision_seconds;
        figures["t_step_mean_s"] =
            r.decision_seconds / static_cast<double>(std::max(1, r.steps.value_or(scenario.episode().max_steps)));
        figures["t_step_max_s"] = r.max_step_seconds;
        episodes.push_back(std::move(figures));
        summary.add(opts->seed + static_cast<std::uint64_t>(e), r);
        sum_return += r.total_return;
        sum_success += success;
        sum_dep += r.decision_seconds;
        collisions += r.collisions;
        interventions += r.interventions;
        activations += r.protocol_activations;
        if (r.steps) {
          sum_steps += *r.steps;
          ++finished;
        }
      }
      progress.finish();
      const double n = opts->episodes;
      nlohmann::ordered_json mean = {{"return", sum_return / n},
                                     {"steps", finished == opts->episodes ? nlohmann::ordered_json(sum_steps / n)
                                                                          : nlohmann::ordered_json(nullptr)},
                                     {"success", sum_success / n},
                                     {"collisions", static_cast<double>(collisions) / n},
                                     {"interventions", static_cast<double>(interventions) / n},
                                     {"protocol_activations", static_cast<double>(activations) / n},
                                     {"t_pre_s", t_pre},
                                     {"t_dep_s", sum_dep / n}};
      if (opts->json) {
        nlohmann::ordered_json out{{"scenario", scenario.name()},
                                   {"method", opts->method},
                                   {"shielded", controller->shielded()},
                                   {"episodes", episodes},
                                   {"mean", mean}};
        out.update(summary.json_extras());
        tidy_numbers(out);
        std::cout << out.dump(2) << '\n';
      } else if (!common.quiet) {
        std::cout << summary.text();
      }
      return kExitOk;
    };
  });
}

}  // namespace pshield::cli
