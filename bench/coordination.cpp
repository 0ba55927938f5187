// pshield_coordination: do shielded agents reach their goals? The
// coordination issue's table, measured in one run: the paper's three
// scenarios, a head-on meeting in a two-lane corridor at three sensing
// ranges, and seeded random 10 x 10 instances (free space with 2 to 8
// agents; 4 agents at obstacle densities 0.1 to 0.3), for Ours and the
// baselines. Every figure is computed here from seeded episodes; the same
// arguments print the same table.
//
// Usage: pshield_coordination [--cases paper,headon,random] [--methods ours,mis,dynaq,dmps]
//                             [--episodes 20] [--inits 45] [--ranges 2] [--seed 1] [--protocol priority|paper]
//                             [--r-shield paper|collision] [--rule paper|precedence]
//                             [--actions paper|with_stay] [--drift] [--wait-ties] [--held-by-any] [--patience N]
//                             [--stale N] [--forget-parked] [--held-after N] [--intent] [--intent-share X]
//                             [--explore X] [--exact-pretrain] [--with-obstacles] [--exact] [--reversal-always]
//                             [--no-keep-right] [--no-deadlock-check] [--walls-after N] [--lagged-headings]
//                             [--no-shut-in-check] [--shut-in-patience N] [--no-passage-first]
//                             [--passage-open N] [--leader-plans] [--planned-wait N] [--no-sidestep-right]

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pshield/models/scenario_io.hpp"
#include "pshield/runtime/baselines.hpp"
#include "pshield/runtime/instances.hpp"
#include "pshield/runtime/ours.hpp"

namespace {

using namespace pshield;

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string x; std::getline(in, x, ',');) {
    if (!x.empty()) out.push_back(x);
  }
  return out;
}

struct Config {
  std::vector<std::string> cases{"paper", "headon", "random"};
  std::vector<std::string> methods{"ours", "mis", "dynaq", "dmps"};
  int episodes = 20;
  int inits = 45;
  std::vector<int> ranges{2};  // sensing ranges of the random sets
  std::uint64_t seed = 1;
  bool exact_pretrain = false;
  bool with_obstacles = false;   // --with-obstacles: Q^tr trained on the real map (PretrainSettings::with_obstacles)
  bool exact = false;            // --exact: Ours solves its games exactly (no sampled Q-learning)
  bool reversal_always = false;  // --reversal-always: OursSettings::reversal_in_conflict_only off
  bool no_keep_right = false;    // --no-keep-right: OursSettings::keep_right off
  bool no_deadlock = false;      // --no-deadlock-check: OursSettings::avoid_deadlock off
  int walls_after = -1;          // --walls-after N: OursSettings::walls_after (-1: its default)
  bool lagged_headings = false;  // --lagged-headings: OursSettings::latest_heading off
  bool no_shut_in = false;       // --no-shut-in-check: OursSettings::avoid_shutting_in off
  int shut_in_patience = -1;     // --shut-in-patience N: OursSettings::shut_in_patience (-1: its default)
  bool no_passage = false;       // --no-passage-first: OursSettings::passage_first off
  int passage_open = -1;         // --passage-open N: OursSettings::passage.open_cells (-1: its default)
  Rule rule = Rule::paper;
  ActionSet actions = ActionSet::paper;
  bool drift = false;           // --drift: movers head for their drift's far cell around walls
  int patience = -1;            // --patience N (< 0: the default)
  bool wait_on_ties = false;    // --wait-ties: equal plans wait in place (rule paper, with the patience)
  bool blocked_by_any = false;  // --held-by-any: a mover is held up by the agent if the agent alone would hold it
  double decay = 0.7;
  int standoff = -1;               // --standoff N: OursSettings::standoff_patience (< 0: the default; 0: never)
  int stall = -1;                  // --stall N: OursSettings::stall_patience (< 0: the default; 0: never)
  int freeze = -1;                 // --freeze N: OursSettings::freeze_patience (< 0: the default; 0: never)
  bool leader_plans = false;       // --leader-plans: the first in rank plans around the others (leader_goes_on off)
  int planned_wait = -1;           // --planned-wait N: OursSettings::planned_wait_patience (< 0: the default; 0: never)
  bool no_sidestep_right = false;  // --no-sidestep-right: ResponseSettings::sidestep_right off (--standoff 0 too)
  int horizon = 0;                 // best response horizon (0: the default)
  double block = -1;               // block penalty (< 0: the default)
  int epoch = 0;                   // epoch length (0: the default)
  bool forget_parked = false;      // --forget-parked: only parked agents in view are frame obstacles
  int stale = -1;
  bool intent = false;       // --intent: ResponseSettings::infer_intent (destinations from trails)
  double intent_share = -1;  // --intent-share X: ResponseSettings::intent_share (< 0: the default)
  double explore = -1;       // --explore X: Dyna-Q's exploration in re-planned steps (< 0: the default)
  int held_after = -1;  // --held-after N: a mover held N steps is held by any one blocker (< 0: the default; 0: never)
                        // // --stale N: steps held after which a heading goes stale (< 0: the default; 0: never)
  std::string dump;     // write the scenarios of unfinished episodes here
  std::string trace;    // --trace DIR: write each set's first episode's trace here
  ProtocolKind protocol = ProtocolKind::priority;
  DynamicGameSettings::Penalty penalty = DynamicGameSettings::Penalty::paper;
};

// One scenario's instance with the episode seed that runs it.
struct Instance {
  std::shared_ptr<const Scenario> scenario;
  std::uint64_t seed;
  int lower_bound;  // the longest single-agent shortest path (0: unknown)
};

struct Tally {
  int episodes = 0;
  int finished = 0;
  double success = 0;
  double ret = 0;
  std::vector<double> steps;  // finished episodes
  std::vector<double> ratio;  // steps / lower bound, capped episodes at max_steps
  std::uint64_t collisions = 0;
  std::uint64_t activations = 0;
};

std::unique_ptr<Controller> make_controller(const std::string& method, const Shield& shield,
                                            const PretrainedFleet& fleet, const Config& cfg) {
  const Scenario& sc = shield.scenario();
  if (method == "ours") {
    OursSettings os;
    os.stat.horizon = sc.horizons().stat;
    os.dyna.horizon = sc.horizons().dyna;
    os.protocol_kind = cfg.protocol;
    os.response.penalty_decay = cfg.decay;
    if (cfg.horizon > 0) os.response.horizon = cfg.horizon;
    os.response.wait_on_ties = cfg.wait_on_ties;
    if (cfg.patience >= 0) os.response.wait_patience = cfg.patience;
    os.response.drift_targets = cfg.drift;
    os.response.blocked_by_any = cfg.blocked_by_any;
    if (cfg.block >= 0) os.response.block_penalty = cfg.block;
    if (cfg.epoch > 0) os.epoch_steps = cfg.epoch;
    if (cfg.stale >= 0) os.stale_heading_steps = cfg.stale;
    if (cfg.standoff >= 0) os.standoff_patience = cfg.standoff;
    if (cfg.stall >= 0) os.stall_patience = cfg.stall;
    if (cfg.freeze >= 0) os.freeze_patience = cfg.freeze;
    os.leader_goes_on = !cfg.leader_plans;
    if (cfg.planned_wait >= 0) os.planned_wait_patience = cfg.planned_wait;
    os.response.sidestep_right = !cfg.no_sidestep_right;
    os.response.infer_intent = cfg.intent;
    if (cfg.intent_share >= 0) os.response.intent_share = cfg.intent_share;
    if (cfg.held_after >= 0) os.response.blocked_by_any_after = cfg.held_after;
    os.remember_parked = !cfg.forget_parked;
    os.exact = cfg.exact;
    os.reversal_in_conflict_only = !cfg.reversal_always;
    os.keep_right = !cfg.no_keep_right;
    os.avoid_deadlock = !cfg.no_deadlock;
    if (cfg.walls_after >= 0) os.walls_after = cfg.walls_after;
    os.avoid_shutting_in = !cfg.no_shut_in;
    os.latest_heading = !cfg.lagged_headings;
    if (cfg.shut_in_patience >= 0) os.shut_in_patience = cfg.shut_in_patience;
    os.passage_first = !cfg.no_passage;
    if (cfg.passage_open >= 0) os.passage.open_cells = cfg.passage_open;
    os.dyna.penalty = cfg.penalty;
    return std::make_unique<OursController>(shield, fleet, os);
  }
  if (method == "mis") return std::make_unique<MisController>(fleet);
  if (method == "dmps") return std::make_unique<DmpsController>(shield, fleet, sc.horizons().stat);
  if (method == "dynaq") {
    StaticShieldSettings st;
    st.horizon = sc.horizons().stat;
    return std::make_unique<DynaQController>(shield, fleet, st,
                                             cfg.explore >= 0 ? cfg.explore : DynaQController::kDefaultExplore);
  }
  std::fprintf(stderr, "unknown method %s\n", method.c_str());
  std::exit(2);
}

// The scenario under the configured shield rule and action set.
Scenario configured(const Scenario& sc, const Config& cfg) {
  ShieldSpec spec = sc.shield();
  spec.rule = cfg.rule;
  return sc.with_shield(spec).with_actions(cfg.actions);
}

Tally run_set(const std::vector<Instance>& set, const std::string& method, const Config& cfg) {
  Tally t;
  for (const Instance& inst : set) {
    const Scenario sc = configured(*inst.scenario, cfg);
    const Shield shield(sc);
    PretrainSettings ps;
    ps.seed = inst.seed;
    ps.with_obstacles = cfg.with_obstacles;
    const PretrainedFleet fleet =
        pretrain_fleet(sc, cfg.exact_pretrain ? PretrainMethod::exact : PretrainMethod::q_learning, ps, 1);
    auto controller = make_controller(method, shield, fleet, cfg);
    const bool trace = !cfg.trace.empty() && t.episodes == 0;
    const Episode ep = run_episode(shield, *controller, {.seed = inst.seed, .record_trace = trace});
    if (trace)
      std::ofstream(cfg.trace + "/" + inst.scenario->name() + "-" + method + ".json") << ep.trace.dump(1) << "\n";
    const EpisodeResult& r = ep.result;
    ++t.episodes;
    t.success += r.success_share();
    t.ret += r.total_return;
    t.collisions += r.collisions;
    t.activations += r.protocol_activations;
    const int steps = r.steps.value_or(inst.scenario->episode().max_steps);
    if (!r.steps && !cfg.dump.empty()) {
      std::ofstream(cfg.dump + "/" + inst.scenario->name() + "-" + method + ".json")
          << save_scenario_text(*inst.scenario, MapStyle::inline_rows);
    }
    if (r.steps) {
      ++t.finished;
      t.steps.push_back(*r.steps);
    }
    if (inst.lower_bound > 0) t.ratio.push_back(static_cast<double>(steps) / inst.lower_bound);
  }
  return t;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

void print_row(const std::string& label, const std::string& method, const Tally& t) {
  const double mean_steps =
      t.steps.empty() ? 0 : std::accumulate(t.steps.begin(), t.steps.end(), 0.0) / static_cast<double>(t.steps.size());
  const double max_steps = t.steps.empty() ? 0 : *std::max_element(t.steps.begin(), t.steps.end());
  char steps[64];
  if (t.steps.empty()) {
    std::snprintf(steps, sizeof steps, "%10s %6s", "none", "");
  } else {
    std::snprintf(steps, sizeof steps, "%10.1f %6.0f", mean_steps, max_steps);
  }
  char ratio[32] = "     -";
  if (!t.ratio.empty()) std::snprintf(ratio, sizeof ratio, "%6.2f", median(t.ratio));
  std::printf("%-34s %-6s %5d/%-3d %7.3f %9.1f %s %s %10llu %6llu\n", label.c_str(), method.c_str(), t.finished,
              t.episodes, t.success / t.episodes, t.ret / t.episodes, steps, ratio,
              static_cast<unsigned long long>(t.collisions), static_cast<unsigned long long>(t.activations));
  std::fflush(stdout);
}

std::shared_ptr<const Scenario> load_example(const std::string& name) {
  return std::make_shared<const Scenario>(load_scenario(std::string(PSHIELD_EXAMPLES_DIR) + "/" + name, {}));
}

// Head-on in a 7 x 2 two-lane corridor: two agents at opposite ends of the
// upper lane, each with the other's start as goal.
std::shared_ptr<const Scenario> headon(int range) {
  std::vector<AgentSpec> agents(2);
  const Grid grid(7, 2, std::vector<std::uint8_t>(14, 0));
  agents[0].name = "west";
  agents[0].start = grid.index({0, 0});
  agents[0].task = GoalTask{grid.index({6, 0})};
  agents[1].name = "east";
  agents[1].start = grid.index({6, 0});
  agents[1].task = GoalTask{grid.index({0, 0})};
  for (auto& a : agents) a.sensing_range = range;
  Horizons h;
  h.stat = 7;
  h.dyna = 2;
  return std::make_shared<const Scenario>("headon-range-" + std::to_string(range), grid, std::move(agents),
                                          std::vector<Coin>{}, Rewards{}, EpisodeSettings{}, h);
}

// Opposite traffic in a two-lane corridor (length x 2, no walls): `per_side`
// agents start at each end, two columns apart and alternating lanes, each
// bound for the mirror cell at the far end, so that agents parked on their
// goals never shut both lanes of a column (in any order of arrival, every
// instance stays solvable). Under the paper's rule two agents pass only by
// moving at once from three cells apart (docs/benchmarks.md, "The first in
// rank goes on, and standoffs").
std::shared_ptr<const Scenario> lanes(int length, int per_side, int range) {
  const Grid grid(length, 2, std::vector<std::uint8_t>(static_cast<std::size_t>(2 * length), 0));
  std::vector<AgentSpec> agents;
  for (int k = 0; k < per_side; ++k) {
    const std::int64_t lane = k % 2;
    const std::int64_t near = 2 * k;  // two columns apart: no column ever holds two parked agents
    AgentSpec east;
    east.name = "e" + std::to_string(k + 1);
    east.start = grid.index({near, lane});
    east.task = GoalTask{grid.index({length - 1 - near, lane})};
    AgentSpec west;
    west.name = "w" + std::to_string(k + 1);
    west.start = grid.index({length - 1 - near, 1 - lane});
    west.task = GoalTask{grid.index({near, 1 - lane})};
    agents.push_back(east);
    agents.push_back(west);
  }
  for (auto& a : agents) a.sensing_range = range;
  Horizons h;
  h.stat = 7;
  h.dyna = 2;
  return std::make_shared<const Scenario>(
      "lanes-" + std::to_string(length) + "x2-" + std::to_string(2 * per_side) + "-range-" + std::to_string(range),
      grid, std::move(agents), std::vector<Coin>{}, Rewards{}, EpisodeSettings{}, h);
}

// A random size x size instance (the library's, as `pshield experiment sweep`
// draws them), with the seed that runs it.
std::optional<Instance> random_instance(int size, double density, std::size_t n, std::uint64_t seed, int range) {
  RandomInstanceSpec spec;
  spec.size = size;
  spec.density = density;
  spec.agents = n;
  spec.sensing_range = range;
  auto inst = pshield::random_instance(spec, seed);
  if (!inst) return std::nullopt;
  return Instance{std::make_shared<const Scenario>(std::move(inst->scenario)), seed, inst->lower_bound};
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++k];
    };
    // A count option's value, which may not be negative.
    auto count = [&]() {
      const int n = std::stoi(value());
      if (n < 0) {
        std::fprintf(stderr, "%s needs a count >= 0\n", a.c_str());
        std::exit(2);
      }
      return n;
    };
    // std::stoi and friends throw on a value that is no number, or out of
    // range: one clear error for every option.
    try {
      if (a == "--cases") {
        cfg.cases = split(value());
      } else if (a == "--methods") {
        cfg.methods = split(value());
      } else if (a == "--episodes") {
        cfg.episodes = std::stoi(value());
      } else if (a == "--inits") {
        cfg.inits = std::stoi(value());
      } else if (a == "--seed") {
        cfg.seed = std::stoull(value());
      } else if (a == "--protocol") {
        cfg.protocol = value() == "paper" ? ProtocolKind::paper : ProtocolKind::priority;
      } else if (a == "--r-shield") {
        cfg.penalty =
            value() == "collision" ? DynamicGameSettings::Penalty::collision : DynamicGameSettings::Penalty::paper;
      } else if (a == "--actions") {
        cfg.actions = value() == "with_stay" ? ActionSet::with_stay : ActionSet::paper;
      } else if (a == "--rule") {
        cfg.rule = value() == "precedence" ? Rule::precedence : Rule::paper;
      } else if (a == "--horizon") {
        cfg.horizon = std::stoi(value());
      } else if (a == "--block") {
        cfg.block = std::stod(value());
      } else if (a == "--epoch") {
        cfg.epoch = std::stoi(value());
      } else if (a == "--forget-parked") {
        cfg.forget_parked = true;
      } else if (a == "--held-after") {
        cfg.held_after = std::stoi(value());
      } else if (a == "--intent") {
        cfg.intent = true;
      } else if (a == "--explore") {
        cfg.explore = std::stod(value());
      } else if (a == "--intent-share") {
        cfg.intent_share = std::stod(value());
      } else if (a == "--stale") {
        cfg.stale = std::stoi(value());
      } else if (a == "--leader-plans") {
        cfg.leader_plans = true;
      } else if (a == "--no-sidestep-right") {
        cfg.no_sidestep_right = true;
      } else if (a == "--planned-wait") {
        cfg.planned_wait = count();
      } else if (a == "--standoff") {
        cfg.standoff = std::stoi(value());
      } else if (a == "--stall") {
        cfg.stall = std::stoi(value());
      } else if (a == "--freeze") {
        cfg.freeze = std::stoi(value());
      } else if (a == "--decay") {
        cfg.decay = std::stod(value());
      } else if (a == "--ranges") {
        cfg.ranges.clear();
        for (const std::string& r : split(value())) cfg.ranges.push_back(std::stoi(r));
      } else if (a == "--trace") {
        cfg.trace = value();
      } else if (a == "--dump") {
        cfg.dump = value();
      } else if (a == "--drift") {
        cfg.drift = true;
      } else if (a == "--patience") {
        cfg.patience = std::stoi(value());
      } else if (a == "--wait-ties") {
        cfg.wait_on_ties = true;
      } else if (a == "--held-by-any") {
        cfg.blocked_by_any = true;
      } else if (a == "--exact-pretrain") {
        cfg.exact_pretrain = true;
      } else if (a == "--with-obstacles") {
        cfg.with_obstacles = true;
      } else if (a == "--exact") {
        cfg.exact = true;
      } else if (a == "--reversal-always") {
        cfg.reversal_always = true;
      } else if (a == "--no-keep-right") {
        cfg.no_keep_right = true;
      } else if (a == "--no-deadlock-check") {
        cfg.no_deadlock = true;
      } else if (a == "--walls-after") {
        cfg.walls_after = count();
      } else if (a == "--lagged-headings") {
        cfg.lagged_headings = true;
      } else if (a == "--no-shut-in-check") {
        cfg.no_shut_in = true;
      } else if (a == "--shut-in-patience") {
        cfg.shut_in_patience = count();
      } else if (a == "--no-passage-first") {
        cfg.no_passage = true;
      } else if (a == "--passage-open") {
        cfg.passage_open = count();
      } else {
        // Every option the loop above takes, and only those (docs/benchmarks.md's
        // commands are checked against this text).
        const bool help = a == "--help" || a == "-h";
        std::fprintf(
            help ? stdout : stderr,
            "usage: pshield_coordination [--cases paper,headon,lanes,random,file:PATH] [--methods ours,mis,dynaq,dmps] "
            "[--episodes N] [--inits N] [--ranges 2,4,6] [--seed S] [--protocol priority|paper] "
            "[--r-shield paper|collision] [--rule paper|precedence] [--actions paper|with_stay] "
            "[--horizon N] [--block X] [--epoch N] [--decay X] [--standoff N] [--stall N] [--freeze N] "
            "[--leader-plans] [--planned-wait N] [--no-sidestep-right] "
            "[--drift] [--wait-ties] [--held-by-any] [--patience N] [--stale N] [--forget-parked] [--held-after N] "
            "[--intent] [--intent-share X] "
            "[--explore X] [--exact-pretrain] [--with-obstacles] [--exact] [--reversal-always] [--no-keep-right] "
            "[--no-deadlock-check] [--walls-after N] [--lagged-headings] [--no-shut-in-check] [--shut-in-patience N] "
            "[--no-passage-first] [--passage-open N] [--dump DIR] [--trace DIR]\n");
        return help ? 0 : 2;
      }
    } catch (const std::logic_error&) {
      std::fprintf(stderr, "%s: the value is not a number in range\n", a.c_str());
      return 2;
    }
  }
  std::printf("%-34s %-6s %9s %7s %9s %10s %6s %6s %10s %6s\n", "case", "method", "finished", "success", "return",
              "steps", "max", "x LB", "collisions", "proto");
  std::vector<std::pair<std::string, std::vector<Instance>>> sets;
  auto seeded = [&](const std::shared_ptr<const Scenario>& sc) {
    std::vector<Instance> v;
    for (int e = 0; e < cfg.episodes; ++e) v.push_back({sc, cfg.seed + static_cast<std::uint64_t>(e), 0});
    return v;
  };
  for (const std::string& c : cfg.cases) {
    if (c == "paper") {
      for (const char* f : {"exp1-narrow-corridor.json", "exp2-symmetric.json", "exp3-crowded-passage.json"}) {
        sets.emplace_back(f, seeded(load_example(f)));
      }
    } else if (c == "headon") {
      for (int range : {2, 4, 6}) sets.emplace_back("headon 7x2 range " + std::to_string(range), seeded(headon(range)));
    } else if (c == "lanes") {
      for (int range : cfg.ranges) {
        for (const auto& [length, per_side] : {std::pair{12, 2}, std::pair{16, 3}}) {
          sets.emplace_back("lanes " + std::to_string(length) + "x2, " + std::to_string(2 * per_side) +
                                " agents, range " + std::to_string(range),
                            seeded(lanes(length, per_side, range)));
        }
      }
    } else if (c.rfind("file:", 0) == 0) {
      const std::string path = c.substr(5);
      sets.emplace_back(path, seeded(std::make_shared<const Scenario>(load_scenario(path, {}))));
    } else if (c == "random") {
      // The same instances at every sensing range (the seed fixes the map,
      // starts and goals; only the range differs).
      for (int range : cfg.ranges) {
        const std::string at = cfg.ranges.size() > 1 ? ", range " + std::to_string(range) : "";
        for (std::size_t n = 2; n <= 8; n += 2) {
          std::vector<Instance> v;
          for (int i = 0; i < cfg.inits; ++i) {
            if (auto inst = random_instance(10, 0.0, n, cfg.seed * 1000003 + static_cast<std::uint64_t>(i), range)) {
              v.push_back(*inst);
            }
          }
          sets.emplace_back("random 10x10 free, " + std::to_string(n) + " agents" + at, std::move(v));
        }
        for (double density : {0.1, 0.2, 0.3}) {
          std::vector<Instance> v;
          for (int i = 0; i < cfg.inits; ++i) {
            if (auto inst =
                    random_instance(10, density, 4, cfg.seed * 1000003 + static_cast<std::uint64_t>(i), range)) {
              v.push_back(*inst);
            }
          }
          char label[96];
          std::snprintf(label, sizeof label, "random 10x10 density %.1f, 4 agents%s", density, at.c_str());
          sets.emplace_back(label, std::move(v));
        }
      }
    } else {
      std::fprintf(stderr, "unknown case %s\n", c.c_str());
      return 2;
    }
  }
  for (const auto& [label, set] : sets) {
    for (const std::string& m : cfg.methods) print_row(label, m, run_set(set, m, cfg));
  }
  return 0;
}
