#include <unistd.h>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "explain.hpp"
#include "format.hpp"
#include "performance.hpp"
#include "progress.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/input_file.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/verify/certificate.hpp"

namespace pshield::cli {

namespace {
std::string line_for_file(const std::string& path) {
  return "  certificate  written to " + escape_control(path) + "; pshield explain " + escape_control(path) +
         " says this again\n";
}
}  // namespace

void register_certify(CLI::App& app, Common& common, Action& action) {
  struct Options {
    std::string scenario;
    std::string out;
    std::string method = "auto";
    std::string initial = "given";
    std::uint64_t max_states = std::uint64_t{1} << 32;
    unsigned threads = 1;
    int performance_episodes = 3;
    bool json = false;
    std::uint64_t performance_seed = 1;
    Overrides overrides;  // --parked, --rule
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand("certify",
                                 "Prove that the composed shields never leave the safe set, or find the shortest "
                                 "counterexample; write a pshield-certificate/1 (exit 0 certified, 1 violated, 2 bad "
                                 "input, 3 a limit hit or inconclusive, 4 internal error)");
  sub->add_option("scenario", opts->scenario, "Scenario file (.json)")->required();
  auto* out = sub->add_option("-o,--output", opts->out, "Certificate file (default: stdout)");
  sub->add_flag("--json", opts->json, "Print one JSON summary on stdout (needs -o; the certificate goes to the file)")
      ->needs(out);
  sub->add_option("--method", opts->method, "auto, exhaustive or compositional")
      ->check(CLI::IsMember({"auto", "exhaustive", "compositional"}))
      ->capture_default_str();
  sub->add_option("--initial", opts->initial, "W_0: the given start (given) or every safe joint state (all)")
      ->check(CLI::IsMember({"given", "all"}))
      ->capture_default_str();
  sub->add_option("--max-states", opts->max_states, "Budget on the joint index space of the exhaustive check")
      ->capture_default_str();
  add_threads_option(*sub, opts->threads, "Threads of the exhaustive check");
  sub->add_option("--performance-episodes", opts->performance_episodes,
                  "Seeded episodes of Ours (exact pretraining) added as performance evidence; 0 adds none")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  sub->add_option("--performance-seed", opts->performance_seed, "Seed of the first evidence episode")
      ->capture_default_str();
  add_override_options(*sub, opts->overrides, false);
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      const Scenario scenario = load_with_overrides(opts->scenario, common, opts->overrides);
      const Shield shield(scenario);
      CertifyOptions options;
      options.method = opts->method == "exhaustive"      ? CertifyOptions::Choice::exhaustive
                       : opts->method == "compositional" ? CertifyOptions::Choice::compositional
                                                         : CertifyOptions::Choice::automatic;
      options.exhaustive.initial = opts->initial == "all" ? Initial::all : Initial::given;
      options.exhaustive.max_states = opts->max_states;
      options.exhaustive.threads = opts->threads;
      ProgressLine progress(common.quiet || opts->json);
      options.exhaustive.progress = [&progress](const Progress& p) {
        // The share of the index space seen: the reachable states are at most
        // the index space, so the bar and the time left are upper bounds.
        progress.update("certify: level " + grouped(p.level) + ", frontier " + grouped(p.frontier) + ",", p.states,
                        p.index_space, "states");
      };
      const CertifyRun run = certify(shield, options);
      progress.finish();
      nlohmann::ordered_json cert = make_certificate(shield, options, run);
      if (opts->performance_episodes > 0) {
        progress.update("certify: " +
                        count(static_cast<std::uint64_t>(opts->performance_episodes), "evidence episode") + " of Ours");
        cert["performance"] =
            performance_evidence(shield, {.episodes = opts->performance_episodes, .seed = opts->performance_seed});
        progress.finish();
      }
      tidy_numbers(cert);
      const std::string text = cert.dump(2) + "\n";
      write_output(opts->out, text);
      if (opts->json) {
        nlohmann::ordered_json summary{{"scenario", scenario.name()},
                                       {"verdict", to_string(run.verdict)},
                                       {"method", to_string(run.method)},
                                       {"certificate", opts->out},
                                       {"seconds", run.seconds}};
        if (run.exhaustive) {
          summary["states"] = run.exhaustive->states;
          summary["transitions"] = run.exhaustive->transitions;
        }
        if (cert.contains("performance")) {
          summary["performance"] = {{"mean_return", cert["performance"]["mean_return"]},
                                    {"mean_success", cert["performance"]["mean_success"]},
                                    {"collisions", cert["performance"]["collisions"]}};
        }
        tidy_numbers(summary);
        std::cout << summary.dump(2) << '\n';
      } else if (!common.quiet) {
        // Beside a certificate on stdout, the description goes to stderr.
        ExplainOptions explain;
        for (const auto& a : scenario.agents()) explain.agent_names.push_back(a.name);
        (opts->out.empty() ? std::cerr : std::cout) << explain_certificate(nlohmann::json(cert), explain);
        if (!opts->out.empty()) std::cout << line_for_file(opts->out);
      }
      switch (run.verdict) {
        case Verdict::certified:
          return kExitOk;
        case Verdict::violated:
          return kExitViolated;
        case Verdict::inconclusive:
          return kExitLimit;  // never success: nothing was proved
      }
      return kExitInternal;
    };
  });
}

void register_check_cert(CLI::App& app, Common& common, Action& action) {
  struct Options {
    std::string cert;
    std::string scenario;
    bool json = false;
    Overrides overrides;  // --parked, --rule
  };
  auto opts = std::make_shared<Options>();
  auto* sub =
      app.add_subcommand("check-cert",
                         "Re-check a certificate against a scenario: digests, verdict, figures, and the "
                         "counterexample replayed (exit 0 right, 1 wrong or for another scenario, 2 bad input, 3 "
                         "right but inconclusive, or a limit hit re-checking, 4 internal error)");
  sub->add_option("certificate", opts->cert, "Certificate file")->required();
  sub->add_option("scenario", opts->scenario, "Scenario file (.json)")->required();
  sub->add_flag("--json", opts->json, "Print one JSON object: ok and the problems found");
  add_override_options(*sub, opts->overrides, false);
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      // With the same --parked and --rule as certify was given (the options
      // are in the scenario digest and in semantics.options).
      const Scenario scenario = load_with_overrides(opts->scenario, common, opts->overrides);
      const nlohmann::json cert = parse_json_text(read_input_file(opts->cert), opts->cert);
      CertificateCheck check = check_certificate(cert, scenario, opts->cert);
      if (!check.other_scenario && cert.is_object() && cert.contains("performance")) {
        // The evidence episodes, re-run with the certificate's settings on
        // the shield it names (the same semantics options).
        for (auto& p : check_performance(Shield(scenario), cert["performance"], opts->cert)) {
          check.problems.push_back(std::move(p));
          check.ok = false;
        }
      }
      for (const auto& p : check.problems) std::cerr << escape_control(opts->cert + ": " + p) << '\n';
      if (opts->json) {
        std::cout << nlohmann::ordered_json{{"certificate", opts->cert},
                                            {"scenario", opts->scenario},
                                            {"ok", check.ok},
                                            {"problems", check.problems}}
                         .dump(2)
                  << '\n';
      } else if (check.ok && !common.quiet)
        std::cout << escape_control("ok " + opts->cert + ": the certificate holds for " + opts->scenario) << '\n';
      if (!check.ok) return kExitViolated;
      // A right certificate that proves nothing is not a success either.
      if (cert["verdict"] == "inconclusive") {
        if (!common.quiet) {
          std::cerr << escape_control(opts->cert)
                    << ": the certificate is right, but its verdict is inconclusive: it "
                       "proves nothing\n";
        }
        return kExitLimit;
      }
      return kExitOk;
    };
  });
}

}  // namespace pshield::cli
