#pragma once
// The subcommands of `pshield experiment`, each one a function of its
// options. Numbers arrive as text and are checked here, so that every bad
// argument gets the error id pshield.experiment.E001.

#include <string>

#include "pshield/models/map_search.hpp"

namespace pshield::cli::experiment {

// The options table1, sweep and fleet share (experiment.cpp defines them,
// check_run_options checks them).
struct RunOptions {
  std::string out = "experiment";
  std::string jobs;                   // empty: every local core
  std::string rule;                   // empty: the scenario's shield.rule
  std::string parked;                 // empty: the scenario's shield.parked
  std::string actions;                // empty: the scenario's episode.actions
  std::string protocol = "priority";  // Ours' conflict protocol: priority or paper
  bool no_timings = false;
};

// Checks --rule, --parked, --protocol and --actions: pshield.experiment.E001
// names the first that is none of its values.
void check_run_options(const RunOptions& options);
// The threads of --jobs, 1..256 (E001 otherwise); every local core when it
// is empty.
[[nodiscard]] int run_jobs(const RunOptions& options);

struct Table1Options : RunOptions {
  std::string episodes = "20";
  std::string seed = "1";
  std::string scenarios;
  std::string examples;  // the folder of exp1..exp3
  bool no_optimal = false;
};
[[nodiscard]] int run_table1(const Table1Options& options, bool quiet);

struct SweepOptions : RunOptions {
  std::string vary;
  std::string inits = "45";
  std::string size = "10";
  std::string seed = "1";
  std::string methods = "ours,mis,dynaq,dmps";  // iql on request: its joint training costs about a second per instance
  std::string agents = "2,3,4,5,6,7,8";
  std::string densities = "0,0.05,0.1,0.15,0.2,0.25,0.3";
  std::string k_dyna = "1,2,3,4,5,6";
  std::string k_stat = "7";
  std::string ranges = "2,3,4,5,6";
  std::string tasks;      // FROM:TO, a part of the run (emitted jobs)
  std::string emit_jobs;  // write the parts' commands here instead of running
  std::string parts;      // how many parts --emit-jobs makes
};
[[nodiscard]] int run_sweep(const SweepOptions& options, bool quiet);

struct FleetOptions : RunOptions {
  std::string map;
  std::string scen;  // empty: random agents drawn with --seed (as scen-gen)
  std::string agents = "50,100,200";
  std::string methods = "ours,mis,dynaq,dmps";
  std::string episodes = "1";
  std::string seed = "1";
  std::string draws = "1";  // draws of random agents: seeds seed, seed + 1, ..
  std::string sensing = "2";
  std::string max_steps = "2000";
  std::string k_stat = "7";
  std::string k_dyna = "2";
  std::string pretrain = "auto";
  bool no_passage_first = false;  // Ours without OursSettings::passage_first (an ablation)
};
[[nodiscard]] int run_fleet(const FleetOptions& options, const MapSearchPath& search, bool quiet);

// Joins the parts that emitted jobs wrote under DIR into the files one run
// writes, in OUT.
[[nodiscard]] int run_merge(const std::string& dir, const std::string& out, bool quiet);

// The regret of a sweep CSV, to regret.csv in `out` (empty: stdout).
[[nodiscard]] int run_regret(const std::string& csv, const std::string& out, bool quiet);

// Draws the figures of DIR with tools/plot_experiments.py.
[[nodiscard]] int run_plot(const std::string& dir, const std::string& script, bool quiet);

}  // namespace pshield::cli::experiment
