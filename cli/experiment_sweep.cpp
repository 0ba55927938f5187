// pshield experiment sweep / merge / regret: the paper's scalability study
// (Section 7) on seeded random instances, its cumulative regret, and runs
// split into jobs.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "command.hpp"
#include "controllers.hpp"
#include "experiment.hpp"
#include "experiment_commands.hpp"
#include "format.hpp"
#include "policy.hpp"
#include "progress.hpp"
#include "pshield/models/error.hpp"
#include "pshield/runtime/instances.hpp"

namespace pshield::cli::experiment {

namespace {

const std::vector<std::string> kSweeps{"agents", "density", "k-dyna", "sensing"};
const std::vector<std::string> kMethodNames{"ours", "mis", "dynaq", "dmps", "iql"};
// The sensing sweep's configurations: crowded free space, and four agents
// among obstacles.
constexpr std::size_t kSensingFreeAgents = 8;
constexpr double kSensingDensity = 0.2;
// Ours' dynamic horizon where the sweep does not vary it: the random
// instances' (k_stat, k_dyna) = (7, 2), as the paper's exp2 and exp3.
constexpr int kDefaultKDyna = 2;

struct Variant {
  std::string method;
  int k_dyna = -1;  // ours only
};

struct Config {
  std::string sweep;
  std::string family;
  std::string config;  // the varied value, as text
  std::size_t agents = 4;
  double density = 0;
  int sensing = 2;
  std::vector<Variant> variants;
};

std::string density_text(double d) {
  return fixed_text(d, 2);
}

struct Plan {
  std::vector<Config> configs;
  int inits = 45;
  int size = 10;
  int k_stat = 7;
  std::uint64_t seed = 1;
  std::string arguments;  // the options that fix the results, canonical
  [[nodiscard]] std::size_t tasks() const { return configs.size() * static_cast<std::size_t>(inits); }
};

Plan make_plan(const SweepOptions& o) {
  Plan p;
  if (o.vary.empty()) {
    throw Error(errc::experiment_args, {"--vary", {}, 0, 0},
                "give the sweeps to run: agents, density, k-dyna, sensing");
  }
  std::vector<std::string> vary = split_list("--vary", o.vary);
  if (vary.size() == 1 && vary[0] == "all") vary = kSweeps;
  for (const auto& v : vary) check_member("--vary", v, kSweeps);
  p.inits = static_cast<int>(parse_integer("--inits", o.inits, 1, 100000));
  p.size = static_cast<int>(parse_integer("--size", o.size, 3, 64));
  p.k_stat = static_cast<int>(parse_integer("--k-stat", o.k_stat, 1, 64));
  p.seed = static_cast<std::uint64_t>(parse_integer("--seed", o.seed, 0, 1LL << 40));
  const auto cells = static_cast<long long>(p.size) * p.size;
  std::vector<std::size_t> agents;
  for (const auto& a : split_list("--agents", o.agents)) {
    agents.push_back(static_cast<std::size_t>(parse_integer("--agents", a, 1, std::min(64LL, cells / 2))));
  }
  std::vector<double> densities;
  for (const auto& d : split_list("--densities", o.densities))
    densities.push_back(parse_real("--densities", d, 0, 0.5));
  std::vector<int> ks;
  for (const auto& k : split_list("--k-dyna", o.k_dyna))
    ks.push_back(static_cast<int>(parse_integer("--k-dyna", k, 0, 64)));
  std::vector<int> ranges;
  for (const auto& r : split_list("--ranges", o.ranges)) {
    ranges.push_back(static_cast<int>(parse_integer("--ranges", r, 0, 64)));
  }
  std::vector<std::string> methods = split_list("--methods", o.methods);
  for (const auto& m : methods) check_member("--methods", m, kMethodNames);
  check_run_options(o);
  if (static_cast<long long>(kSensingFreeAgents) * 2 > cells &&
      std::find(vary.begin(), vary.end(), "sensing") != vary.end()) {
    throw Error(errc::experiment_args, {"--size", {}, 0, 0}, "the sensing sweep needs room for 8 agents");
  }
  std::vector<Variant> methods_variants;
  for (const auto& m : methods) methods_variants.push_back({m, m == "ours" ? kDefaultKDyna : -1});
  std::vector<Variant> k_variants;
  for (int k : ks) k_variants.push_back({"ours", k});
  for (const auto& v : vary) {
    if (v == "agents") {
      for (std::size_t n : agents) p.configs.push_back({v, "free", std::to_string(n), n, 0.0, 2, methods_variants});
    } else if (v == "density") {
      for (double d : densities) p.configs.push_back({v, "obstacles", density_text(d), 4, d, 2, methods_variants});
    } else if (v == "k-dyna") {
      for (std::size_t n : agents) p.configs.push_back({v, "free", std::to_string(n), n, 0.0, 2, k_variants});
      for (double d : densities) p.configs.push_back({v, "obstacles", density_text(d), 4, d, 2, k_variants});
    } else {
      for (int r : ranges) {
        p.configs.push_back({v, "free", std::to_string(r), kSensingFreeAgents, 0.0, r, methods_variants});
      }
      for (int r : ranges) {
        p.configs.push_back({v, "obstacles", std::to_string(r), 4, kSensingDensity, r, methods_variants});
      }
    }
  }
  std::string vary_text;
  for (const auto& v : vary) vary_text += (vary_text.empty() ? "" : ",") + v;
  p.arguments = "--vary " + vary_text + " --inits " + std::to_string(p.inits) + " --size " + std::to_string(p.size) +
                " --seed " + std::to_string(p.seed) + " --methods " + o.methods + " --agents " + o.agents +
                " --densities " + o.densities + " --k-dyna " + o.k_dyna + " --k-stat " + std::to_string(p.k_stat) +
                " --ranges " + o.ranges + (o.rule.empty() ? "" : " --rule " + o.rule) +
                (o.parked.empty() ? "" : " --parked " + o.parked) +
                (o.protocol == "priority" ? "" : " --protocol " + o.protocol) +
                (o.actions.empty() ? "" : " --actions " + o.actions) + (o.no_timings ? " --no-timings" : "");
  return p;
}

const std::vector<std::string> kHeader{
    "sweep",  "family", "config",   "instance", "instance_seed", "size",        "agents",     "density", "sensing",
    "rule",   "parked", "protocol", "actions",  "method",        "k_stat",      "k_dyna",     "seed",    "lower_bound",
    "return", "steps",  "finished", "success",  "interventions", "activations", "collisions", "t_pre_s", "t_dep_s"};

// One instance of one configuration, every variant on it.
std::vector<std::vector<std::string>> run_task(const Plan& p, const SweepOptions& o, std::size_t task) {
  const Config& c = p.configs[task / static_cast<std::size_t>(p.inits)];
  const auto i = static_cast<std::uint64_t>(task % static_cast<std::size_t>(p.inits));
  // The instances of bench/coordination.cpp: the same seeds give the same maps.
  const std::uint64_t seed = p.seed * 1000003 + i;
  RandomInstanceSpec spec;
  spec.size = p.size;
  spec.density = c.density;
  spec.agents = c.agents;
  spec.sensing_range = c.sensing;
  spec.horizons = {p.k_stat, kDefaultKDyna};
  std::optional<RandomInstance> inst = random_instance(spec, seed);
  if (!inst) {
    throw Error(errc::experiment_args, {"--densities", {}, 0, 0},
                "no solvable instance of " + std::to_string(c.agents) + " agents at density " +
                    density_text(c.density) + " in " + std::to_string(spec.max_attempts) + " draws");
  }
  const Scenario scenario =
      with_actions_override(with_rule_override(with_parked_override(inst->scenario, o.parked), o.rule), o.actions);
  const Shield shield(scenario);
  std::optional<TrainedPolicy> fleet;
  std::optional<TrainedPolicy> iql;
  std::vector<std::vector<std::string>> rows;
  for (const Variant& v : c.variants) {
    auto& slot = v.method == "iql" ? iql : fleet;
    if (!slot) {
      PolicyRequest request;
      request.method = v.method == "iql" ? "iql" : "ours";
      request.pretrain = "q-learning";
      request.seed = seed;
      slot = train_policy(scenario, request);
    }
    const int k_stat = v.method == "mis" ? 1 : p.k_stat;
    const auto controller =
        make_controller(v.method, shield, &*slot,
                        {.k_stat = p.k_stat,
                         .k_dyna = std::max(0, v.k_dyna),
                         .protocol_kind = o.protocol == "paper" ? ProtocolKind::paper : ProtocolKind::priority});
    const EpisodeResult r = run_episode(shield, *controller, {.seed = seed}).result;
    rows.push_back({c.sweep,
                    c.family,
                    c.config,
                    std::to_string(i),
                    std::to_string(seed),
                    std::to_string(p.size),
                    std::to_string(c.agents),
                    density_text(c.density),
                    std::to_string(c.sensing),
                    std::string(to_string(scenario.shield().rule)),
                    std::string(to_string(scenario.shield().parked)),
                    v.method == "ours" ? o.protocol : "",
                    std::string(to_string(scenario.episode().actions)),
                    v.method,
                    v.method == "iql" ? "" : std::to_string(k_stat),
                    v.k_dyna >= 0 ? std::to_string(v.k_dyna) : "",
                    std::to_string(seed),
                    std::to_string(inst->lower_bound),
                    value_text(r.total_return),
                    r.steps ? std::to_string(*r.steps) : "inf",
                    r.steps ? "1" : "0",
                    value_text(r.success_share()),
                    std::to_string(r.interventions),
                    std::to_string(r.protocol_activations),
                    std::to_string(r.collisions),
                    o.no_timings ? "" : time_text(slot->seconds()),
                    o.no_timings ? "" : time_text(r.decision_seconds)});
  }
  return rows;
}

// The report of a sweep, from its CSV alone: per sweep, configuration and
// variant the mean success with its Wilson interval over the instances,
// finished episodes and mean steps; then the regret.
std::string sweep_report(const Csv& csv, const std::vector<RegretRow>& regret, const std::string& file,
                         const std::string& command) {
  const std::size_t c_sweep = csv.column("sweep", file);
  const std::size_t c_family = csv.column("family", file);
  const std::size_t c_config = csv.column("config", file);
  const std::size_t c_method = csv.column("method", file);
  const std::size_t c_k = csv.column("k_dyna", file);
  const std::size_t c_success = csv.column("success", file);
  const std::size_t c_finished = csv.column("finished", file);
  const std::size_t c_steps = csv.column("steps", file);
  const std::size_t c_collisions = csv.column("collisions", file);
  struct Cell {
    double success = 0;
    std::size_t n = 0;
    std::size_t finished = 0;
    double steps = 0;
    std::uint64_t collisions = 0;
  };
  std::vector<std::string> row_keys;  // sweep|family|config, in order
  std::vector<std::string> variants;
  std::map<std::string, std::vector<std::string>> sweep_variants;
  std::map<std::pair<std::string, std::string>, Cell> cells;
  for (const auto& r : csv.rows) {
    const std::string key = r[c_sweep] + "|" + r[c_family] + "|" + r[c_config];
    if (std::find(row_keys.begin(), row_keys.end(), key) == row_keys.end()) row_keys.push_back(key);
    const std::string variant = r[c_method] + (r[c_k].empty() || r[c_method] != "ours" ? "" : " k" + r[c_k]);
    auto& sv = sweep_variants[r[c_sweep]];
    if (std::find(sv.begin(), sv.end(), variant) == sv.end()) sv.push_back(variant);
    Cell& cell = cells[{key, variant}];
    cell.success += std::stod(r[c_success]);
    ++cell.n;
    if (r[c_finished] == "1") {
      ++cell.finished;
      cell.steps += std::stod(r[c_steps]);
    }
    cell.collisions += std::stoull(r[c_collisions]);
  }
  std::string md = "# Sweeps, measured\n\n`" + command +
                   "`\n\nEach cell: mean success (the share of agents at their goals) over the instances, its 95 % "
                   "Wilson interval, episodes finished / instances, and mean steps of the finished episodes. "
                   "Every instance is solvable (each start reaches its goal on the static map).\n";
  std::string current;
  for (const auto& key : row_keys) {
    const std::string sweep = key.substr(0, key.find('|'));
    const auto& sv = sweep_variants[sweep];
    if (sweep != current) {
      current = sweep;
      md += "\n## " + sweep + "\n\n| family | " + (sweep == "k-dyna" ? std::string("config") : sweep) + " |";
      for (const auto& v : sv) md += " " + v + " |";
      md += "\n| --- | --- |";
      for (std::size_t k = 0; k < sv.size(); ++k) md += " --- |";
      md += "\n";
    }
    const std::string rest = key.substr(key.find('|') + 1);
    md += "| " + rest.substr(0, rest.find('|')) + " | " + rest.substr(rest.find('|') + 1) + " |";
    for (const auto& v : sv) {
      const auto it = cells.find({key, v});
      if (it == cells.end()) {
        md += " - |";
        continue;
      }
      const Cell& cell = it->second;
      const double s = cell.success / static_cast<double>(cell.n);
      const Interval w = wilson(s, cell.n);
      md += " " + fixed(s, 3) + " [" + fixed(w.low, 2) + ", " + fixed(w.high, 2) + "], " +
            std::to_string(cell.finished) + "/" + std::to_string(cell.n) + ", " +
            (cell.finished > 0 ? fixed(cell.steps / static_cast<double>(cell.finished)) : std::string("∞")) +
            (cell.collisions > 0 ? ", " + grouped(cell.collisions) + " collisions" : "") + " |";
    }
    md += "\n";
  }
  md +=
      "\n## Cumulative regret\n\nR(v) = sum over the configurations c of a family of (max over the variants of "
      "S(., c)) - S(v, c), S the mean success (the paper's R(k_dyna), Section 7). Lowest first per family; "
      "`best in` counts the configurations where the variant's S is the largest (ties count for each).\n\n"
      "| sweep | family | variant | regret | best in |\n| --- | --- | --- | --- | --- |\n";
  // Lowest regret first within each (sweep, family), the groups in their order.
  std::vector<std::pair<std::size_t, RegretRow>> sorted;
  std::vector<std::string> group_order;
  for (const auto& r : regret) {
    const std::string g = r.sweep + "|" + r.family;
    auto it = std::find(group_order.begin(), group_order.end(), g);
    if (it == group_order.end()) it = group_order.insert(group_order.end(), g);
    sorted.emplace_back(static_cast<std::size_t>(it - group_order.begin()), r);
  }
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return a.second.regret < b.second.regret - 1e-12;
  });
  for (const auto& [group, r] : sorted) {
    md += "| " + r.sweep + " | " + r.family + " | " + r.method + (r.k_dyna.empty() ? "" : " k_dyna " + r.k_dyna) +
          " | " + fixed(r.regret, 3) + " | " + std::to_string(r.best) + "/" + std::to_string(r.configurations) + " |\n";
  }
  return md;
}

void write_reports(const Csv& csv, const std::string& dir, const std::string& command, bool quiet) {
  const std::string file = dir + "/sweep.csv";
  write_output(file, csv_text(csv));
  const std::vector<RegretRow> regret = cumulative_regret(csv, file);
  write_output(dir + "/regret.csv", csv_text(regret_csv(regret)));
  const std::string md = sweep_report(csv, regret, file, command);
  write_output(dir + "/sweep.md", md);
  if (!quiet) std::cout << md << "\nwrote " << dir << "/sweep.csv, regret.csv, sweep.md\n";
}

std::string absolute(const std::string& path) {
  return std::filesystem::absolute(path).lexically_normal().string();
}

std::string self_executable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("pshield") : p.string();
}

}  // namespace

int run_sweep(const SweepOptions& o, bool quiet) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Plan plan = make_plan(o);
  const int jobs = run_jobs(o);
  const std::size_t total = plan.tasks();

  if (!o.emit_jobs.empty()) {
    // One command per part, each writing its rows under DIR/part-K.
    const auto parts =
        static_cast<std::size_t>(o.parts.empty() ? 4 * local_cores() : parse_integer("--parts", o.parts, 1, 100000));
    make_folder("-o", o.out);
    std::string text;
    const std::size_t n = std::min(parts, total);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t from = total * k / n;
      const std::size_t to = total * (k + 1) / n;
      char part[32];
      std::snprintf(part, sizeof part, "part-%05zu", k);
      text += "'" + self_executable() + "' experiment sweep " + plan.arguments + " --jobs 1 --quiet --tasks " +
              std::to_string(from) + ":" + std::to_string(to) + " -o '" + absolute(o.out) + "/" + part + "'\n";
    }
    write_output(o.emit_jobs, text);
    if (!quiet) {
      std::cout << "wrote " << n << " jobs (" << total << " tasks) to " << o.emit_jobs
                << "; then: pshield experiment merge " << o.out << " -o OUT\n";
    }
    return kExitOk;
  }

  std::size_t from = 0;
  std::size_t to = total;
  if (!o.tasks.empty()) {
    const auto colon = o.tasks.find(':');
    if (colon == std::string::npos) throw Error(errc::experiment_args, {"--tasks", {}, 0, 0}, "give FROM:TO");
    from =
        static_cast<std::size_t>(parse_integer("--tasks", o.tasks.substr(0, colon), 0, static_cast<long long>(total)));
    to = static_cast<std::size_t>(parse_integer("--tasks", o.tasks.substr(colon + 1), static_cast<long long>(from),
                                                static_cast<long long>(total)));
  }
  make_folder("-o", o.out);
  std::vector<std::vector<std::vector<std::string>>> slots(to - from);
  {
    ProgressLine progress(quiet);
    run_pool(
        to - from, jobs, [&](std::size_t k) { slots[k] = run_task(plan, o, from + k); },
        [&](std::size_t done) { progress.update("experiment sweep", done, to - from, "instances"); });
  }
  Csv csv;
  csv.header = kHeader;
  for (auto& s : slots) {
    for (auto& r : s) csv.rows.push_back(std::move(r));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const std::string command = "pshield experiment sweep " + plan.arguments;
  if (!o.tasks.empty()) {
    write_output(o.out + "/sweep.csv", csv_text(csv));
    const nlohmann::ordered_json part{{"format", "pshield-experiment-part/1"},
                                      {"arguments", plan.arguments},
                                      {"tasks", total},
                                      {"from", from},
                                      {"to", to}};
    write_output(o.out + "/part.json", part.dump(2) + "\n");
    return kExitOk;
  }
  write_reports(csv, o.out, command, quiet);
  if (!quiet && !o.no_timings) {
    std::cout << "(" << grouped(total) << " instances, " << grouped(csv.rows.size()) << " episodes on " << jobs
              << (jobs == 1 ? " thread" : " threads") << " in " << seconds(wall) << ")\n";
  }
  return kExitOk;
}

int run_merge(const std::string& dir, const std::string& out, bool quiet) {
  std::vector<std::filesystem::path> parts;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.is_directory() && e.path().filename().string().starts_with("part-")) parts.push_back(e.path());
  }
  if (ec) throw Error(errc::io_read, {dir, {}, 0, 0}, "cannot read the folder");
  if (parts.empty())
    throw Error(errc::experiment_csv, {dir, {}, 0, 0}, "no part-* folders (run the emitted jobs first)");
  struct Part {
    std::size_t from = 0;
    std::size_t to = 0;
    Csv csv;
  };
  std::vector<Part> read;
  std::string arguments;
  std::size_t total = 0;
  for (const auto& p : parts) {
    const std::string manifest = (p / "part.json").string();
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_text(manifest));
    } catch (const nlohmann::json::exception&) {
      throw Error(errc::experiment_csv, {manifest, {}, 0, 0}, "not a pshield-experiment-part/1");
    }
    if (!j.is_object() || j.value("format", "") != "pshield-experiment-part/1" || !j.contains("from") ||
        !j["from"].is_number_unsigned() || !j.contains("to") || !j["to"].is_number_unsigned() || !j.contains("tasks") ||
        !j["tasks"].is_number_unsigned() || !j.contains("arguments") || !j["arguments"].is_string()) {
      throw Error(errc::experiment_csv, {manifest, {}, 0, 0}, "not a pshield-experiment-part/1");
    }
    if (read.empty()) {
      arguments = j["arguments"].get<std::string>();
      total = j["tasks"].get<std::size_t>();
    } else if (j["arguments"].get<std::string>() != arguments || j["tasks"].get<std::size_t>() != total) {
      throw Error(errc::experiment_csv, {manifest, "/arguments", 0, 0}, "a part of another run");
    }
    read.push_back({j["from"].get<std::size_t>(), j["to"].get<std::size_t>(), read_csv((p / "sweep.csv").string())});
  }
  std::sort(read.begin(), read.end(), [](const Part& a, const Part& b) { return a.from < b.from; });
  std::size_t expect = 0;
  Csv csv;
  csv.header = kHeader;
  for (const Part& p : read) {
    if (p.from != expect) {
      throw Error(errc::experiment_csv, {dir, {}, 0, 0},
                  "the parts do not cover the tasks: " + std::to_string(expect) + ".." + std::to_string(p.from) +
                      " missing or twice");
    }
    if (p.csv.header != kHeader) throw Error(errc::experiment_csv, {dir, {}, 1, 0}, "a part with another header");
    expect = p.to;
    csv.rows.insert(csv.rows.end(), p.csv.rows.begin(), p.csv.rows.end());
  }
  if (expect != total) {
    throw Error(errc::experiment_csv, {dir, {}, 0, 0},
                "the parts end at task " + std::to_string(expect) + " of " + std::to_string(total));
  }
  make_folder("-o", out);
  write_reports(csv, out, "pshield experiment sweep " + arguments, quiet);
  return kExitOk;
}

int run_regret(const std::string& file, const std::string& out, bool quiet) {
  const Csv csv = read_csv(file);
  const std::string text = csv_text(regret_csv(cumulative_regret(csv, file)));
  if (out.empty()) {
    if (!quiet) std::cout << text;
  } else {
    write_output(out, text);
  }
  return kExitOk;
}

}  // namespace pshield::cli::experiment
