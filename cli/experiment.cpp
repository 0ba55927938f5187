// pshield experiment: table1, sweep, merge, regret, plot.

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "experiment.hpp"
#include "experiment_commands.hpp"
#include "pshield/models/error.hpp"

extern char** environ;

namespace pshield::cli {

namespace experiment {

int run_plot(const std::string& dir, const std::string& script, bool quiet) {
  if (!std::filesystem::is_directory(dir)) throw Error(errc::io_read, {dir, {}, 0, 0}, "not a folder");
  if (!std::filesystem::is_regular_file(script)) {
    throw Error(errc::io_read, {script, {}, 0, 0}, "the plotting script is missing (give --script)");
  }
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args{python, script, dir};
  if (quiet) args.emplace_back("--quiet");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    throw Error(errc::io_read, {python, {}, 0, 0}, "cannot start python3");
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  if (!WIFEXITED(status)) return kExitBadInput;
  return WEXITSTATUS(status);
}

// The options of RunOptions, each defined once; the help of the overrides
// and of --jobs says what they apply to in each subcommand.
void add_out_option(CLI::App& sub, RunOptions& o) {
  sub.add_option("-o,--out", o.out, "Output folder")->capture_default_str();
}

void add_jobs_option(CLI::App& sub, RunOptions& o, const std::string& help) {
  sub.add_option("--jobs", o.jobs, help);
}

struct OverrideHelp {
  std::string rule;
  std::string parked;
  std::string actions;
};

void add_override_options(CLI::App& sub, RunOptions& o, const OverrideHelp& help) {
  sub.add_option("--rule", o.rule, help.rule);
  sub.add_option("--parked", o.parked, help.parked);
  sub.add_option("--actions", o.actions, help.actions);
}

void add_protocol_option(CLI::App& sub, RunOptions& o) {
  sub.add_option("--protocol", o.protocol, "Ours' conflict protocol: priority or paper (Algorithm 2)")
      ->capture_default_str();
}

void add_no_timings_option(CLI::App& sub, RunOptions& o) {
  sub.add_flag("--no-timings", o.no_timings,
               "Leave the time columns empty, so that the same arguments write the same bytes");
}

constexpr const char* kJobsHelp = "Threads (default: every local core); the figures but the times do not depend on it";

// -o, --jobs, the overrides, --protocol and --no-timings in that order (sweep
// and fleet; table1 lists its own options between them).
void add_run_options(CLI::App& sub, RunOptions& o, const std::string& jobs_help, const OverrideHelp& help) {
  add_out_option(sub, o);
  add_jobs_option(sub, o, jobs_help);
  add_override_options(sub, o, help);
  add_protocol_option(sub, o);
  add_no_timings_option(sub, o);
}

}  // namespace experiment

void register_experiment(CLI::App& app, Common& common, Action& action) {
  auto* sub = app.add_subcommand("experiment",
                                 "The paper's experiments: Table 1, the random-map sweeps with the cumulative regret, "
                                 "and their figures (CSV, JSON and Markdown under -o DIR)");
  sub->require_subcommand(1);

  auto t1 = std::make_shared<experiment::Table1Options>();
  t1->examples = PSHIELD_EXAMPLES_DIR;
  auto* table1 = sub->add_subcommand(
      "table1",
      "The paper's Table 1: exp1..exp3 with IQL, MIS, Dyna-Q shield, DMPS and Ours at the paper's horizons; writes "
      "DIR/table1.csv (one row per episode), table1.json and table1.md (beside the paper's figures)");
  table1->add_option("--episodes", t1->episodes, "Episodes per scenario and method (1..100000)")->capture_default_str();
  table1->add_option("--seed", t1->seed, "Training seed and seed of episode 0 (episode k uses seed + k)")
      ->capture_default_str();
  experiment::add_out_option(*table1, *t1);
  experiment::add_override_options(
      *table1, *t1,
      {.rule = "Override every scenario's shield.rule: paper or precedence",
       .parked = "Override every scenario's shield.parked: static or mobile",
       .actions = "Override every scenario's episode.actions: paper (the moves) or with_stay (stay as a policy "
                  "action); the policies are trained under it"});
  experiment::add_protocol_option(*table1, *t1);
  experiment::add_jobs_option(*table1, *t1, experiment::kJobsHelp);
  table1->add_option("--scenarios", t1->scenarios, "A subset of exp1,exp2,exp3 (default: all three)");
  table1->add_option("--examples", t1->examples, "The folder of the exp*.json scenarios")->capture_default_str();
  table1->add_flag("--no-optimal", t1->no_optimal, "Skip the optimality yardstick (pshield optimal's search)");
  experiment::add_no_timings_option(*table1, *t1);
  add_common_options(*table1, common);
  table1->callback(
      [t1, &common, &action] { action = [t1, &common] { return experiment::run_table1(*t1, common.quiet); }; });

  auto sw = std::make_shared<experiment::SweepOptions>();
  auto* sweep = sub->add_subcommand(
      "sweep",
      "The paper's scalability study on seeded random size x size maps (every start reaches its goal): "
      "--vary agents (free space), density (4 agents), k-dyna (Ours at k_dyna 1..6 on both), sensing (ranges); "
      "writes DIR/sweep.csv (one row per episode), regret.csv and sweep.md");
  sweep->add_option("--vary", sw->vary, "Sweeps to run, comma-separated: agents, density, k-dyna, sensing (or all)")
      ->required();
  sweep->add_option("--inits", sw->inits, "Random instances per configuration")->capture_default_str();
  sweep->add_option("--size", sw->size, "The maps are size x size")->capture_default_str();
  sweep
      ->add_option("--seed", sw->seed,
                   "Seed of the instances: instance i is drawn (and trained, and run) with "
                   "seed x 1000003 + i")
      ->capture_default_str();
  sweep
      ->add_option("--methods", sw->methods,
                   "Methods of the agents, density and sensing sweeps (ours, mis, dynaq, dmps, iql; Ours there at "
                   "k_dyna 2); k-dyna runs Ours only")
      ->capture_default_str();
  sweep->add_option("--agents", sw->agents, "Agent counts of the free-space configurations")->capture_default_str();
  sweep->add_option("--densities", sw->densities, "Obstacle densities of the 4-agent configurations")
      ->capture_default_str();
  sweep->add_option("--k-dyna", sw->k_dyna, "Ours' dynamic horizons in the k-dyna sweep")->capture_default_str();
  sweep->add_option("--k-stat", sw->k_stat, "The static horizon of Ours, Dyna-Q and DMPS")->capture_default_str();
  sweep->add_option("--ranges", sw->ranges, "Sensing ranges of the sensing sweep (8 agents free; 4 at density 0.2)")
      ->capture_default_str();
  experiment::add_run_options(
      *sweep, *sw, "Threads over the instances (default: every local core); the rows do not depend on it",
      {.rule = "Shield rule of every instance: paper (default) or precedence",
       .parked = "shield.parked of every instance: static (default) or mobile",
       .actions = "episode.actions of every instance: paper (the moves; default) or with_stay (stay as a policy "
                  "action); the policies are trained under it"});
  sweep->add_option("--emit-jobs", sw->emit_jobs,
                    "Write one complete command per line to this file instead of running: each runs a part of the "
                    "sweep into DIR/part-K; then pshield experiment merge DIR -o OUT");
  sweep->add_option("--parts", sw->parts, "How many jobs --emit-jobs writes (default: 4 x the local cores)");
  sweep->add_option("--tasks", sw->tasks, "FROM:TO: run only these instances (what an emitted job runs)");
  add_common_options(*sweep, common);
  sweep->callback(
      [sw, &common, &action] { action = [sw, &common] { return experiment::run_sweep(*sw, common.quiet); }; });

  auto fl = std::make_shared<experiment::FleetOptions>();
  auto* fleet = sub->add_subcommand(
      "fleet",
      "The MAPF benchmark view of a MovingAI map: for each fleet size and method, success, makespan and the sum "
      "of the agents' steps beside the sum of their shortest paths; writes DIR/fleet.csv (one row per episode) and "
      "fleet.md");
  fleet->add_option("--map", fl->map, "MovingAI .map (searched like scen-gen's map)")->required();
  fleet->add_option("--scen", fl->scen,
                    "MovingAI .scen: each fleet is its first N agents (default: N random agents drawn with --seed, "
                    "as scen-gen draws them)");
  fleet->add_option("--agents", fl->agents, "Fleet sizes, comma-separated")->capture_default_str();
  fleet->add_option("--methods", fl->methods, "Methods: ours, mis, dynaq, dmps, greedy")->capture_default_str();
  fleet->add_option("--episodes", fl->episodes, "Episodes per fleet size and method (seeds seed, seed + 1, ..)")
      ->capture_default_str();
  fleet->add_option("--seed", fl->seed, "Seed of the random agents, the training and episode 0")->capture_default_str();
  fleet
      ->add_option("--draws", fl->draws,
                   "Draws of random agents per fleet size: draw d is the fleet --seed SEED + d gives (its agents, "
                   "training and episodes); the report sums over them")
      ->capture_default_str();
  fleet->add_option("--sensing-range", fl->sensing, "Every agent's sensing range")->capture_default_str();
  fleet->add_option("--max-steps", fl->max_steps, "The episodes' max_steps")->capture_default_str();
  fleet->add_option("--k-stat", fl->k_stat, "The static horizon of Ours, Dyna-Q and DMPS")->capture_default_str();
  fleet->add_option("--k-dyna", fl->k_dyna, "Ours' dynamic horizon")->capture_default_str();
  fleet->add_option("--pretrain", fl->pretrain, "How Q^tr is learned: auto, q-learning or exact (as pshield run)")
      ->capture_default_str();
  fleet->add_flag("--no-passage-first", fl->no_passage_first,
                  "Ours without its passage rank (an agent on a narrow way into open space goes first; only under "
                  "rule paper and protocol priority): the behaviour before 2026-12-25, for comparison");
  experiment::add_run_options(*fleet, *fl, experiment::kJobsHelp,
                              {.rule = "shield.rule: paper (default) or precedence",
                               .parked = "shield.parked: static (default) or mobile",
                               .actions = "episode.actions: paper (default) or with_stay"});
  add_common_options(*fleet, common);
  fleet->callback([fl, &common, &action] {
    action = [fl, &common] { return experiment::run_fleet(*fl, common.search_path(), common.quiet); };
  });

  auto merge_dir = std::make_shared<std::string>();
  auto merge_out = std::make_shared<std::string>();
  auto* merge = sub->add_subcommand("merge",
                                    "Join the parts the emitted jobs wrote under DIR into the files one sweep "
                                    "writes (sweep.csv, regret.csv, sweep.md) in OUT");
  merge->add_option("dir", *merge_dir, "The folder the jobs wrote their part-* folders in")->required();
  merge->add_option("-o,--out", *merge_out, "Output folder")->required();
  add_common_options(*merge, common);
  merge->callback([merge_dir, merge_out, &common, &action] {
    action = [merge_dir, merge_out, &common] { return experiment::run_merge(*merge_dir, *merge_out, common.quiet); };
  });

  auto regret_in = std::make_shared<std::string>();
  auto regret_out = std::make_shared<std::string>();
  auto* regret = sub->add_subcommand("regret",
                                     "The cumulative regret R of a sweep CSV (as sweep writes it to "
                                     "regret.csv)");
  regret->add_option("csv", *regret_in, "A sweep.csv")->required();
  regret->add_option("-o,--out", *regret_out, "Write the CSV here (default: stdout)");
  add_common_options(*regret, common);
  regret->callback([regret_in, regret_out, &common, &action] {
    action = [regret_in, regret_out, &common] { return experiment::run_regret(*regret_in, *regret_out, common.quiet); };
  });

  auto plot_dir = std::make_shared<std::string>();
  auto plot_script = std::make_shared<std::string>(PSHIELD_TOOLS_DIR "/plot_experiments.py");
  auto* plot = sub->add_subcommand("plot",
                                   "Draw DIR's figures (SVG and PNG) from its CSVs alone, with "
                                   "tools/plot_experiments.py (python3-matplotlib)");
  plot->add_option("dir", *plot_dir, "A folder that table1 or sweep wrote")->required();
  plot->add_option("--script", *plot_script, "The plotting script")->capture_default_str();
  add_common_options(*plot, common);
  plot->callback([plot_dir, plot_script, &common, &action] {
    action = [plot_dir, plot_script, &common] { return experiment::run_plot(*plot_dir, *plot_script, common.quiet); };
  });
}

}  // namespace pshield::cli
