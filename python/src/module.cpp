// pshield._pshield: the libraries as seen from Python (docs/python.md). The
// one translation unit that includes pybind11. Nothing here decides what an
// agent may do: scenarios are loaded by models/, actions pass the deployed
// shield through runtime's shielded_step (the code path of run_episode), the
// built-in methods are the CLI's controllers, certificates are verify's.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "controllers.hpp"
#include "format.hpp"
#include "performance.hpp"
#include "policy.hpp"
#include "pshield/floorplan/floorplan.hpp"
#include "pshield/models/error.hpp"
#include "pshield/models/map_search.hpp"
#include "pshield/models/rng.hpp"
#include "pshield/models/scenario_io.hpp"
#include "pshield/runtime/simulator.hpp"
#include "pshield/verify/certificate.hpp"

namespace py = pybind11;

namespace pshield::python {

namespace {

// Bad arguments to a Python entry point: pshield.ArgumentError
// (pshield.python.E001), a ValueError and a TypeError.
struct ArgumentError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

[[noreturn]] void bad(const std::string& what) {
  throw ArgumentError(what);
}

// forcecast: the dtype was checked to be an integer one (and a uint64 to fit)
// before the cast, so the cast is exact.
using IntArray = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

// An integer numpy array (or anything np.asarray makes one of: lists, tuples)
// with the expected shape; -1 in `shape` matches any length. Booleans,
// floats, strings and objects are refused rather than cast.
IntArray int_array(const py::handle& obj, std::vector<py::ssize_t> shape, const char* name) {
  py::array a;
  try {
    a = py::module_::import("numpy").attr("asarray")(obj);
  } catch (const py::error_already_set&) {
    bad(std::string(name) + ": not convertible to an array");
  }
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    bad(std::string(name) + ": expected integers, got an array of dtype " + py::str(a.dtype()).cast<std::string>());
  }
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t d = 0; ok && d < shape.size(); ++d) {
    ok = shape[d] < 0 || a.shape(static_cast<py::ssize_t>(d)) == shape[d];
  }
  if (!ok) {
    std::string want = "(";
    for (std::size_t d = 0; d < shape.size(); ++d) {
      want += (d > 0 ? ", " : "") + (shape[d] < 0 ? std::string("any") : std::to_string(shape[d]));
    }
    want += shape.size() == 1 ? ",)" : ")";
    std::string got = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) got += (d > 0 ? ", " : "") + std::to_string(a.shape(d));
    got += a.ndim() == 1 ? ",)" : ")";
    bad(std::string(name) + ": expected shape " + want + ", got " + got);
  }
  if (kind == 'u' && a.itemsize() == 8) {
    // uint64 beyond int64 would wrap: check before casting.
    const auto big =
        py::module_::import("numpy").attr("any")(py::module_::import("numpy").attr("greater")(a, py::int_(INT64_MAX)));
    if (big.cast<bool>()) bad(std::string(name) + ": a value is too large");
  }
  IntArray out = IntArray::ensure(a);
  if (!out) throw py::error_already_set();
  return out;
}

py::object json_to_python(const nlohmann::ordered_json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

nlohmann::json python_to_json(const py::handle& obj, const std::string& what) {
  std::string text;
  try {
    text = py::module_::import("json").attr("dumps")(obj, py::arg("allow_nan") = false).cast<std::string>();
  } catch (const py::error_already_set& e) {
    bad(what + ": not JSON-serialisable (" + std::string(e.what()) + ")");
  }
  return parse_json_text(text, what);
}

std::optional<Action> action_of(std::int64_t v) {
  if (v < 0 || v >= static_cast<std::int64_t>(kActionCount)) return std::nullopt;
  return static_cast<Action>(v);
}

// Whether agent i of the scenario has action a (stay or a move of its motion model).
bool has_action(const Scenario& sc, std::size_t i, Action a) {
  if (a == Action::stay) return true;
  const auto moves = sc.agents()[i].motion.moves();
  return std::find(moves.begin(), moves.end(), a) != moves.end();
}

// The observation row of docs/python.md: [x, y, goal_x, goal_y, done, k,
// k neighbour slots (agent, x, y, parked), padding -1, coin beliefs].
struct Layout {
  std::size_t slots = 0;  // neighbour slots
  std::size_t coins = 0;
  static constexpr std::size_t kHeader = 6;
  static constexpr std::size_t kSlot = 4;
  [[nodiscard]] std::size_t length() const { return kHeader + kSlot * slots + coins; }
  [[nodiscard]] std::size_t coin_offset() const { return kHeader + kSlot * slots; }
};

Layout layout_of(const Scenario& sc) {
  const std::size_t n = sc.agents().size();
  std::uint64_t ball = 1;
  for (const AgentSpec& a : sc.agents()) {
    const auto r = static_cast<std::uint64_t>(a.sensing_range);
    const std::uint64_t cells =
        a.motion.kind() == MotionModel::Kind::four_connected ? 2 * r * r + 2 * r + 1 : (2 * r + 1) * (2 * r + 1);
    ball = std::max(ball, cells);
  }
  Layout l;
  l.slots = static_cast<std::size_t>(std::min<std::uint64_t>({ball - 1, n - 1, sc.grid().cell_count()}));
  l.coins = sc.coins().size();
  return l;
}

// A scenario shared by the Python objects made from it.
struct PyScenario {
  std::shared_ptr<const Scenario> sc;
  std::shared_ptr<const Shield> shield;  // built on first use
  [[nodiscard]] const std::shared_ptr<const Shield>& get_shield() {
    if (!shield) shield = std::make_shared<const Shield>(*sc);
    return shield;
  }
};

PyScenario wrap(Scenario s) {
  return PyScenario{std::make_shared<const Scenario>(std::move(s)), nullptr};
}

MapSearchPath search_path(const std::optional<std::vector<std::filesystem::path>>& map_path) {
  std::vector<std::filesystem::path> dirs = map_path.value_or(std::vector<std::filesystem::path>{});
  for (auto& d : MapSearchPath::from_environment().dirs()) dirs.push_back(d);
  return MapSearchPath(std::move(dirs));
}

Cell cell_at(const Grid& g, std::int64_t x, std::int64_t y, const std::string& what) {
  const Coord c{x, y};
  if (!g.on_map(c)) {
    bad(what + ": [" + std::to_string(x) + ", " + std::to_string(y) + "] is off the " + std::to_string(g.width()) +
        " x " + std::to_string(g.height()) + " map");
  }
  if (!g.is_free(c)) bad(what + ": [" + std::to_string(x) + ", " + std::to_string(y) + "] is a blocked cell");
  return g.index(c);
}

// A joint state from numpy positions (n, 2) of (x, y) and optional coin
// presence (C,) and on-grid bits (n,).
JointState state_from(const Scenario& sc, const py::handle& positions, const py::handle& coins,
                      const py::handle& on_grid) {
  const auto n = static_cast<py::ssize_t>(sc.agents().size());
  const IntArray p = int_array(positions, {n, 2}, "positions");
  const auto pv = p.unchecked<2>();
  JointState s;
  s.positions.resize(sc.agents().size());
  for (py::ssize_t i = 0; i < n; ++i) {
    s.positions[static_cast<std::size_t>(i)] =
        cell_at(sc.grid(), pv(i, 0), pv(i, 1), "positions[" + std::to_string(i) + "]");
  }
  s.coin_present.assign(sc.coins().size(), 1);
  if (!coins.is_none()) {
    const IntArray c = int_array(coins, {static_cast<py::ssize_t>(sc.coins().size())}, "coins");
    for (py::ssize_t k = 0; k < c.size(); ++k) {
      if (c.at(k) != 0 && c.at(k) != 1) bad("coins[" + std::to_string(k) + "]: expected 0 or 1");
      s.coin_present[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(c.at(k));
    }
  }
  s.on_grid.assign(sc.agents().size(), 1);
  if (!on_grid.is_none()) {
    const IntArray o = int_array(on_grid, {n}, "on_grid");
    for (py::ssize_t k = 0; k < n; ++k) {
      if (o.at(k) != 0 && o.at(k) != 1) bad("on_grid[" + std::to_string(k) + "]: expected 0 or 1");
      s.on_grid[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(o.at(k));
    }
  }
  return s;
}

std::vector<Action> actions_from(const Scenario& sc, const py::handle& actions, const std::vector<std::uint8_t>* only) {
  const auto n = static_cast<py::ssize_t>(sc.agents().size());
  const IntArray a = int_array(actions, {n}, "actions");
  std::vector<Action> out(sc.agents().size(), Action::stay);
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (only != nullptr && (*only)[k] == 0) continue;
    const auto act = action_of(a.at(i));
    if (!act || !has_action(sc, k, *act)) {
      bad("actions[" + std::to_string(i) + "]: " + std::to_string(a.at(i)) + " is not an action of agent " +
          escape_control(sc.agents()[k].name) + " (" + std::string(sc.agents()[k].motion.name()) + ": 0 to " +
          std::to_string(sc.agents()[k].motion.moves().size()) + ")");
    }
    out[k] = *act;
  }
  return out;
}

IntArray coords_array(const Grid& g, std::span<const Cell> cells) {
  IntArray out({static_cast<py::ssize_t>(cells.size()), py::ssize_t{2}});
  auto v = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Coord c = g.coord(cells[i]);
    v(static_cast<py::ssize_t>(i), 0) = c.x;
    v(static_cast<py::ssize_t>(i), 1) = c.y;
  }
  return out;
}

template <typename T>
py::array_t<T> vector_array(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::array_t<bool> bool_array(const std::vector<std::uint8_t>& v) {
  py::array_t<bool> out(static_cast<py::ssize_t>(v.size()));
  auto* d = out.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) d[i] = v[i] != 0;
  return out;
}

// The environment's state machine: the joint state, the step count, the
// observations. Every step goes through shielded_step.
class EnvCore {
 public:
  explicit EnvCore(PyScenario& s)
      : sc_(s.sc),
        shield_(s.get_shield()),
        layout_(layout_of(*sc_)),
        bufs_(sc_->agents().size()),
        obs_(sc_->agents().size()) {
    reset();
  }

  void reset() {
    s_ = initial_state(*sc_);
    t_ = 0;
    observe_all();
  }

  [[nodiscard]] py::array_t<std::int32_t> observations() {
    const std::size_t n = sc_->agents().size();
    const Grid& g = sc_->grid();
    py::array_t<std::int32_t> out({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(layout_.length())});
    std::fill(out.mutable_data(), out.mutable_data() + out.size(), -1);
    auto v = out.mutable_unchecked<2>();
    for (std::size_t i = 0; i < n; ++i) {
      const auto r = static_cast<py::ssize_t>(i);
      v(r, 4) = s_.on_grid[i] == 0 || agent_done(*sc_, s_, i) ? 1 : 0;
      if (s_.on_grid[i] == 0) continue;
      const Observation& o = obs_[i];
      const Coord self = g.coord(o.self);
      v(r, 0) = static_cast<std::int32_t>(self.x);
      v(r, 1) = static_cast<std::int32_t>(self.y);
      if (const auto* goal = std::get_if<GoalTask>(&sc_->agents()[i].task)) {
        const Coord gc = g.coord(goal->goal);
        v(r, 2) = static_cast<std::int32_t>(gc.x);
        v(r, 3) = static_cast<std::int32_t>(gc.y);
      }
      if (o.neighbours.size() > layout_.slots) throw std::logic_error("more neighbours than observation slots");
      v(r, 5) = static_cast<std::int32_t>(o.neighbours.size());
      for (std::size_t k = 0; k < o.neighbours.size(); ++k) {
        const auto col = static_cast<py::ssize_t>(Layout::kHeader + Layout::kSlot * k);
        const Coord c = g.coord(o.neighbours[k].cell);
        v(r, col) = static_cast<std::int32_t>(o.neighbours[k].agent);
        v(r, col + 1) = static_cast<std::int32_t>(c.x);
        v(r, col + 2) = static_cast<std::int32_t>(c.y);
        v(r, col + 3) = o.neighbours[k].parked ? 1 : 0;
      }
      for (std::size_t k = 0; k < o.coin_believed.size(); ++k) {
        v(r, static_cast<py::ssize_t>(layout_.coin_offset() + k)) = o.coin_believed[k];
      }
    }
    return out;
  }

  [[nodiscard]] py::array_t<bool> active() const {
    std::vector<std::uint8_t> a(sc_->agents().size());
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = agent_active(*sc_, s_, i) ? 1 : 0;
    return bool_array(a);
  }

  // One joint step: (applied actions, rewards, collisions, intervened, done,
  // decided), arrays over every agent.
  py::tuple step(const py::handle& proposals) {
    std::vector<std::uint8_t> live(sc_->agents().size());
    for (std::size_t i = 0; i < live.size(); ++i) live[i] = agent_active(*sc_, s_, i) ? 1 : 0;
    const std::vector<Action> p = actions_from(*sc_, proposals, &live);
    ShieldedStep r = shielded_step(*shield_, s_, p, obs_);
    const std::size_t n = p.size();
    std::vector<std::int64_t> applied(n);
    std::vector<std::int64_t> collisions(n, 0);
    std::vector<std::uint8_t> done(n);
    for (std::size_t i = 0; i < n; ++i) applied[i] = static_cast<std::int64_t>(r.actions[i]);
    for (const Violation& c : r.world.conflicts) {
      ++collisions[c.agent];
      if (c.other != c.agent) ++collisions[c.other];
    }
    s_ = std::move(r.world.next);
    ++t_;
    observe_all();
    for (std::size_t i = 0; i < n; ++i) done[i] = s_.on_grid[i] == 0 || agent_done(*sc_, s_, i) ? 1 : 0;
    return py::make_tuple(vector_array(applied), vector_array(r.world.rewards), vector_array(collisions),
                          bool_array(r.intervened), bool_array(done), bool_array(r.active));
  }

  [[nodiscard]] int t() const { return t_; }
  [[nodiscard]] IntArray positions() const { return coords_array(sc_->grid(), s_.positions); }
  [[nodiscard]] py::array_t<bool> coins() const { return bool_array(s_.coin_present); }
  [[nodiscard]] py::array_t<bool> on_grid() const { return bool_array(s_.on_grid); }

 private:
  std::shared_ptr<const Scenario> sc_;
  // o_i(s) of every agent on the grid, made once per state: the rows handed
  // to the policy and what the shield judges the next proposals on.
  void observe_all() {
    for (std::size_t i = 0; i < obs_.size(); ++i) {
      obs_[i] = Observation{};
      obs_[i].agent = static_cast<std::uint32_t>(i);
      if (s_.on_grid[i] != 0) obs_[i] = shield_->observe(i, s_, bufs_[i]);
    }
  }

  std::shared_ptr<const Shield> shield_;
  Layout layout_;
  JointState s_;
  int t_ = 0;
  std::vector<ObservationBuffer> bufs_;  // per agent: the storage obs_ views
  std::vector<Observation> obs_;
};

constexpr std::array<const char*, 7> kMethods = {"ours", "mis", "dynaq", "dmps", "iql", "greedy", "random"};

// A built-in method: the CLI's controller over the CLI's trained policy.
class PolicyCore {
 public:
  PolicyCore(PyScenario& s, const std::string& method, std::uint64_t seed, int k_stat, int k_dyna, bool exact,
             bool protocol, const std::string& protocol_kind, const std::string& r_shield, const std::string& pretrain,
             bool with_obstacles, const std::optional<std::string>& policy_file, int threads)
      : sc_(s.sc), shield_(s.get_shield()), layout_(layout_of(*sc_)), method_(method) {
    if (std::find_if(kMethods.begin(), kMethods.end(), [&](const char* m) { return method == m; }) == kMethods.end()) {
      bad("method: '" + escape_control(method) + "' is not one of ours, mis, dynaq, dmps, iql, greedy, random");
    }
    if (k_stat != 0 && (k_stat < 1 || k_stat > Horizons::kMax)) bad("k_stat: expected 1 to 64");
    if (k_dyna != -1 && (k_dyna < 0 || k_dyna > Horizons::kMax)) bad("k_dyna: expected 0 to 64");
    if (protocol_kind != "priority" && protocol_kind != "paper") bad("protocol: expected 'priority' or 'paper'");
    if (r_shield != "paper" && r_shield != "collision") bad("r_shield: expected 'paper' or 'collision'");
    if (pretrain != "auto" && pretrain != "q-learning" && pretrain != "exact") {
      bad("pretrain: expected 'auto', 'q-learning' or 'exact'");
    }
    if (threads < 1 || threads > 256) bad("threads: expected 1 to 256");
    if (cli::method_is_learned(method)) {
      py::gil_scoped_release release;
      if (policy_file) {
        policy_ = cli::load_policy(*policy_file, *sc_, threads);
        if ((policy_->request.method == "iql") != (method == "iql")) {
          throw Error(errc::policy_mismatch, {*policy_file, "/method", 0, 0},
                      "a policy trained with --method " + policy_->request.method + " cannot run --method " + method +
                          " (iql runs iql tables; the others run the single-agent tables)");
        }
      } else {
        cli::PolicyRequest request;
        request.method = method == "iql" ? "iql" : "ours";
        request.pretrain = pretrain;
        request.with_obstacles = with_obstacles;
        request.seed = seed;
        request.threads = threads;
        policy_ = cli::train_policy(*sc_, request);
      }
    }
    controller_ =
        cli::make_controller(method, *shield_, policy_ ? &*policy_ : nullptr,
                             {.k_stat = k_stat > 0 ? k_stat : sc_->horizons().stat,
                              .k_dyna = k_dyna >= 0 ? k_dyna : sc_->horizons().dyna,
                              .exact = exact,
                              .protocol = protocol,
                              .protocol_kind = protocol_kind == "paper" ? ProtocolKind::paper : ProtocolKind::priority,
                              .penalty = r_shield == "collision" ? DynamicGameSettings::Penalty::collision
                                                                 : DynamicGameSettings::Penalty::paper});
    reset(seed);
  }

  void reset(std::uint64_t seed) { controller_->reset(*sc_, seed); }

  // Proposals for the active agents, each from its own observation row
  // (decoded back into the Observation the shield gave), in agent order as
  // run_episode asks them.
  IntArray act(const py::handle& observations, const py::handle& active) {
    const std::size_t n = sc_->agents().size();
    const auto rows = static_cast<py::ssize_t>(n);
    const IntArray obs = int_array(observations, {rows, static_cast<py::ssize_t>(layout_.length())}, "observations");
    const IntArray live = int_array(active, {rows}, "active");
    const auto o = obs.unchecked<2>();
    const Grid& g = sc_->grid();
    IntArray out(rows);
    auto* res = out.mutable_data();
    std::vector<Neighbour> neighbours;
    std::vector<std::uint8_t> coins(layout_.coins);
    for (std::size_t i = 0; i < n; ++i) {
      const auto r = static_cast<py::ssize_t>(i);
      res[i] = 0;
      if (live.at(r) != 0 && live.at(r) != 1) bad("active[" + std::to_string(i) + "]: expected 0 or 1");
      if (live.at(r) == 0) continue;
      const std::string row = "observations[" + std::to_string(i) + "]";
      Observation ob;
      ob.agent = static_cast<std::uint32_t>(i);
      ob.self = cell_at(g, o(r, 0), o(r, 1), row + " (own cell)");
      const std::int64_t k = o(r, 5);
      if (k < 0 || k > static_cast<std::int64_t>(layout_.slots)) {
        bad(row + ": neighbour count " + std::to_string(k) + " is not in 0.." + std::to_string(layout_.slots));
      }
      neighbours.clear();
      for (std::int64_t q = 0; q < k; ++q) {
        const auto col = static_cast<py::ssize_t>(Layout::kHeader + Layout::kSlot * static_cast<std::size_t>(q));
        const std::int64_t j = o(r, col);
        if (j < 0 || j >= static_cast<std::int64_t>(n) || j == static_cast<std::int64_t>(i)) {
          bad(row + ": neighbour " + std::to_string(q) + " names agent " + std::to_string(j));
        }
        if (o(r, col + 3) != 0 && o(r, col + 3) != 1) bad(row + ": a parked flag is not 0 or 1");
        const Cell cell = cell_at(g, o(r, col + 1), o(r, col + 2), row + " neighbour " + std::to_string(q));
        // What the shield could have observed: within sensing range, one
        // agent per cell, each agent once.
        const AgentSpec& me = sc_->agents()[i];
        if (cell == ob.self || me.motion.distance(g.coord(cell), g.coord(ob.self)) > me.sensing_range) {
          bad(row + ": neighbour " + std::to_string(q) + " is not within the agent's sensing range");
        }
        for (const Neighbour& seen : neighbours) {
          if (seen.agent == static_cast<std::uint32_t>(j) || seen.cell == cell) {
            bad(row + ": neighbour " + std::to_string(q) + " repeats an agent or a cell");
          }
        }
        neighbours.push_back({static_cast<std::uint32_t>(j), cell, o(r, col + 3) == 1});
      }
      for (std::size_t c = 0; c < layout_.coins; ++c) {
        const std::int64_t b = o(r, static_cast<py::ssize_t>(layout_.coin_offset() + c));
        if (b != 0 && b != 1) bad(row + ": a coin belief is not 0 or 1");
        coins[c] = static_cast<std::uint8_t>(b);
      }
      ob.neighbours = neighbours;
      ob.coin_believed = coins;
      res[i] = static_cast<std::int64_t>(controller_->propose(i, ob));
    }
    return out;
  }

  // The CLI's run_episode with this controller: its figures, wall time and
  // (on request) its pshield-trace/1.
  py::dict run_episode(std::uint64_t seed, bool trace, int threads) {
    if (threads < 1 || threads > 256) bad("threads: expected 1 to 256");
    Episode ep;
    double wall = 0;
    {
      py::gil_scoped_release release;
      const auto t0 = std::chrono::steady_clock::now();
      ep = pshield::run_episode(*shield_, *controller_, {.seed = seed, .record_trace = trace, .threads = threads});
      wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    nlohmann::ordered_json figures = cli::episode_figures(ep.result, seed);
    figures["t_dep_s"] = ep.result.decision_seconds;
    figures["wall_s"] = wall;
    figures["joint_steps"] = ep.result.steps.value_or(sc_->episode().max_steps);
    py::dict out = json_to_python(figures);
    if (trace) out["trace"] = json_to_python(ep.trace);
    return out;
  }

  [[nodiscard]] bool shielded() const { return controller_->shielded(); }
  [[nodiscard]] std::string name() const { return std::string(controller_->name()); }
  [[nodiscard]] double pretrain_seconds() const { return policy_ ? policy_->seconds() : 0.0; }

 private:
  std::shared_ptr<const Scenario> sc_;
  std::shared_ptr<const Shield> shield_;
  Layout layout_;
  std::string method_;
  std::optional<cli::TrainedPolicy> policy_;
  std::unique_ptr<Controller> controller_;
};

py::object certify_py(PyScenario& s, const std::string& method, const std::string& initial, std::uint64_t max_states,
                      unsigned threads, int performance_episodes, std::uint64_t performance_seed) {
  CertifyOptions options;
  if (method == "exhaustive") {
    options.method = CertifyOptions::Choice::exhaustive;
  } else if (method == "compositional") {
    options.method = CertifyOptions::Choice::compositional;
  } else if (method == "auto") {
    options.method = CertifyOptions::Choice::automatic;
  } else {
    bad("method: '" + escape_control(method) + "' is not one of auto, exhaustive, compositional");
  }
  if (initial != "given" && initial != "all") bad("initial: '" + escape_control(initial) + "' is not given or all");
  if (threads < 1 || threads > 256) bad("threads: expected 1 to 256");
  if (performance_episodes < 0 || performance_episodes > 1000) bad("performance_episodes: expected 0 to 1000");
  options.exhaustive.initial = initial == "all" ? Initial::all : Initial::given;
  options.exhaustive.max_states = max_states;
  options.exhaustive.threads = threads;
  const Shield& shield = *s.get_shield();
  nlohmann::ordered_json cert;
  {
    py::gil_scoped_release release;
    const CertifyRun run = certify(shield, options);
    cert = make_certificate(shield, options, run);
    if (performance_episodes > 0) {
      cert["performance"] =
          cli::performance_evidence(shield, {.episodes = performance_episodes, .seed = performance_seed});
    }
    cli::tidy_numbers(cert);  // as certify writes it
  }
  return json_to_python(cert);
}

py::tuple check_certificate_py(const py::handle& cert, PyScenario& s, const std::string& file) {
  const nlohmann::json j = python_to_json(cert, file);
  CertificateCheck check;
  {
    py::gil_scoped_release release;
    check = check_certificate(j, *s.sc, file);
    if (!check.other_scenario && j.is_object() && j.contains("performance")) {
      for (auto& p : cli::check_performance(*s.get_shield(), j["performance"], file)) {
        check.problems.push_back(std::move(p));
        check.ok = false;
      }
    }
  }
  const std::string verdict = j.is_object() && j.contains("verdict") && j["verdict"].is_string()
                                  ? j["verdict"].get<std::string>()
                                  : std::string();
  return py::make_tuple(check.ok, verdict, check.problems, check.other_scenario);
}

}  // namespace

}  // namespace pshield::python

PYBIND11_MODULE(_pshield, m) {
  using namespace pshield;
  using namespace pshield::python;
  m.doc() = "The compiled part of pshield; use the pshield package (docs/python.md).";
  enable_floorplan_maps();  // scenarios may name a floor plan as their map, as in the CLI

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ArgumentError& e) {
      const py::object cls = py::module_::import("pshield._errors").attr("ArgumentError");
      PyErr_SetObject(cls.ptr(), cls(e.what()).ptr());
    } catch (const Error& e) {
      const py::object make = py::module_::import("pshield._errors").attr("_from_native");
      const py::object exc = make(e.id(), e.where().file, e.where().pointer, e.where().line, e.where().column,
                                  e.message(), escape_control(e.what()));
      PyErr_SetObject(exc.get_type().ptr(), exc.ptr());
    }
  });

  py::class_<PyScenario>(m, "Scenario", "A validated pshield-scenario/1 (pshield.load_scenario).")
      .def_property_readonly("name", [](const PyScenario& s) { return s.sc->name(); })
      .def_property_readonly("num_agents", [](const PyScenario& s) { return s.sc->agents().size(); })
      .def_property_readonly("agents",
                             [](const PyScenario& s) {
                               std::vector<std::string> names;
                               for (const auto& a : s.sc->agents()) names.push_back(a.name);
                               return names;
                             })
      .def_property_readonly("width", [](const PyScenario& s) { return s.sc->grid().width(); })
      .def_property_readonly("height", [](const PyScenario& s) { return s.sc->grid().height(); })
      .def_property_readonly("max_steps", [](const PyScenario& s) { return s.sc->episode().max_steps; })
      .def_property_readonly("num_coins", [](const PyScenario& s) { return s.sc->coins().size(); })
      .def_property_readonly(
          "horizons", [](const PyScenario& s) { return py::make_tuple(s.sc->horizons().stat, s.sc->horizons().dyna); })
      .def_property_readonly(
          "starts",
          [](const PyScenario& s) {
            std::vector<Cell> c;
            for (const auto& a : s.sc->agents()) c.push_back(a.start);
            return coords_array(s.sc->grid(), c);
          },
          "int64 array (num_agents, 2): each agent's start (x, y).")
      .def_property_readonly(
          "goals",
          [](const PyScenario& s) {
            IntArray out({static_cast<py::ssize_t>(s.sc->agents().size()), py::ssize_t{2}});
            auto v = out.mutable_unchecked<2>();
            for (std::size_t i = 0; i < s.sc->agents().size(); ++i) {
              const auto r = static_cast<py::ssize_t>(i);
              v(r, 0) = v(r, 1) = -1;
              if (const auto* g = std::get_if<GoalTask>(&s.sc->agents()[i].task)) {
                const Coord c = s.sc->grid().coord(g->goal);
                v(r, 0) = c.x;
                v(r, 1) = c.y;
              }
            }
            return out;
          },
          "int64 array (num_agents, 2): each agent's goal (x, y); (-1, -1) for a coin-collecting agent.")
      .def_property_readonly(
          "sensing_ranges",
          [](const PyScenario& s) {
            std::vector<std::int64_t> r;
            for (const auto& a : s.sc->agents()) r.push_back(a.sensing_range);
            return vector_array(r);
          },
          "int64 array (num_agents,).")
      .def_property_readonly("motion",
                             [](const PyScenario& s) {
                               std::vector<std::string> r;
                               for (const auto& a : s.sc->agents()) r.emplace_back(a.motion.name());
                               return r;
                             })
      .def_property_readonly(
          "num_actions",
          [](const PyScenario& s) {
            std::vector<std::int64_t> r;
            for (const auto& a : s.sc->agents()) r.push_back(static_cast<std::int64_t>(a.motion.moves().size() + 1));
            return vector_array(r);
          },
          "int64 array (num_agents,): 5 (4-connected) or 9 (8-connected); actions are 0 .. num_actions - 1.")
      .def_property_readonly(
          "blocked",
          [](const PyScenario& s) {
            const Grid& g = s.sc->grid();
            py::array_t<bool> out({static_cast<py::ssize_t>(g.height()), static_cast<py::ssize_t>(g.width())});
            auto v = out.mutable_unchecked<2>();
            for (std::int64_t y = 0; y < g.height(); ++y) {
              for (std::int64_t x = 0; x < g.width(); ++x) v(y, x) = !g.is_free(Coord{x, y});
            }
            return out;
          },
          "bool array (height, width): True on blocked cells, indexed [y, x].")
      .def_property_readonly("observation_length", [](const PyScenario& s) { return layout_of(*s.sc).length(); })
      .def_property_readonly("neighbour_slots", [](const PyScenario& s) { return layout_of(*s.sc).slots; })
      .def(
          "to_json", [](const PyScenario& s) { return json_to_python(scenario_to_json(*s.sc)); },
          "The scenario as pshield-scenario/1 JSON (a dict), every field explicit.")
      .def("__repr__", [](const PyScenario& s) {
        return "<pshield.Scenario '" + escape_control(s.sc->name()) + "': " + std::to_string(s.sc->agents().size()) +
               " agents on " + std::to_string(s.sc->grid().width()) + " x " + std::to_string(s.sc->grid().height()) +
               ">";
      });

  m.def(
      "load_scenario",
      [](const std::filesystem::path& path, const std::optional<std::vector<std::filesystem::path>>& map_path) {
        const MapSearchPath search = search_path(map_path);
        py::gil_scoped_release release;
        return wrap(load_scenario(path, search));
      },
      py::arg("path"), py::arg("map_path") = py::none());
  m.def(
      "parse_scenario",
      [](const std::string& text, const std::string& name, const std::filesystem::path& base_dir,
         const std::optional<std::vector<std::filesystem::path>>& map_path) {
        return wrap(parse_scenario(text, name, base_dir, search_path(map_path)));
      },
      py::arg("text"), py::arg("name"), py::arg("base_dir"), py::arg("map_path") = py::none());

  m.def("_shield_filter", [](PyScenario& s, const py::handle& positions, const py::handle& actions,
                             const py::handle& coins, const py::handle& on_grid) {
    const Scenario& sc = *s.sc;
    const Shield& shield = *s.get_shield();
    const JointState st = state_from(sc, positions, coins, on_grid);
    const std::vector<Action> a = actions_from(sc, actions, nullptr);
    ObservationBuffer buf;
    std::vector<std::int64_t> out(a.size());
    std::vector<std::uint8_t> safe(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (st.on_grid[i] == 0) {
        out[i] = 0;
        safe[i] = 1;
        continue;
      }
      const Observation o = shield.observe(i, st, buf);
      safe[i] = shield.is_safe(o, a[i]) ? 1 : 0;
      out[i] = static_cast<std::int64_t>(deployed_action(shield, o, a[i]));
    }
    return py::make_tuple(vector_array(out), bool_array(safe));
  });
  m.def("_shield_allowed",
        [](PyScenario& s, const py::handle& positions, const py::handle& coins, const py::handle& on_grid) {
          const Scenario& sc = *s.sc;
          const Shield& shield = *s.get_shield();
          const JointState st = state_from(sc, positions, coins, on_grid);
          ObservationBuffer buf;
          py::array_t<bool> out({static_cast<py::ssize_t>(sc.agents().size()), static_cast<py::ssize_t>(kActionCount)});
          auto v = out.mutable_unchecked<2>();
          for (std::size_t i = 0; i < sc.agents().size(); ++i) {
            const ActionMask mask = st.on_grid[i] == 0 ? ActionMask{1} : shield.allowed(shield.observe(i, st, buf));
            for (std::size_t a = 0; a < kActionCount; ++a) {
              v(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(a)) = ((mask >> a) & 1U) != 0;
            }
          }
          return out;
        });

  py::class_<EnvCore>(m, "_EnvCore")
      .def(py::init<PyScenario&>())
      .def("reset", &EnvCore::reset)
      .def("observations", &EnvCore::observations)
      .def("active", &EnvCore::active)
      .def("step", &EnvCore::step)
      .def_property_readonly("t", &EnvCore::t)
      .def("positions", &EnvCore::positions)
      .def("coins", &EnvCore::coins)
      .def("on_grid", &EnvCore::on_grid);

  py::class_<PolicyCore>(m, "_PolicyCore")
      .def(py::init<PyScenario&, const std::string&, std::uint64_t, int, int, bool, bool, const std::string&,
                    const std::string&, const std::string&, bool, const std::optional<std::string>&, int>(),
           py::arg("scenario"), py::arg("method"), py::arg("seed"), py::arg("k_stat"), py::arg("k_dyna"),
           py::arg("exact"), py::arg("protocol"), py::arg("protocol_kind"), py::arg("r_shield"), py::arg("pretrain"),
           py::arg("with_obstacles"), py::arg("policy_file"), py::arg("threads"))
      .def("reset", &PolicyCore::reset)
      .def("act", &PolicyCore::act)
      .def("run_episode", &PolicyCore::run_episode)
      .def_property_readonly("shielded", &PolicyCore::shielded)
      .def_property_readonly("name", &PolicyCore::name)
      .def_property_readonly("pretrain_seconds", &PolicyCore::pretrain_seconds);

  m.def("_certify", &certify_py);
  m.def("_check_certificate", &check_certificate_py);

  py::class_<Rng>(m, "Rng", "models/rng.hpp's xoshiro256** generator: the same seed, the same draws.")
      .def(py::init<std::uint64_t>(), py::arg("seed"))
      .def("below",
           [](Rng& r, std::uint64_t n) {
             if (n < 1 || n >= (std::uint64_t{1} << 32)) bad("below: n must be in [1, 2^32)");
             return r.below(n);
           })
      .def("unit", &Rng::unit)
      .def(
          "integers",
          [](Rng& r, std::int64_t low, std::int64_t high, std::size_t count) {
            if (high <= low || static_cast<std::uint64_t>(high - low) >= (std::uint64_t{1} << 32)) {
              bad("integers: need low < high, high - low < 2^32");
            }
            IntArray out(static_cast<py::ssize_t>(count));
            auto* d = out.mutable_data();
            for (std::size_t i = 0; i < count; ++i) {
              d[i] = low + static_cast<std::int64_t>(r.below(static_cast<std::size_t>(high - low)));
            }
            return out;
          },
          "count draws uniform in [low, high), as an int64 array.");
  m.def("stream_seed", [](std::uint64_t seed, std::uint64_t k) { return stream_seed(seed, k); });
  m.attr("VERSION") = PSHIELD_VERSION_STRING;
  m.attr("ACTIONS") =
      py::make_tuple("stay", "up", "down", "left", "right", "up_left", "up_right", "down_left", "down_right");
}
