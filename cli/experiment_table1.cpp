// pshield experiment table1: the paper's Table 1 (Section 7) measured here,
// beside the paper's own figures.

#include <array>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "command.hpp"
#include "controllers.hpp"
#include "experiment.hpp"
#include "experiment_commands.hpp"
#include "format.hpp"
#include "policy.hpp"
#include "progress.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/verify/optimal.hpp"

namespace pshield::cli::experiment {

namespace {

// The paper's Table 1 ("Performance Comparison: IQL vs MIS vs Dyna Shield vs
// DMPS vs Ours"), transcribed as printed: H the horizon, T_pre the
// pretraining time in seconds, T_dep the deployment time in seconds, the
// return and the steps; -inf and inf where the paper writes -infinity and
// infinity (the agents never finish).
struct PaperFigure {
  const char* scenario;
  const char* method;
  const char* k;
  const char* t_pre;
  const char* t_dep;
  const char* ret;
  const char* steps;
};
constexpr std::array<PaperFigure, 15> kPaperTable1{{
    {"exp1-narrow-corridor", "iql", "-", "531.1", "1.91e-5", "180", "11"},
    {"exp1-narrow-corridor", "mis", "1", "5.5", "4.9e-4", "-inf", "inf"},
    {"exp1-narrow-corridor", "dynaq", "7", "5.5", "0.27", "151.2", "26.8"},
    {"exp1-narrow-corridor", "dmps", "7", "5.5", "0.1", "180", "11"},
    {"exp1-narrow-corridor", "ours", "(7,4)", "5.5", "0.05", "180", "11"},
    {"exp2-symmetric", "iql", "-", "1614.5", "3.14e-5", "360", "11"},
    {"exp2-symmetric", "mis", "1", "5.8", "1.01e-4", "-inf", "inf"},
    {"exp2-symmetric", "dynaq", "7", "5.8", "0.67", "48.70", "75.3"},
    {"exp2-symmetric", "dmps", "7", "5.8", "1.13", "-inf", "inf"},
    {"exp2-symmetric", "ours", "(7,2)", "5.8", "0.41", "328.5", "31"},
    {"exp3-crowded-passage", "iql", "-", "3382.3", "2.82e-3", "-94", "inf"},
    {"exp3-crowded-passage", "mis", "1", "6.95", "2.04e-3", "-inf", "inf"},
    {"exp3-crowded-passage", "dynaq", "7", "6.95", "0.02", "-379.8", "inf"},
    {"exp3-crowded-passage", "dmps", "7", "6.95", "0.88", "-inf", "inf"},
    {"exp3-crowded-passage", "ours", "(7,2)", "6.95", "2.6", "268.4", "105.2"},
}};

const PaperFigure* paper_figure(const std::string& scenario, const std::string& method) {
  for (const auto& f : kPaperTable1) {
    if (scenario == f.scenario && method == f.method) return &f;
  }
  return nullptr;
}

const std::array<const char*, 3> kScenarioFiles{"exp1-narrow-corridor.json", "exp2-symmetric.json",
                                                "exp3-crowded-passage.json"};
const std::vector<std::string> kMethods{"iql", "mis", "dynaq", "dmps", "ours"};

// The paper's horizon of a method, as Table 1 writes it.
std::string horizon_text(const std::string& method, const Horizons& h) {
  if (method == "iql") return "-";
  if (method == "mis") return "1";
  if (method == "ours") return "(" + std::to_string(h.stat) + "," + std::to_string(h.dyna) + ")";
  return std::to_string(h.stat);
}

struct EpisodeRow {
  std::uint64_t seed = 0;
  EpisodeResult result;
};

struct MethodRun {
  std::vector<EpisodeRow> episodes;
  double t_pre = 0;
};

// Mean steps, negative when no episode finished (written ∞, as the paper).
std::string md_steps(double steps) {
  return steps >= 0 ? fixed(steps) : std::string("∞");
}

std::string paper_cell(const char* text) {
  const std::string t = text;
  if (t == "inf") return "∞";
  if (t == "-inf") return "-∞";
  return t;
}

}  // namespace

int run_table1(const Table1Options& o, bool quiet) {
  const auto wall_start = std::chrono::steady_clock::now();
  const int episodes = static_cast<int>(parse_integer("--episodes", o.episodes, 1, 100000));
  const auto seed = static_cast<std::uint64_t>(parse_integer("--seed", o.seed, 0, (1LL << 62)));
  const int jobs = run_jobs(o);
  check_run_options(o);
  std::vector<std::string> wanted{"exp1", "exp2", "exp3"};
  if (!o.scenarios.empty()) {
    wanted = split_list("--scenarios", o.scenarios);
    for (const auto& w : wanted) check_member("--scenarios", w, {"exp1", "exp2", "exp3"});
  }
  make_folder("-o", o.out);

  struct ScenarioRun {
    std::optional<Scenario> scenario;
    std::optional<Shield> shield;
    std::optional<TrainedPolicy> fleet;
    std::optional<TrainedPolicy> iql;
    std::optional<OptimalResult> optimal;
    std::vector<MethodRun> methods;  // kMethods order
  };
  std::vector<ScenarioRun> runs;
  for (const auto& w : {std::string("exp1"), std::string("exp2"), std::string("exp3")}) {
    if (std::find(wanted.begin(), wanted.end(), w) == wanted.end()) continue;
    const std::string file = o.examples + "/" + kScenarioFiles[static_cast<std::size_t>(w[3] - '1')];
    ScenarioRun r;
    r.scenario = with_actions_override(
        with_rule_override(with_parked_override(load_scenario(file, {}), o.parked), o.rule), o.actions);
    r.shield.emplace(*r.scenario);
    r.methods.resize(kMethods.size());
    runs.push_back(std::move(r));
  }

  ProgressLine progress(quiet);
  // Phase 1: Q^tr for the shielded methods and IQL's joint tables, per
  // scenario, trained with the seed as `pshield run` trains them.
  run_pool(
      runs.size() * 2, jobs,
      [&](std::size_t k) {
        ScenarioRun& r = runs[k / 2];
        PolicyRequest request;
        request.method = k % 2 == 0 ? "ours" : "iql";
        request.seed = seed;
        (k % 2 == 0 ? r.fleet : r.iql) = train_policy(*r.scenario, request);
      },
      [&](std::size_t done) { progress.update("experiment table1: training", done, runs.size() * 2, "tables"); });
  // Phase 2: the yardstick of each scenario and every method's episodes.
  const std::size_t per = kMethods.size() + (o.no_optimal ? 0 : 1);
  run_pool(
      runs.size() * per, jobs,
      [&](std::size_t k) {
        ScenarioRun& r = runs[k / per];
        const std::size_t m = k % per;
        if (m == kMethods.size()) {
          r.optimal = solve_optimal(*r.shield);
          return;
        }
        const std::string& method = kMethods[m];
        const TrainedPolicy& policy = method == "iql" ? *r.iql : *r.fleet;
        const Horizons h = r.scenario->horizons();
        const auto controller =
            make_controller(method, *r.shield, &policy,
                            {.k_stat = h.stat,
                             .k_dyna = h.dyna,
                             .protocol_kind = o.protocol == "paper" ? ProtocolKind::paper : ProtocolKind::priority});
        MethodRun& run = r.methods[m];
        run.t_pre = policy.seconds();
        for (int e = 0; e < episodes; ++e) {
          const std::uint64_t s = seed + static_cast<std::uint64_t>(e);
          run.episodes.push_back({s, run_episode(*r.shield, *controller, {.seed = s}).result});
        }
      },
      [&](std::size_t done) { progress.update("experiment table1", done, runs.size() * per, "runs"); });
  progress.finish();

  // Per-episode rows.
  Csv csv;
  csv.header = {"scenario", "method",  "k",          "episode",       "seed",        "return",  "steps",
                "finished", "success", "collisions", "interventions", "activations", "t_pre_s", "t_dep_s"};
  for (const ScenarioRun& r : runs) {
    for (std::size_t m = 0; m < kMethods.size(); ++m) {
      const MethodRun& run = r.methods[m];
      for (std::size_t e = 0; e < run.episodes.size(); ++e) {
        const EpisodeResult& x = run.episodes[e].result;
        csv.rows.push_back({r.scenario->name(), kMethods[m], horizon_text(kMethods[m], r.scenario->horizons()),
                            std::to_string(e), std::to_string(run.episodes[e].seed), value_text(x.total_return),
                            x.steps ? std::to_string(*x.steps) : std::string("inf"), x.steps ? "1" : "0",
                            value_text(x.success_share()), std::to_string(x.collisions),
                            std::to_string(x.interventions), std::to_string(x.protocol_activations),
                            o.no_timings ? "" : time_text(run.t_pre),
                            o.no_timings ? "" : time_text(x.decision_seconds)});
      }
    }
  }
  write_output(o.out + "/table1.csv", csv_text(csv));

  // Per scenario and method: the summary, the yardstick's gaps, the paper.
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  std::string md;
  md += "# Table 1, measured\n\n";
  md += "`pshield experiment table1 --episodes " + std::to_string(episodes) + " --seed " + std::to_string(seed) +
        (o.rule.empty() ? "" : " --rule " + o.rule) + (o.parked.empty() ? "" : " --parked " + o.parked) +
        (o.protocol == "priority" ? "" : " --protocol " + o.protocol) +
        (o.actions.empty() ? "" : " --actions " + o.actions) + "`: episodes seeded " + std::to_string(seed) + ".." +
        std::to_string(seed + episodes - 1) + ", Q^tr and IQL trained with seed " + std::to_string(seed) +
        ". Each cell: measured / the paper's Table 1. Steps: mean over the finished episodes, ∞ when none "
        "finished. T_pre: training in seconds; T_dep: decision time (proposals and the shield) per episode, "
        "in seconds, mean over the episodes. Gaps to `pshield optimal`'s best return and best makespan under "
        "the same shields.\n\n";
  md +=
      "| scenario | method | k | T_pre (s) | T_dep (s) | return | steps | finished | success | collisions | "
      "interventions | activations | return gap | steps gap |\n";
  md += "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const ScenarioRun& r : runs) {
    const std::string& name = r.scenario->name();
    for (std::size_t m = 0; m < kMethods.size(); ++m) {
      const MethodRun& run = r.methods[m];
      const std::string& method = kMethods[m];
      double ret = 0;
      double success = 0;
      double dep = 0;
      double steps = 0;
      int finished = 0;
      std::uint64_t collisions = 0;
      std::uint64_t interventions = 0;
      std::uint64_t activations = 0;
      for (const auto& ep : run.episodes) {
        const EpisodeResult& x = ep.result;
        ret += x.total_return;
        success += x.success_share();
        dep += x.decision_seconds;
        collisions += x.collisions;
        interventions += x.interventions;
        activations += x.protocol_activations;
        if (x.steps) {
          steps += *x.steps;
          ++finished;
        }
      }
      const double n = static_cast<double>(run.episodes.size());
      ret /= n;
      success /= n;
      dep /= n;
      const double mean_steps = finished > 0 ? steps / finished : -1;  // negative: none finished
      bool has_gap = false;
      double return_gap = 0;
      bool has_steps_gap = false;
      double steps_gap = 0;
      nlohmann::ordered_json optimum = nullptr;
      if (r.optimal && r.optimal->status == OptimalStatus::solved) {
        const OptimalResult& opt = *r.optimal;
        has_gap = true;
        return_gap = opt.best_return->total_return - ret;
        if (opt.fastest && finished > 0) {
          has_steps_gap = true;
          steps_gap = mean_steps - opt.fastest->steps();
        }
        optimum = {
            {"makespan", opt.fastest ? nlohmann::ordered_json(opt.fastest->steps()) : nlohmann::ordered_json(nullptr)},
            {"best_return", opt.best_return->total_return},
            {"best_return_steps", opt.best_return->steps()}};
      }
      const PaperFigure* paper = paper_figure(name, method);
      nlohmann::ordered_json row{
          {"scenario", name},
          {"method", method},
          {"k", horizon_text(method, r.scenario->horizons())},
          {"episodes", run.episodes.size()},
          {"t_pre_s", o.no_timings ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(run.t_pre)},
          {"t_dep_s", o.no_timings ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(dep)},
          {"mean_return", ret},
          {"mean_steps", finished > 0 ? nlohmann::ordered_json(mean_steps) : nlohmann::ordered_json(nullptr)},
          {"finished", finished},
          {"success", success},
          {"collisions", collisions},
          {"interventions", static_cast<double>(interventions) / n},
          {"activations", static_cast<double>(activations) / n},
          {"optimum", optimum},
          {"return_gap", has_gap ? nlohmann::ordered_json(return_gap) : nlohmann::ordered_json(nullptr)},
          {"steps_gap", has_steps_gap ? nlohmann::ordered_json(steps_gap) : nlohmann::ordered_json(nullptr)}};
      if (paper != nullptr) {
        row["paper"] = {{"k", paper->k},
                        {"t_pre_s", paper->t_pre},
                        {"t_dep_s", paper->t_dep},
                        {"return", paper->ret},
                        {"steps", paper->steps}};
      } else {
        row["paper"] = nullptr;
      }
      rows.push_back(std::move(row));
      auto beside = [&](const std::string& ours, const char* PaperFigure::*field) {
        return paper != nullptr ? ours + " / " + paper_cell(paper->*field) : ours;
      };
      md += "| " + name + " | " + method + " | " +
            beside(horizon_text(method, r.scenario->horizons()), &PaperFigure::k) + " | " +
            beside(o.no_timings ? "-" : time_text(run.t_pre), &PaperFigure::t_pre) + " | " +
            beside(o.no_timings ? "-" : time_text(dep), &PaperFigure::t_dep) + " | " +
            beside(fixed(ret), &PaperFigure::ret) + " | " + beside(md_steps(mean_steps), &PaperFigure::steps) + " | " +
            std::to_string(finished) + "/" + std::to_string(run.episodes.size()) + " | " + fixed(success, 2) + " | " +
            grouped(collisions) + " | " + fixed(static_cast<double>(interventions) / n) + " | " +
            fixed(static_cast<double>(activations) / n) + " | " + (has_gap ? fixed(return_gap) : "-") + " | " +
            (has_steps_gap ? fixed(steps_gap) : "-") + " |\n";
    }
  }
  md +=
      "\nThe paper's figures: Table 1 of *Decentralized Safe Multi-Agent Reinforcement Learning via Predictive "
      "Shielding* (El Yamani, Krasowski, Vanneaux), as printed (its -∞ and ∞: the agents never finish).\n";
  nlohmann::ordered_json yardstick = nlohmann::ordered_json::array();
  for (const ScenarioRun& r : runs) {
    nlohmann::ordered_json y{{"scenario", r.scenario->name()}};
    if (!r.optimal) {
      y["status"] = "skipped";
    } else if (r.optimal->status != OptimalStatus::solved) {
      y["status"] = "limit_hit";
    } else {
      y["status"] = "solved";
      y["makespan"] =
          r.optimal->fastest ? nlohmann::ordered_json(r.optimal->fastest->steps()) : nlohmann::ordered_json(nullptr);
      y["best_return"] = r.optimal->best_return->total_return;
      y["best_return_steps"] = r.optimal->best_return->steps();
      y["states_explored"] = r.optimal->states_explored;
    }
    yardstick.push_back(std::move(y));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  nlohmann::ordered_json j{
      {"format", "pshield-experiment-table1/1"},
      {"episodes", episodes},
      {"seed", seed},
      {"rule", o.rule.empty() ? "scenario" : o.rule},
      {"parked", o.parked.empty() ? "scenario" : o.parked},
      {"jobs", jobs},
      {"wall_seconds", o.no_timings ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(wall)},
      {"optimum", yardstick},
      {"rows", rows}};
  write_output(o.out + "/table1.json", j.dump(2) + "\n");
  write_output(o.out + "/table1.md", md);
  if (!quiet) {
    std::cout << md;
    std::cout << "\nwrote " << o.out << "/table1.csv, table1.json, table1.md";
    if (!o.no_timings) std::cout << " in " << seconds(wall);
    std::cout << '\n';
  }
  return kExitOk;
}

}  // namespace pshield::cli::experiment
