// pshield experiment fleet: the usual MAPF benchmark view of a MovingAI map.
// For each fleet size, every method: the share of agents that reach their
// goals, the makespan, and the sum of the agents' steps beside the sum of
// their shortest paths (the lower bound no policy beats).

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>

#include "command.hpp"
#include "controllers.hpp"
#include "experiment.hpp"
#include "experiment_commands.hpp"
#include "format.hpp"
#include "policy.hpp"
#include "progress.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/motion.hpp"
#include "pshield/models/scenario_io.hpp"

namespace pshield::cli::experiment {

namespace {

const std::vector<std::string> kFleetMethods{"ours", "mis", "dynaq", "dmps", "greedy"};

const std::vector<std::string> kFleetHeader{
    "map",     "scen",         "agents",        "sensing",     "max_steps",
    "rule",    "parked",       "protocol",      "actions",     "method",
    "k_stat",  "k_dyna",       "episode",       "seed",        "sum_of_shortest_paths",
    "return",  "steps",        "finished",      "success",     "arrived",
    "sealed",  "sum_of_steps", "interventions", "activations", "collisions",
    "t_pre_s", "t_dep_s"};

// The sum over agents of the shortest start-goal path on the map, ignoring
// the other agents; nullopt when some goal is unreachable.
std::optional<std::uint64_t> sum_of_shortest_paths(const Scenario& s) {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < s.agents().size(); ++i) {
    const AgentSpec& a = s.agents()[i];
    const auto* goal = std::get_if<GoalTask>(&a.task);
    if (goal == nullptr) return std::nullopt;
    const auto d = bfs_distances(s.grid(), a.motion, a.start);
    if (d[goal->goal] < 0) return std::nullopt;
    sum += static_cast<std::uint64_t>(d[goal->goal]);
  }
  return sum;
}

struct Group {
  std::size_t episodes = 0;
  std::size_t finished = 0;
  std::size_t agents = 0;  // agents x episodes
  std::size_t arrived = 0;
  std::size_t sealed = 0;  // agents sealed off by parked ones (sealed_off)
  double sum_of_steps = 0;
  double shortest = 0;  // the episodes' sums of shortest paths, summed
  bool bounded = true;  // every episode has that sum (every goal reachable)
  double makespan = 0;
  std::uint64_t collisions = 0;
  std::uint64_t activations = 0;
  double t_dep = 0;
  bool timed = false;  // some row has a T_dep (not --no-timings)
};

std::string fleet_report(const Csv& csv, const std::string& file, const std::string& command) {
  const std::size_t c_agents = csv.column("agents", file);
  const std::size_t c_method = csv.column("method", file);
  const std::size_t c_sosp = csv.column("sum_of_shortest_paths", file);
  const std::size_t c_steps = csv.column("steps", file);
  const std::size_t c_arrived = csv.column("arrived", file);
  const std::size_t c_sealed = csv.column("sealed", file);
  const std::size_t c_sum = csv.column("sum_of_steps", file);
  const std::size_t c_coll = csv.column("collisions", file);
  const std::size_t c_act = csv.column("activations", file);
  const std::size_t c_dep = csv.column("t_dep_s", file);
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::pair<std::string, std::string>, Group> groups;
  for (const auto& row : csv.rows) {
    const auto key = std::make_pair(row[c_agents], row[c_method]);
    if (!groups.contains(key)) order.push_back(key);
    Group& g = groups[key];
    const auto n = static_cast<std::size_t>(parse_integer("agents", row[c_agents], 1, 1LL << 40));
    ++g.episodes;
    g.agents += n;
    g.arrived += static_cast<std::size_t>(parse_integer("arrived", row[c_arrived], 0, 1LL << 40));
    g.sealed += static_cast<std::size_t>(parse_integer("sealed", row[c_sealed], 0, 1LL << 40));
    g.sum_of_steps += parse_real("sum_of_steps", row[c_sum], 0, 1e18);
    if (row[c_steps] != "inf") {
      ++g.finished;
      g.makespan += parse_real("steps", row[c_steps], 0, 1e18);
    }
    g.collisions += static_cast<std::uint64_t>(parse_integer("collisions", row[c_coll], 0, 1LL << 62));
    g.activations += static_cast<std::uint64_t>(parse_integer("activations", row[c_act], 0, 1LL << 62));
    if (!row[c_dep].empty()) {
      g.t_dep += parse_real("t_dep_s", row[c_dep], 0, 1e18);
      g.timed = true;
    }
    // The lower bound of the episode's draw: empty when some goal is
    // unreachable.
    if (row[c_sosp].empty()) {
      g.bounded = false;
    } else {
      g.shortest += static_cast<double>(parse_integer("sum_of_shortest_paths", row[c_sosp], 0, 1LL << 62));
    }
  }
  std::string md =
      "# Fleet, measured\n\n`" + command +
      "`\n\nPer fleet size and method: the share of agents at their goals when the episode ended "
      "(95 % Wilson interval over agents and episodes), of the agents that did not arrive those sealed "
      "off (parked agents cut every way from where they stood to their goals: the order of arrival lost "
      "them, no policy could bring them home at the end), episodes in which every agent arrived, the "
      "mean makespan of those, the agents' steps summed (an agent that never arrives counts every "
      "step of the episode) against the sum of their shortest paths on the empty-of-agents map, both "
      "means per episode, and x shortest, the steps of all the episodes over all their shortest paths, "
      "collisions, protocol activations and the decision time per episode.\n\n"
      "| agents | method | success | lost (sealed off) | finished | makespan | sum of steps | x shortest | "
      "collisions | activations | T_dep |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
      "|\n";
  for (const auto& key : order) {
    const Group& g = groups[key];
    const double p = static_cast<double>(g.arrived) / static_cast<double>(g.agents);
    const Interval w = wilson(p, g.agents);
    const double mean_sum = g.sum_of_steps / static_cast<double>(g.episodes);
    // Over draws of agents, the ratio of the sums: steps over shortest paths.
    const bool bounded = g.bounded && g.shortest > 0;
    const double mean_lb = g.shortest / static_cast<double>(g.episodes);
    const std::string ratio = bounded ? fixed(g.sum_of_steps / g.shortest, 2) : std::string("-");
    md += "| " + key.first + " | " + key.second + " | " + fixed(p, 3) + " [" + fixed(w.low, 3) + ", " +
          fixed(w.high, 3) + "] | " + grouped(g.agents - g.arrived) + " (" + grouped(g.sealed) + ") | " +
          std::to_string(g.finished) + "/" + std::to_string(g.episodes) + " | " +
          (g.finished > 0 ? fixed(g.makespan / static_cast<double>(g.finished), 1) : std::string("inf")) + " | " +
          fixed(mean_sum, 0) + " (" + (g.bounded ? fixed(mean_lb, 0) : std::string("-")) + ") | " + ratio + " | " +
          grouped(g.collisions) + " | " + grouped(g.activations) + " | " +
          (g.timed ? seconds(g.t_dep / static_cast<double>(g.episodes)) : std::string("-")) + " |\n";
  }
  return md;
}

}  // namespace

int run_fleet(const FleetOptions& o, const MapSearchPath& search, bool quiet) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (o.map.empty()) throw Error(errc::experiment_args, {"--map", {}, 0, 0}, "give a MovingAI .map");
  std::vector<std::size_t> counts;
  for (const std::string& t : split_list("--agents", o.agents))
    counts.push_back(static_cast<std::size_t>(parse_integer("--agents", t, 1, 1000000)));
  const std::vector<std::string> methods = split_list("--methods", o.methods);
  for (const std::string& m : methods) check_member("--methods", m, kFleetMethods);
  const int episodes = static_cast<int>(parse_integer("--episodes", o.episodes, 1, 100000));
  const auto seed = static_cast<std::uint64_t>(parse_integer("--seed", o.seed, 0, 1LL << 62));
  const auto draws = static_cast<std::uint64_t>(parse_integer("--draws", o.draws, 1, 100000));
  if (draws > 1 && !o.scen.empty()) {
    throw Error(errc::experiment_args, {"--draws", {}, 0, 0},
                "draws are of random agents: give --scen or --draws, not both");
  }
  const int sensing = static_cast<int>(parse_integer("--sensing-range", o.sensing, 0, AgentSpec::kMaxSensingRange));
  const int max_steps = static_cast<int>(parse_integer("--max-steps", o.max_steps, 1, EpisodeSettings::kMaxSteps));
  const int k_stat = static_cast<int>(parse_integer("--k-stat", o.k_stat, 1, Horizons::kMax));
  const int k_dyna = static_cast<int>(parse_integer("--k-dyna", o.k_dyna, 0, Horizons::kMax));
  check_member("--pretrain", o.pretrain, {"auto", "q-learning", "exact"});
  check_run_options(o);
  const int jobs = run_jobs(o);
  make_folder("-o", o.out);

  FleetSpec spec;
  spec.map = search.resolve(o.map, ".", "<command line>", "--map");
  if (!o.scen.empty()) spec.scen = search.resolve(o.scen, ".", "<command line>", "--scen");
  spec.sensing_range = sensing;
  spec.max_steps = max_steps;
  const std::string map_name = spec.map.filename().string();

  Csv csv;
  csv.header = kFleetHeader;
  ProgressLine progress(quiet);
  using Rows = std::vector<std::vector<std::string>>;
  auto label_of = [](std::size_t count) { return "experiment fleet, " + grouped(count) + " agents"; };
  // One draw of `count` agents: the fleet --seed draw_seed gives, trained
  // and run on `threads` threads; progress only when `report` (one draw at
  // a time).
  auto run_draw = [&](std::size_t count, std::uint64_t draw_seed, int threads, bool report) {
    FleetSpec draw = spec;
    draw.seed = draw_seed;
    draw.count = count;
    const std::string scen_name =
        o.scen.empty() ? "random:" + std::to_string(draw_seed) : spec.scen.filename().string();
    const Scenario scenario = with_actions_override(
        with_rule_override(with_parked_override(fleet_scenario(draw), o.parked), o.rule), o.actions);
    const Shield shield(scenario);
    const std::optional<std::uint64_t> sosp = sum_of_shortest_paths(scenario);
    const std::string label = label_of(count);
    PolicyRequest request;
    request.pretrain = o.pretrain;
    request.seed = draw_seed;
    request.threads = threads;
    const TrainedPolicy policy = train_policy(scenario, request, [&](std::size_t done, std::size_t total, const char*) {
      if (report) progress.update(label + ": training", done, total, "agents");
    });
    // Every (method, episode) run is independent: its row goes to its slot.
    const std::size_t runs = methods.size() * static_cast<std::size_t>(episodes);
    Rows rows(runs);
    run_pool(
        runs, threads,
        [&](std::size_t k) {
          const std::string& method = methods[k / static_cast<std::size_t>(episodes)];
          const auto e = static_cast<std::uint64_t>(k % static_cast<std::size_t>(episodes));
          const int ks = method == "mis" ? 1 : k_stat;
          const auto controller =
              make_controller(method, shield, &policy,
                              {.k_stat = ks,
                               .k_dyna = k_dyna,
                               .protocol_kind = o.protocol == "paper" ? ProtocolKind::paper : ProtocolKind::priority,
                               .passage_first = !o.no_passage_first});
          const EpisodeResult r = run_episode(shield, *controller, {.seed = draw_seed + e}).result;
          const auto arrived = static_cast<std::size_t>(std::count(r.success.begin(), r.success.end(), true));
          rows[k] = {map_name,
                     scen_name,
                     std::to_string(count),
                     std::to_string(sensing),
                     std::to_string(max_steps),
                     std::string(to_string(scenario.shield().rule)),
                     std::string(to_string(scenario.shield().parked)),
                     method == "ours" ? o.protocol : "",
                     std::string(to_string(scenario.episode().actions)),
                     method,
                     method == "greedy" ? "" : std::to_string(ks),
                     method == "ours" ? std::to_string(k_dyna) : "",
                     std::to_string(e),
                     std::to_string(draw_seed + e),
                     sosp ? std::to_string(*sosp) : "",
                     value_text(r.total_return),
                     r.steps ? std::to_string(*r.steps) : "inf",
                     r.steps ? "1" : "0",
                     value_text(r.success_share()),
                     std::to_string(arrived),
                     std::to_string(r.sealed_count()),
                     std::to_string(r.agent_steps),
                     std::to_string(r.interventions),
                     std::to_string(r.protocol_activations),
                     std::to_string(r.collisions),
                     o.no_timings ? "" : time_text(policy.seconds()),
                     o.no_timings ? "" : time_text(r.decision_seconds)};
        },
        [&](std::size_t done) {
          if (report) progress.update(label, done, runs, "episodes");
        });
    return rows;
  };
  for (const std::size_t count : counts) {
    if (draws == 1) {
      for (auto& r : run_draw(count, seed, jobs, true)) csv.rows.push_back(std::move(r));
      continue;
    }
    // Several draws: one per thread (each trained and run on one thread),
    // their rows in the order of the draws.
    std::vector<Rows> per(draws);
    run_pool(
        draws, jobs, [&](std::size_t d) { per[d] = run_draw(count, seed + d, 1, false); },
        [&](std::size_t done) { progress.update(label_of(count), done, draws, "draws"); });
    for (Rows& rows : per) {
      for (auto& r : rows) csv.rows.push_back(std::move(r));
    }
  }
  progress.finish();

  std::string command = "pshield experiment fleet --map " + o.map + (o.scen.empty() ? "" : " --scen " + o.scen) +
                        " --agents " + o.agents + " --methods " + o.methods + " --episodes " + o.episodes + " --seed " +
                        o.seed + (draws > 1 ? " --draws " + o.draws : std::string()) + " --max-steps " + o.max_steps +
                        " --sensing-range " + o.sensing;
  if (!o.rule.empty()) command += " --rule " + o.rule;
  if (!o.parked.empty()) command += " --parked " + o.parked;
  if (!o.actions.empty()) command += " --actions " + o.actions;
  if (o.protocol != "priority") command += " --protocol " + o.protocol;
  if (o.no_passage_first) command += " --no-passage-first";
  const std::string file = o.out + "/fleet.csv";
  write_output(file, csv_text(csv));
  const std::string md = fleet_report(csv, file, escape_control(command));
  write_output(o.out + "/fleet.md", md);
  if (!quiet) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    std::cout << md << "\nwrote " << escape_control(o.out) << "/fleet.csv, fleet.md";
    if (!o.no_timings) std::cout << " (" << grouped(csv.rows.size()) << " episodes in " << seconds(wall) << ")";
    std::cout << '\n';
  }
  return kExitOk;
}

}  // namespace pshield::cli::experiment
