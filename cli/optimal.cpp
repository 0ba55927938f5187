#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "controllers.hpp"
#include "format.hpp"
#include "progress.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/verify/optimal.hpp"

namespace pshield::cli {
namespace {

nlohmann::ordered_json plan_json(const JointPlan& p) {
  nlohmann::ordered_json actions = nlohmann::ordered_json::array();
  for (const auto& joint : p.actions) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (pshield::Action x : joint) a.push_back(to_string(x));
    actions.push_back(std::move(a));
  }
  return {{"steps", p.steps()}, {"return", p.total_return}, {"finished", p.finished}, {"actions", actions}};
}

// One method's episodes, summed as `pshield run` reports them.
struct MethodFigures {
  std::string method;
  int episodes = 0;
  int finished = 0;
  double mean_return = 0;
  double mean_success = 0;
  double mean_finished_steps = 0;  // over the finished episodes
};

}  // namespace

void register_optimal(CLI::App& app, Common& common, Action& action) {
  struct Options {
    std::string scenario;
    bool json = false;
    std::uint64_t max_states = OptimalOptions{}.max_states;
    std::vector<std::string> compare;
    int episodes = 20;
    std::uint64_t seed = 1;
    std::string pretrain = "auto";
    int threads = 1;
    Overrides overrides;
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "optimal",
      "The best any policy can do under the same shields: minimum makespan and maximum return over the joint "
      "shielded graph, optionally beside each method's episodes (exit 0 solved, 2 bad input, 3 --max-states hit)");
  sub->add_option("scenario", opts->scenario, "Scenario file (.json)")->required();
  sub->add_flag("--json", opts->json, "Print one JSON object (with the optimal plans) instead of a summary");
  sub->add_option("--max-states", opts->max_states, "Budget on search nodes (about 100 bytes each)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 32))
      ->capture_default_str();
  sub->add_option("--compare", opts->compare,
                  "Also run these methods (comma-separated: ours, mis, dynaq, dmps, iql, greedy, random), training "
                  "first as pshield run does, and report each one's gap to the optimum")
      ->delimiter(',')
      ->check(CLI::IsMember({"ours", "mis", "dynaq", "dmps", "iql", "greedy", "random"}));
  sub->add_option("--episodes", opts->episodes, "Episodes per compared method")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  sub->add_option("--seed", opts->seed, "Training seed and seed of episode 0 (episode k uses seed + k), as in run")
      ->capture_default_str();
  add_pretrain_option(*sub, opts->pretrain,
                      "How Q^tr is learned for the compared methods: auto, q-learning or exact, as in run");
  add_threads_option(*sub, opts->threads, "Threads for pretraining (the results do not depend on it)");
  add_override_options(*sub, opts->overrides, true);
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      const Scenario scenario = load_with_overrides(opts->scenario, common, opts->overrides);
      const Shield shield(scenario);
      const bool quiet = common.quiet || opts->json;
      OptimalResult opt;
      {
        ProgressLine progress(quiet);
        progress.update("optimal: searching the joint shielded graph");
        opt = solve_optimal(shield, {.max_states = opts->max_states});
      }
      const int max_steps = scenario.episode().max_steps;

      std::vector<MethodFigures> figures;
      if (opt.status == OptimalStatus::solved && !opts->compare.empty()) {
        std::optional<TrainedPolicy> fleet;
        std::optional<TrainedPolicy> iql;
        ProgressLine progress(quiet);
        for (const std::string& method : opts->compare) {
          const TrainedPolicy* policy = nullptr;
          if (method_is_learned(method)) {
            auto& slot = method == "iql" ? iql : fleet;
            if (!slot) {
              PolicyRequest request;
              request.method = method == "iql" ? "iql" : "ours";
              request.pretrain = opts->pretrain;
              request.seed = opts->seed;
              request.threads = opts->threads;
              slot = train_policy(scenario, request, [&](std::size_t done, std::size_t total, const char* unit) {
                progress.update("optimal: training", done, total, unit);
              });
            }
            policy = &*slot;
          }
          const auto controller = make_controller(
              method, shield, policy, {.k_stat = scenario.horizons().stat, .k_dyna = scenario.horizons().dyna});
          MethodFigures f;
          f.method = method;
          f.episodes = opts->episodes;
          double finished_steps = 0;
          for (int e = 0; e < opts->episodes; ++e) {
            progress.update("optimal: " + method, static_cast<std::uint64_t>(e),
                            static_cast<std::uint64_t>(opts->episodes), "episodes");
            const EpisodeResult r =
                run_episode(shield, *controller, {.seed = opts->seed + static_cast<std::uint64_t>(e)}).result;
            f.mean_return += r.total_return;
            f.mean_success += r.success_share();
            if (r.steps) {
              ++f.finished;
              finished_steps += *r.steps;
            }
          }
          f.mean_return /= opts->episodes;
          f.mean_success /= opts->episodes;
          f.mean_finished_steps = f.finished > 0 ? finished_steps / f.finished : 0;
          figures.push_back(f);
        }
      }

      const bool solved = opt.status == OptimalStatus::solved;
      if (opts->json) {
        nlohmann::ordered_json j{{"scenario", scenario.name()},
                                 {"status", solved ? "solved" : "limit_hit"},
                                 {"agents", scenario.agents().size()},
                                 {"max_steps", max_steps}};
        j["makespan"] = opt.fastest ? nlohmann::ordered_json(opt.fastest->steps()) : nlohmann::ordered_json(nullptr);
        if (opt.best_return) {
          j["best_return"] = opt.best_return->total_return;
          j["best_return_steps"] = opt.best_return->steps();
          j["best_return_finished"] = opt.best_return->finished;
        } else {
          j["best_return"] = nullptr;
          j["best_return_steps"] = nullptr;
          j["best_return_finished"] = nullptr;
        }
        j["states_explored"] = opt.states_explored;
        j["seconds"] = opt.seconds;
        if (!solved) j["limit"] = opt.limit_reason;
        nlohmann::ordered_json plans = nlohmann::ordered_json::object();
        if (opt.fastest) plans["fastest"] = plan_json(*opt.fastest);
        if (opt.best_return) plans["best_return"] = plan_json(*opt.best_return);
        j["plans"] = plans;
        if (!figures.empty()) {
          nlohmann::ordered_json cmp = nlohmann::ordered_json::array();
          for (const auto& f : figures) {
            nlohmann::ordered_json m{{"method", f.method},
                                     {"episodes", f.episodes},
                                     {"finished", f.finished},
                                     {"mean_return", f.mean_return},
                                     {"mean_success", f.mean_success}};
            m["mean_steps"] =
                f.finished > 0 ? nlohmann::ordered_json(f.mean_finished_steps) : nlohmann::ordered_json(nullptr);
            m["return_gap"] = opt.best_return->total_return - f.mean_return;
            m["steps_gap"] = f.finished > 0 && opt.fastest
                                 ? nlohmann::ordered_json(f.mean_finished_steps - opt.fastest->steps())
                                 : nlohmann::ordered_json(nullptr);
            cmp.push_back(std::move(m));
          }
          j["compare"] = cmp;
        }
        tidy_numbers(j);
        std::cout << j.dump(2) << '\n';
      } else if (!common.quiet) {
        std::ostringstream out;
        out << escape_control(scenario.name()) << ": the optimum under the shield ("
            << count(scenario.agents().size(), "agent") << ", max_steps "
            << grouped(static_cast<std::uint64_t>(max_steps)) << ")\n";
        if (solved) {
          if (opt.fastest) {
            out << "  best makespan    " << count(static_cast<std::uint64_t>(opt.fastest->steps()), "step")
                << (opt.fastest->steps() > max_steps ? " (beyond max_steps: no episode finishes)" : "") << '\n';
          } else {
            out << "  best makespan    none: no joint plan finishes every task under the shield\n";
          }
          const JointPlan& b = *opt.best_return;
          out << "  best return      " << fixed(b.total_return) << " in "
              << count(static_cast<std::uint64_t>(b.steps()), "step")
              << (b.finished ? "" : " (the episode ends at max_steps unfinished)") << '\n';
        }
        out << "  states explored  " << grouped(opt.states_explored) << '\n';
        out << "  time             " << seconds(opt.seconds) << '\n';
        if (!figures.empty()) {
          char line[160];
          std::snprintf(line, sizeof line, "  %-9s %9s %8s %10s %11s %10s %11s\n", "method", "finished", "success",
                        "mean steps", "mean return", "steps gap", "return gap");
          out << '\n' << line;
          const std::string best_steps = opt.fastest ? fixed(opt.fastest->steps()) : "-";
          const JointState& last = opt.best_return->states.back();
          double done = 0;
          for (std::size_t i = 0; i < scenario.agents().size(); ++i) done += agent_done(scenario, last, i) ? 1 : 0;
          const std::string best_success = fixed(done / static_cast<double>(scenario.agents().size()), 2);
          std::snprintf(line, sizeof line, "  %-9s %9s %8s %10s %11s %10s %11s\n", "optimum", "", best_success.c_str(),
                        best_steps.c_str(), fixed(opt.best_return->total_return).c_str(), "", "");
          out << line;
          for (const auto& f : figures) {
            const std::string fin = std::to_string(f.finished) + "/" + std::to_string(f.episodes);
            const std::string steps = f.finished > 0 ? fixed(f.mean_finished_steps) : "-";
            const std::string steps_gap =
                f.finished > 0 && opt.fastest ? fixed(f.mean_finished_steps - opt.fastest->steps()) : "-";
            std::snprintf(line, sizeof line, "  %-9s %9s %8s %10s %11s %10s %11s\n", f.method.c_str(), fin.c_str(),
                          fixed(f.mean_success, 2).c_str(), steps.c_str(), fixed(f.mean_return).c_str(),
                          steps_gap.c_str(), fixed(opt.best_return->total_return - f.mean_return).c_str());
            out << line;
          }
          out << "  (mean steps over the finished episodes; steps gap to the best makespan, return gap to the best "
                 "return)\n";
        }
        std::cout << out.str();
      }
      if (!solved) {
        std::cerr << Error(errc::verify_budget, {opts->scenario, {}, 0, 0}, opt.limit_reason).what() << '\n';
        return kExitLimit;
      }
      return kExitOk;
    };
  });
}

}  // namespace pshield::cli
