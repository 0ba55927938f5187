#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "format.hpp"
#include "policy.hpp"
#include "progress.hpp"
#include "pshield/models/scenario_io.hpp"

namespace pshield::cli {

void register_train(CLI::App& app, Common& common, Action& action) {
  struct Options {
    std::string scenario;
    std::string out;
    PolicyRequest request;
    bool json = false;
    std::string actions;
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "train", "Train the agents and write a pshield-policy/1: single-agent tables Q^tr (ours) or joint IQL tables");
  sub->add_option("scenario", opts->scenario, "Scenario file (.json)")->required();
  sub->add_option("-o,--output", opts->out, "Policy file")->required();
  sub->add_option("--method", opts->request.method,
                  "ours (each agent alone, the tables Ours, MIS, Dyna-Q and DMPS deploy) or iql (all agents together, "
                  "unshielded, with collision penalties)")
      ->check(CLI::IsMember({"ours", "iql"}))
      ->capture_default_str();
  add_pretrain_option(
      *sub, opts->request.pretrain,
      "ours: auto (q-learning on maps of fewer than 1024 cells, exact with the walls on maps of 1024 "
      "cells or more), q-learning (tabular, alpha 0.1, gamma 0.99) or exact (dynamic programming on the "
      "known model; recomputed on load, so the file stays small)");
  sub->add_flag("--with-obstacles", opts->request.with_obstacles,
                "ours: train on the real map instead of an empty one");
  sub->add_option("--episodes", opts->request.episodes, "Training episodes (default: 3000 for ours, 2000 for iql)")
      ->check(CLI::Range(1, 100000000));
  sub->add_option("--seed", opts->request.seed, "Seed of every random draw of the training")->capture_default_str();
  add_threads_option(*sub, opts->request.threads, "ours: agents train independently, on this many threads");
  sub->add_flag("--json", opts->json, "Print one JSON summary on stdout");
  add_actions_option(*sub, opts->actions);
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      const Scenario scenario =
          with_actions_override(load_scenario(opts->scenario, common.search_path()), opts->actions);
      ProgressLine progress(common.quiet || opts->json);
      const TrainedPolicy policy =
          train_policy(scenario, opts->request, [&progress](std::size_t done, std::size_t total, const char* unit) {
            progress.update("train", done, total, unit);
          });
      progress.finish();
      write_output(opts->out, policy_to_json(scenario, policy).dump() + "\n");
      const nlohmann::ordered_json summary{{"scenario", scenario.name()},
                                           {"method", opts->request.method},
                                           {"policy", opts->out},
                                           {"agents", scenario.agents().size()},
                                           {"t_pre_s", policy.seconds()}};
      if (opts->json) {
        nlohmann::ordered_json tidied = summary;
        tidy_numbers(tidied);
        std::cout << tidied.dump(2) << '\n';
      } else if (!common.quiet) {
        std::cout << escape_control(scenario.name()) << ": trained " << count(scenario.agents().size(), "agent") << " ("
                  << opts->request.method << ") in " << duration(policy.seconds()) << ", wrote "
                  << escape_control(opts->out) << '\n';
      }
      return kExitOk;
    };
  });
}

}  // namespace pshield::cli
