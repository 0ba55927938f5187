#include "explain.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>

#include "command.hpp"
#include "format.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/input_file.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/verify/certificate.hpp"

namespace pshield::cli {

using nlohmann::json;

namespace {

std::string str(const json& j, const char* key) {
  return escape_control(j.at(key).get<std::string>());
}

std::string clause_meaning(const std::string& clause) {
  if (clause == "no_blocked_cell") return "no agent ever attempts a move into a wall or off the map";
  if (clause == "no_hazard") return "no agent ever attempts a move onto a coin it may not collect";
  if (clause == "no_vertex_conflict") return "no two agents ever attempt to enter one cell";
  if (clause == "no_swap") return "no two agents ever swap cells through each other";
  return "a clause this version does not describe";
}

std::string clause_of(const std::string& kind) {
  return "no_" + kind;
}

std::string cell_text(const json& c) {
  return "[" + std::to_string(c[0].get<std::int64_t>()) + ", " + std::to_string(c[1].get<std::int64_t>()) + "]";
}

// Agent names for a counterexample: the caller's, else the certificate's own
// lists (compositional kinds), else "agent 0", "agent 1", ...
std::vector<std::string> agent_names(const json& cert, const ExplainOptions& options, std::size_t n) {
  std::vector<std::string> names(n);
  if (options.agent_names.size() == n) {
    for (std::size_t i = 0; i < n; ++i) names[i] = escape_control(options.agent_names[i]);
    return names;
  }
  // The compositional kinds list agents in kind order, not scenario order;
  // with one kind, it is the scenario order.
  if (cert.contains("compositional") && cert["compositional"]["kinds"].size() == 1) {
    const json& list = cert["compositional"]["kinds"][0]["agents"];
    if (list.size() == n) {
      for (std::size_t i = 0; i < n; ++i) names[i] = escape_control(list[i].get<std::string>());
      return names;
    }
  }
  for (std::size_t i = 0; i < n; ++i) names[i] = "agent " + std::to_string(i);
  return names;
}

std::string line(const std::string& label, const std::string& text) {
  constexpr std::size_t kLabel = 14;
  return "  " + label + std::string(label.size() < kLabel ? kLabel - label.size() : 1, ' ') + text + "\n";
}

}  // namespace

std::string explain_certificate(const json& c, const ExplainOptions& options) {
  const json& sc = c["scenario"];
  const json& opt = c["semantics"]["options"];
  const json& st = c["stats"];
  const std::string verdict = c["verdict"];
  const std::string method = c["method"];
  const std::string requested = c.value("method_requested", method);
  const std::size_t n = sc["agents"].get<std::size_t>();
  const std::uint64_t coins = sc["coins"].get<std::uint64_t>();
  std::string out;

  // The verdict, first and in words.
  const std::string name = "\"" + str(sc, "name") + "\"";
  if (verdict == "certified") {
    out += "CERTIFIED: in scenario " + name + " the shields never let an agent collide, whatever the agents propose\n";
  } else if (verdict == "violated") {
    out +=
        "VIOLATED: in scenario " + name + " the shields let the agents break the property (a counterexample below)\n";
  } else {
    out += "INCONCLUSIVE: nothing was proved for scenario " + name + "\n";
  }

  out += line("scenario", str(sc, "name") + ": " + count(n, "agent") + ", " + count(coins, "coin") + "; sha256 " +
                              str(sc, "sha256").substr(0, 16) + "..., map sha256 " +
                              str(sc, "map_sha256").substr(0, 16) + "...");
  out += line("tool", str(c["tool"], "name") + " " + str(c["tool"], "version") + ", semantics " +
                          str(c["semantics"], "id") + " (docs/semantics.md)");

  // What the property says.
  out += line("property", escape_control(c["property"]["statement"].get<std::string>()));
  for (const auto& clause : c["property"]["clauses"]) {
    const std::string k = clause.get<std::string>();
    out += line("", escape_control(k) + ": " + clause_meaning(k));
  }
  out += line("from", c["initial"] == "all"
                          ? "every safe joint state with all coins present and no agent on a coin (initial all)"
                          : "the scenario's start positions (initial given)");

  // The assumptions the proof rests on.
  std::string motion;
  if (c.contains("compositional")) {
    for (const auto& k : c["compositional"]["kinds"]) {
      if (!motion.empty()) motion += "; ";
      const std::size_t m = k["agents"].size();
      motion += count(m, "agent") + ", " + escape_control(k["motion"].get<std::string>()) + ", sensing range " +
                std::to_string(k["sensing_range"].get<std::uint64_t>());
      if (m <= 6) {
        std::string names;
        for (const auto& a : k["agents"]) names += (names.empty() ? "" : ", ") + escape_control(a.get<std::string>());
        motion += " (" + names + ")";
      }
    }
  } else {
    motion = "each agent's declared motion model and sensing range, as in the scenario (its digest pins them)";
  }
  out += "  assumptions\n";
  out += line("  agents", motion);
  out +=
      line("  neighbours", opt["assumed_neighbour_model"] == "declared"
                               ? std::string("each shield predicts a neighbour with the neighbour's own motion model")
                               : "each shield predicts every neighbour as " +
                                     escape_control(opt["assumed_neighbour_model"].get<std::string>()));
  out += line("  shield rule", opt["rule"] == "paper"
                                   ? "paper: a neighbour at work forbids its whole one-step reach"
                                   : "precedence: a neighbour forbids its cell, and a cell both could enter when its "
                                     "move there has the higher direction rank");
  if (opt["on_done"] == "vanish") {
    out += line("  finished", "an agent that is done leaves the grid (on_done vanish)");
  } else {
    out += line("  finished", opt["parked"] == "static"
                                  ? "an agent that is done stays (on_done stay) and forbids only its cell (parked "
                                    "static)"
                                  : "an agent that is done stays (on_done stay) and is treated as mobile (parked "
                                    "mobile)");
  }
  out += line("  corners", opt["diagonal_corner_cutting"].get<bool>() ? "diagonal moves may cut corners"
                                                                      : "no diagonal move cuts a blocked corner");
  out += line("  actions",
              "every proposal of every agent at every step, stay included, so the result holds for "
              "any policy and either action set (paper or with_stay)");

  // The method, and why.
  std::string why;
  if (requested == "auto") {
    why = method == "compositional"
              ? "auto tries the compositional check first, and its premises held: no joint search was needed"
              : "auto tried the compositional check first; it was inconclusive" +
                    (c.contains("fallback_reason") ? " (" + str(c, "fallback_reason") + ")" : std::string()) +
                    ", so the joint state space was searched";
  } else {
    why = "asked for (--method " + requested + ")";
  }
  out += line("method", method + ": " + why);
  if (method == "exhaustive") {
    const auto& levels = st["level_sizes"];
    out += line("evidence", "explicit-state breadth-first search of the joint shielded system: " +
                                count(st["states"].get<std::uint64_t>(), "state") + " and " +
                                count(st["transitions"].get<std::uint64_t>(), "transition") + " (joint actions the " +
                                "monitors allow, summed over the states)");
    std::string depth = "depth " + grouped(st["depth"].get<std::uint64_t>()) +
                        (verdict == "violated" ? " (the violating level)" : " (the fixpoint W_t = W_t+1)") +
                        ", index space " + grouped(st["index_space"].get<std::uint64_t>()) + ", budget --max-states " +
                        grouped(st["max_states"].get<std::uint64_t>()) + ", " +
                        count(st["threads"].get<std::uint64_t>(), "thread");
    out += line("", depth);
    if (!levels.empty() && levels.size() <= 12) {
      std::string ls;
      for (const auto& l : levels) ls += (ls.empty() ? "" : ", ") + grouped(l.get<std::uint64_t>());
      out += line("", "|W_t| for t = 0.." + std::to_string(levels.size() - 1) + ": " + ls);
    }
  }
  if (c.contains("compositional")) {
    const json& comp = c["compositional"];
    std::uint64_t pair_conf = 0, parked = 0, single_conf = 0;
    std::size_t pair_fail = 0, single_fail = 0;
    for (const auto& p : comp["pairs"]) {
      pair_conf += p["configurations"].get<std::uint64_t>();
      if (p.contains("parked_configurations") && p["parked_configurations"].is_number_unsigned()) {
        parked += p["parked_configurations"].get<std::uint64_t>();
      }
      pair_fail += p["result"] == "fails" ? 1 : 0;
    }
    for (const auto& s : comp["singles"]) {
      single_conf += s["configurations"].get<std::uint64_t>();
      single_fail += s["result"] == "fails" ? 1 : 0;
    }
    std::string text = std::string(method == "compositional" ? "" : "first, ") +
                       "the compositional check (proofs/THEOREM.md): " + count(comp["pairs"].size(), "pair") +
                       " of agent kinds over " + count(pair_conf, "configuration") + " (" + grouped(parked) +
                       " with one agent parked), " + count(comp["singles"].size(), "single agent") + " over " +
                       count(single_conf, "configuration");
    text += pair_fail + single_fail == 0 ? "; every one holds"
                                         : "; " + grouped(pair_fail + single_fail) + " failed" +
                                               (comp.contains("reason") ? ": " + str(comp, "reason") : std::string());
    out += line(method == "compositional" ? "evidence" : "", text);
  }
  out += line("cost", duration(st["seconds"].get<double>()) + ", peak memory " +
                          bytes(st["peak_memory_bytes"].get<std::uint64_t>()));

  // The counterexample, step by step, like spin -t.
  if (verdict == "violated") {
    const json& cex = c["counterexample"];
    const json& steps = cex["steps"];
    const json& v = cex["violation"];
    const auto names = agent_names(c, options, n);
    const std::size_t bad = v["step"].get<std::size_t>();
    out += "  counterexample: " + count(steps.size() - 1, "step") + " from the start to the violation\n";
    const std::size_t shown = std::min(steps.size(), options.max_steps_shown);
    for (std::size_t t = 0; t < shown; ++t) {
      const json& s = steps[t];
      std::string pos;
      for (std::size_t i = 0; i < n; ++i) {
        pos += (i > 0 ? ", " : "") + names[i] + " " + cell_text(s["positions"][i]);
        if (s.contains("on_grid") && s["on_grid"].is_array() && i < s["on_grid"].size() &&
            s["on_grid"][i].is_boolean() && !s["on_grid"][i].get<bool>()) {
          pos += " (off the grid)";
        }
      }
      out += "    step " + std::to_string(t) + ": " + pos + "\n";
      if (t + 1 < steps.size()) {
        std::string moves;
        for (std::size_t i = 0; i < n; ++i) {
          const std::string p = escape_control(s["proposals"][i].get<std::string>());
          const std::string a = escape_control(s["actions"][i].get<std::string>());
          moves += (i > 0 ? "; " : "") + names[i] + " proposes " + p + (p == a ? "" : ", the shield makes it " + a);
        }
        out += "      " + moves + "\n";
      }
      if (t == bad) {
        out += "      -> breaks " + clause_of(v["kind"].get<std::string>()) + " at " + cell_text(v["cell"]) + ": " +
               escape_control(v["message"].get<std::string>()) + "\n";
      }
    }
    if (shown < steps.size()) out += "    (" + count(steps.size() - shown, "more step") + " in the certificate)\n";
  }
  if (verdict == "inconclusive") {
    out += line("to decide",
                "raise --max-states so that the joint space (index space) fits, if the memory allows "
                "(about 1.25 bytes per joint state), or give the agents larger sensing ranges");
  }

  if (c.contains("performance")) {
    const json& p = c["performance"];
    const json& eps = p["episodes"];
    std::size_t finished = 0;
    for (const auto& e : eps) finished += e["steps"].is_null() ? 0 : 1;
    out += line("performance",
                count(eps.size(), "seeded episode") + " of " + escape_control(p["method"].get<std::string>()) + " (" +
                    escape_control(p["pretrain"].get<std::string>()) + " pretraining, k_stat " +
                    std::to_string(p["k_stat"].get<std::uint64_t>()) + ", k_dyna " +
                    std::to_string(p["k_dyna"].get<std::uint64_t>()) + ", first seed " +
                    std::to_string(p["seed"].get<std::uint64_t>()) + "): " + grouped(finished) + " of " +
                    grouped(eps.size()) + " finished, mean return " + number(p["mean_return"].get<double>(), 4) + ", " +
                    percent(p["mean_success"].get<double>()) + " of the agents arrived, " +
                    count(p["collisions"].get<std::uint64_t>(), "collision"));
  }
  out += line("re-check", "pshield check-cert CERTIFICATE SCENARIO re-derives the verdict and every figure");
  return out;
}

void register_explain(CLI::App& app, Common& common, Action& action) {
  struct Options {
    std::string cert;
    bool json = false;
  };
  auto opts = std::make_shared<Options>();
  auto* sub = app.add_subcommand(
      "explain",
      "Say in plain words what a certificate proves, under which assumptions, by which method and with which "
      "evidence, and replay its counterexample step by step (exit 0 certified, 1 violated, 2 bad input, 3 "
      "inconclusive); check-cert re-checks the claims against the scenario");
  sub->add_option("certificate", opts->cert, "Certificate file (pshield-certificate/1)")->required();
  sub->add_flag("--json", opts->json,
                "Print one JSON object: the verdict, scenario, property, initial set, method, assumptions and figures");
  add_common_options(*sub, common);
  sub->callback([opts, &common, &action] {
    action = [opts, &common]() -> int {
      const json cert = parse_json_text(read_input_file(opts->cert), opts->cert);
      check_certificate_shape(cert, opts->cert);
      if (opts->json) {
        nlohmann::ordered_json out{
            {"certificate", opts->cert},
            {"verdict", cert["verdict"]},
            {"scenario", cert["scenario"]["name"]},
            {"property", cert["property"]["clauses"]},
            {"initial", cert["initial"]},
            {"method", cert["method"]},
            {"method_requested", cert.value("method_requested", cert["method"].get<std::string>())},
            {"assumptions", cert["semantics"]["options"]},
            {"stats", cert["stats"]}};
        if (cert.contains("counterexample")) out["violation"] = cert["counterexample"]["violation"];
        std::cout << out.dump(2) << '\n';
      } else if (!common.quiet) {
        std::cout << explain_certificate(cert);
      }
      const std::string verdict = cert["verdict"];
      return verdict == "certified" ? kExitOk : verdict == "violated" ? kExitViolated : kExitLimit;
    };
  });
}

}  // namespace pshield::cli
