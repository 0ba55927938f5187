#include "pshield/verify/optimal.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>

#include "pshield/verify/exhaustive.hpp"

namespace pshield {
namespace {

constexpr std::uint32_t kNoParent = UINT32_MAX;
constexpr std::int32_t kUnreachable = INT32_MAX;

// What an agent's action does to it, as far as T cares: a move to a target,
// or an attempted move into a wall or a hazard (it stays, with a penalty).
// Two actions with the same outcome lead to the same successors.
struct Choice {
  enum class Kind : std::uint8_t { move, obstacle, hazard };
  Kind kind = Kind::move;
  Cell target = 0;
  Action action = Action::stay;
};

struct Node {
  std::uint64_t key = 0;
  std::uint32_t parent = kNoParent;
  std::int32_t steps = 0;
  double value = 0;  // makespan: unused; A*: cost so far; layers: return so far
};

struct LimitHit {};

// Joint state index -> node: open addressing with linear probing, far
// faster here than std::unordered_map (the search is mostly lookups).
class NodeIndex {
 public:
  static constexpr std::uint64_t kEmpty = UINT64_MAX;  // never a state index (the space is < 1.8e19)

  void clear() {
    keys_.assign(16, kEmpty);
    values_.assign(16, 0);
    size_ = 0;
  }
  [[nodiscard]] std::optional<std::uint32_t> find(std::uint64_t key) const {
    for (std::size_t at = slot(key);; at = (at + 1) & (keys_.size() - 1)) {
      if (keys_[at] == key) return values_[at];
      if (keys_[at] == kEmpty) return std::nullopt;
    }
  }
  void insert(std::uint64_t key, std::uint32_t value) {
    if (2 * (size_ + 1) > keys_.size()) grow();
    std::size_t at = slot(key);
    while (keys_[at] != kEmpty) at = (at + 1) & (keys_.size() - 1);
    keys_[at] = key;
    values_[at] = value;
    ++size_;
  }

 private:
  [[nodiscard]] std::size_t slot(std::uint64_t key) const {
    std::uint64_t z = key + 0x9e3779b97f4a7c15ULL;  // splitmix64
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<std::size_t>(z ^ (z >> 31)) & (keys_.size() - 1);
  }
  void grow() {
    std::vector<std::uint64_t> keys(keys_.size() * 2, kEmpty);
    std::vector<std::uint32_t> values(keys.size(), 0);
    keys.swap(keys_);
    values.swap(values_);
    size_ = 0;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      if (keys[k] != kEmpty) insert(keys[k], values[k]);
    }
  }

  std::vector<std::uint64_t> keys_ = std::vector<std::uint64_t>(16, kEmpty);
  std::vector<std::uint32_t> values_ = std::vector<std::uint32_t>(16, 0);
  std::size_t size_ = 0;
};

class Search {
 public:
  Search(const Scenario& sc, const AllowedActions& allowed, const OptimalOptions& options)
      : sc_(sc), allowed_(allowed), opt_(options), codec_(sc), n_(sc.agents().size()), s0_(initial_state(sc)) {
    const Grid& g = sc.grid();
    targets_.resize(n_);
    dist_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      const AgentSpec& a = sc.agents()[i];
      if (const auto* goal = std::get_if<GoalTask>(&a.task)) {
        targets_[i].push_back(goal->goal);
      } else {
        for (std::size_t c = 0; c < sc.coins().size(); ++c) {
          if (!coin_is_hazard_for(sc, i, c)) targets_[i].push_back(static_cast<Cell>(c));
        }
      }
      // Moves are reversible, so distances from the target are distances to it.
      for (Cell t : targets_[i]) {
        const Cell cell = std::holds_alternative<GoalTask>(a.task) ? t : sc.coins()[t].cell;
        dist_[i].push_back(bfs_distances(g, a.motion, cell));
      }
    }
    group_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      const auto* ti = std::get_if<CoinTask>(&sc.agents()[i].task);
      for (std::size_t j = 0; j < n_ && ti != nullptr; ++j) {
        const auto* tj = std::get_if<CoinTask>(&sc.agents()[j].task);
        if (tj != nullptr && tj->colour == ti->colour) group_[i].push_back(j);
      }
    }
    tour_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) tour_[i] = tours(i);
    const Rewards& r = sc.rewards();
    nonnegative_costs_ = r.step <= 0 && r.collision <= 0 && r.obstacle <= 0 && r.wrong_coin <= 0;
  }

  OptimalResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    OptimalResult res;
    if (codec_.space() >= 1.8e19L) {
      res.status = OptimalStatus::limit_hit;
      res.limit_reason = "the joint state space does not fit a 64-bit index; use fewer agents or a smaller map";
      return res;
    }
    try {
      res.fastest = fastest();
      res.best_return = best_return(res.fastest.has_value());
    } catch (const LimitHit&) {
      res.status = OptimalStatus::limit_hit;
      res.limit_reason = "more than " + std::to_string(opt_.max_states) +
                         " search nodes (--max-states); raise it (about 100 bytes each) or use a smaller scenario";
    }
    res.states_explored = explored_;
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }

 private:
  [[nodiscard]] bool active(const JointState& s, std::size_t i) const {
    return s.on_grid[i] != 0 && !agent_done(sc_, s, i);
  }
  [[nodiscard]] bool all_done(const JointState& s) const {
    for (std::size_t i = 0; i < n_; ++i) {
      if (active(s, i)) return false;
    }
    return true;
  }

  static constexpr std::size_t kMaxTourTargets = 12;

  // tour[S][k]: the fewest steps, on the static map, from target k through
  // every target of the set S (a bit per target); kUnreachable when some is
  // out of reach. Empty beyond kMaxTourTargets targets.
  [[nodiscard]] std::vector<std::vector<std::int32_t>> tours(std::size_t i) const {
    const std::size_t m = targets_[i].size();
    if (m > kMaxTourTargets) return {};
    const Cell* cells = targets_[i].data();
    auto cell_of = [&](std::size_t k) {
      return std::holds_alternative<GoalTask>(sc_.agents()[i].task) ? cells[k] : sc_.coins()[cells[k]].cell;
    };
    std::vector<std::vector<std::int32_t>> tour(std::size_t{1} << m, std::vector<std::int32_t>(m, kUnreachable));
    for (std::size_t k = 0; k < m; ++k) tour[0][k] = 0;
    for (std::size_t set = 1; set < tour.size(); ++set) {
      for (std::size_t k = 0; k < m; ++k) {
        if ((set >> k) & 1U) continue;
        for (std::size_t l = 0; l < m; ++l) {
          if (((set >> l) & 1U) == 0) continue;
          const std::int32_t d = dist_[i][l][cell_of(k)];
          const std::int32_t rest = tour[set & ~(std::size_t{1} << l)][l];
          if (d >= 0 && rest != kUnreachable) tour[set][k] = std::min(tour[set][k], d + rest);
        }
      }
    }
    return tour;
  }

  // A lower bound on the steps agent i still needs: its shortest tour on the
  // static map through its goal or the own coins left (the largest distance
  // to one of them beyond kMaxTourTargets). It is agent i's exact cost to go
  // alone, so it drops by at most one per step (consistent). kUnreachable
  // when the static map already rules the task out.
  [[nodiscard]] std::int32_t lower_bound(const JointState& s, std::size_t i) const {
    if (!active(s, i)) return 0;
    const bool goal = std::holds_alternative<GoalTask>(sc_.agents()[i].task);
    std::size_t left = 0;
    for (std::size_t k = 0; k < targets_[i].size(); ++k) {
      if (goal || s.coin_present[targets_[i][k]] != 0) left |= std::size_t{1} << k;
    }
    const Cell p = s.positions[i];
    if (group_[i].size() > 1) {
      // Agents of one colour share its coins, and all stay active until the
      // last is taken: the farthest coin from its nearest collector.
      std::int32_t lb = 0;
      for (std::size_t k = 0; k < targets_[i].size(); ++k) {
        if (((left >> k) & 1U) == 0) continue;
        std::int32_t nearest = kUnreachable;
        for (std::size_t j : group_[i]) {
          const std::int32_t d = dist_[j][k][s.positions[j]];
          if (d >= 0) nearest = std::min(nearest, d);
        }
        lb = std::max(lb, nearest);
      }
      return lb;
    }
    if (!tour_[i].empty()) {
      std::int32_t lb = kUnreachable;
      for (std::size_t k = 0; k < targets_[i].size(); ++k) {
        if (((left >> k) & 1U) == 0) continue;
        const std::int32_t d = dist_[i][k][p];
        const std::int32_t rest = tour_[i][left & ~(std::size_t{1} << k)][k];
        if (d >= 0 && rest != kUnreachable) lb = std::min(lb, d + rest);
      }
      return lb;
    }
    std::int32_t lb = 0;
    for (std::size_t k = 0; k < targets_[i].size(); ++k) {
      if (((left >> k) & 1U) == 0) continue;
      const std::int32_t d = dist_[i][k][p];
      if (d < 0) return kUnreachable;
      lb = std::max(lb, d);
    }
    return lb;
  }
  [[nodiscard]] std::int32_t makespan_bound(const JointState& s) const {
    std::int32_t h = 0;
    for (std::size_t i = 0; i < n_; ++i) h = std::max(h, lower_bound(s, i));
    return h;
  }
  // Every active agent pays -step per step until it is done.
  [[nodiscard]] double cost_bound(const JointState& s) const {
    const double per_step = std::max(0.0, -sc_.rewards().step);
    double h = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      const std::int32_t lb = lower_bound(s, i);
      if (lb == kUnreachable) return std::numeric_limits<double>::infinity();
      h += per_step * lb;
    }
    return h;
  }

  // The goal and coin rewards collected since the start: the potential that
  // turns the return into non-negative edge costs.
  [[nodiscard]] double potential(const JointState& s) const {
    const Rewards& r = sc_.rewards();
    double phi = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      if (const auto* g = std::get_if<GoalTask>(&sc_.agents()[i].task)) {
        if (s.positions[i] == g->goal && s0_.positions[i] != g->goal) phi += r.goal;
      }
    }
    for (std::size_t c = 0; c < sc_.coins().size(); ++c) {
      if (s.coin_present[c] == 0) phi += r.coin;
    }
    return phi;
  }
  // The largest potential any state can have.
  [[nodiscard]] double potential_bound() const {
    const Rewards& r = sc_.rewards();
    double phi = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      if (const auto* g = std::get_if<GoalTask>(&sc_.agents()[i].task)) {
        if (s0_.positions[i] != g->goal) phi += std::max(0.0, r.goal);
      }
    }
    return phi + std::max(0.0, r.coin) * static_cast<double>(sc_.coins().size());
  }

  void choices_of(const JointState& s) {
    const Grid& g = sc_.grid();
    choices_.resize(n_);
    active_now_.assign(n_, 0);
    for (std::size_t i = 0; i < n_; ++i) {
      auto& out = choices_[i];
      out.clear();
      out.push_back({Choice::Kind::move, s.positions[i], Action::stay});
      if (!active(s, i)) continue;
      active_now_[i] = 1;
      const AgentSpec& a = sc_.agents()[i];
      const ActionMask mask = allowed_(i, s);
      for (Action m : a.motion.moves()) {
        if ((mask & (ActionMask{1} << static_cast<int>(m))) == 0) continue;
        Choice c{Choice::Kind::move, s.positions[i], m};
        if (const auto t = a.motion.step(g, s.positions[i], m); !t) {
          c.kind = Choice::Kind::obstacle;
        } else if (is_hazard_for(sc_, i, *t, s.coin_present)) {
          c.kind = Choice::Kind::hazard;
        } else {
          c.target = *t;
        }
        const bool seen = std::any_of(out.begin(), out.end(), [&](const Choice& o) {
          return o.kind == c.kind && (c.kind != Choice::Kind::move || o.target == c.target);
        });
        if (!seen) out.push_back(c);
      }
    }
  }

  // Calls emit(next, reward, actions) for every joint choice from s (the
  // caller deduplicates successors). A joint move with no conflict and no
  // attempted unsafe move is applied directly; any other goes through T.
  template <typename Emit>
  void successors(const JointState& s, Emit&& emit) {
    choices_of(s);
    pick_.assign(n_, 0);
    actions_.assign(n_, Action::stay);
    const Rewards& r = sc_.rewards();
    for (;;) {
      bool clean = true;
      for (std::size_t i = 0; i < n_ && clean; ++i) {
        const Choice& ci = choices_[i][pick_[i]];
        actions_[i] = ci.action;
        if (ci.kind != Choice::Kind::move) clean = false;
      }
      for (std::size_t i = 0; i < n_ && clean; ++i) {
        if (s.on_grid[i] == 0) continue;
        const Cell ti = choices_[i][pick_[i]].target;
        for (std::size_t j = i + 1; j < n_ && clean; ++j) {
          if (s.on_grid[j] == 0) continue;
          const Cell tj = choices_[j][pick_[j]].target;
          if (ti == tj || (ti == s.positions[j] && tj == s.positions[i] && ti != s.positions[i])) clean = false;
        }
      }
      if (clean) {
        next_ = s;
        double reward = 0;
        for (std::size_t i = 0; i < n_; ++i) {
          if (active_now_[i] == 0) continue;
          const Cell t = choices_[i][pick_[i]].target;
          next_.positions[i] = t;
          reward += r.step;
          if (const auto* g = std::get_if<GoalTask>(&sc_.agents()[i].task)) {
            if (t == g->goal) reward += r.goal;
          } else if (const auto c = sc_.coin_at(t);
                     c && next_.coin_present[*c] != 0 && !coin_is_hazard_for(sc_, i, *c)) {
            next_.coin_present[*c] = 0;
            reward += r.coin;
          }
        }
        if (codec_.vanish()) {
          for (std::size_t i = 0; i < n_; ++i) {
            if (next_.on_grid[i] != 0 && agent_done(sc_, next_, i)) next_.on_grid[i] = 0;
          }
        }
        emit(next_, reward, actions_);
      } else {
        StepResult sr = step(sc_, s, actions_);
        double reward = 0;
        for (double x : sr.rewards) reward += x;
        emit(sr.next, reward, actions_);
      }
      std::size_t k = 0;
      while (k < n_ && ++pick_[k] == choices_[k].size()) pick_[k++] = 0;
      if (k == n_) break;
    }
  }

  std::uint32_t add_node(std::uint64_t key, std::uint32_t parent, std::int32_t steps, double value,
                         std::span<const Action> actions) {
    if (nodes_.size() >= opt_.max_states || nodes_.size() >= kNoParent) throw LimitHit{};
    ++explored_;
    nodes_.push_back({key, parent, steps, value});
    actions_of_.insert(actions_of_.end(), actions.begin(), actions.end());
    return static_cast<std::uint32_t>(nodes_.size() - 1);
  }
  void reset_nodes() {
    nodes_.clear();
    actions_of_.clear();
    nodes_.shrink_to_fit();
    actions_of_.shrink_to_fit();
  }

  // The plan ending at node v, replayed through T from the start.
  JointPlan plan_to(std::uint32_t v) const {
    std::vector<std::uint32_t> chain;
    for (std::uint32_t u = v; u != kNoParent; u = nodes_[u].parent) chain.push_back(u);
    std::reverse(chain.begin(), chain.end());
    JointPlan plan;
    plan.states.push_back(s0_);
    JointState decoded;
    for (std::size_t k = 1; k < chain.size(); ++k) {
      const auto* a = actions_of_.data() + static_cast<std::size_t>(chain[k]) * n_;
      std::vector<Action> acts(a, a + n_);
      StepResult sr = step(sc_, plan.states.back(), acts);
      for (double x : sr.rewards) plan.total_return += x;
      codec_.decode(nodes_[chain[k]].key, decoded);
      if (!(decoded == sr.next)) throw std::logic_error("pshield optimal: a plan does not replay through T");
      plan.states.push_back(std::move(sr.next));
      plan.actions.push_back(std::move(acts));
    }
    plan.finished = all_done(plan.states.back());
    return plan;
  }

  // Minimum makespan: A* with unit step costs and the largest per-agent
  // lower bound (consistent, so the first finished state popped is optimal).
  std::optional<JointPlan> fastest() {
    reset_nodes();
    NodeIndex index;
    struct Entry {
      std::int32_t f, g;
      std::uint32_t node;
      bool operator<(const Entry& o) const { return f != o.f ? f > o.f : g < o.g; }  // deepest first on ties
    };
    std::priority_queue<Entry> open;
    const std::vector<Action> none(n_, Action::stay);
    if (makespan_bound(s0_) == kUnreachable) return std::nullopt;
    const std::uint64_t k0 = codec_.encode(s0_);
    index.insert(k0, add_node(k0, kNoParent, 0, 0, none));
    open.push({makespan_bound(s0_), 0, 0});
    std::vector<std::uint8_t> closed;
    JointState s;
    while (!open.empty()) {
      const Entry e = open.top();
      open.pop();
      if (e.node < closed.size() && closed[e.node] != 0) continue;
      if (closed.size() <= e.node) closed.resize(nodes_.size(), 0);
      closed[e.node] = 1;
      codec_.decode(nodes_[e.node].key, s);
      if (all_done(s)) return plan_to(e.node);
      const std::int32_t g = e.g + 1;
      successors(s, [&](const JointState& next, double, std::span<const Action> acts) {
        const std::uint64_t key = codec_.encode(next);
        if (const auto it = index.find(key)) {
          if (nodes_[*it].steps <= g || (*it < closed.size() && closed[*it] != 0)) return;
          nodes_[*it].steps = g;
          nodes_[*it].parent = e.node;
          std::copy(acts.begin(), acts.end(), actions_of_.begin() + static_cast<std::ptrdiff_t>(*it * n_));
          open.push({g + makespan_bound(next), g, *it});
          return;
        }
        const std::int32_t h = makespan_bound(next);
        if (h == kUnreachable) return;
        const std::uint32_t v = add_node(key, e.node, g, 0, acts);
        index.insert(key, v);
        open.push({g + h, g, v});
      });
    }
    return std::nullopt;
  }

  std::optional<JointPlan> best_return(bool finishable) {
    if (finishable && nonnegative_costs_) {
      if (auto p = best_finishing(); p) return p;
    }
    return best_by_layers();
  }

  // The cheapest finishing plan: A* on cost = potential gained - reward
  // (non-negative here), ties to fewer steps. It is the best-return plan when
  // it fits max_steps and no unfinished episode can beat it: one of those
  // keeps an agent active for all max_steps steps.
  std::optional<JointPlan> best_finishing() {
    reset_nodes();
    NodeIndex index;
    struct Entry {
      double f;
      std::int32_t steps;
      std::uint32_t node;
      bool operator<(const Entry& o) const { return f != o.f ? f > o.f : steps > o.steps; }
    };
    std::priority_queue<Entry> open;
    const std::vector<Action> none(n_, Action::stay);
    const std::uint64_t k0 = codec_.encode(s0_);
    index.insert(k0, add_node(k0, kNoParent, 0, 0, none));
    open.push({cost_bound(s0_), 0, 0});
    std::vector<std::uint8_t> closed;
    JointState s;
    std::optional<std::uint32_t> found;
    while (!open.empty()) {
      const Entry e = open.top();
      open.pop();
      if (e.node < closed.size() && closed[e.node] != 0) continue;
      if (closed.size() <= e.node) closed.resize(nodes_.size(), 0);
      closed[e.node] = 1;
      codec_.decode(nodes_[e.node].key, s);
      if (all_done(s)) {
        found = e.node;
        break;
      }
      const double phi = potential(s);
      const Node from = nodes_[e.node];
      successors(s, [&](const JointState& next, double reward, std::span<const Action> acts) {
        const double cost = from.value + std::max(0.0, potential(next) - phi - reward);
        const std::int32_t steps = from.steps + 1;
        const std::uint64_t key = codec_.encode(next);
        if (const auto it = index.find(key)) {
          Node& old = nodes_[*it];
          if (old.value < cost || (old.value == cost && old.steps <= steps)) return;
          if (*it < closed.size() && closed[*it] != 0) return;
          old.value = cost;
          old.steps = steps;
          old.parent = e.node;
          std::copy(acts.begin(), acts.end(), actions_of_.begin() + static_cast<std::ptrdiff_t>(*it * n_));
          open.push({cost + cost_bound(next), steps, *it});
          return;
        }
        const double h = cost_bound(next);
        if (std::isinf(h)) return;
        const std::uint32_t v = add_node(key, e.node, steps, cost, acts);
        index.insert(key, v);
        open.push({cost + h, steps, v});
      });
    }
    if (!found) return std::nullopt;
    JointPlan plan = plan_to(*found);
    const int max_steps = sc_.episode().max_steps;
    if (plan.steps() > max_steps) return std::nullopt;
    const double unfinished_bound = potential_bound() + sc_.rewards().step * max_steps;
    if (plan.total_return < unfinished_bound) return std::nullopt;
    return plan;
  }

  // Exact: the best return over every episode of at most max_steps steps, by
  // layers of (state, time); an episode ends when all are done or at
  // max_steps.
  std::optional<JointPlan> best_by_layers() {
    reset_nodes();
    const int max_steps = sc_.episode().max_steps;
    const std::vector<Action> none(n_, Action::stay);
    std::vector<std::uint32_t> layer{add_node(codec_.encode(s0_), kNoParent, 0, 0, none)};
    NodeIndex next_index;
    std::optional<std::uint32_t> best;
    auto better = [&](std::uint32_t a, std::optional<std::uint32_t> b) {
      return !b || nodes_[a].value > nodes_[*b].value ||
             (nodes_[a].value == nodes_[*b].value && nodes_[a].steps < nodes_[*b].steps);
    };
    JointState s;
    for (int t = 0; !layer.empty(); ++t) {
      std::vector<std::uint32_t> next_layer;
      next_index.clear();
      for (std::uint32_t u : layer) {
        codec_.decode(nodes_[u].key, s);
        if (all_done(s) || t == max_steps) {
          if (better(u, best)) best = u;
          continue;
        }
        const double value = nodes_[u].value;
        successors(s, [&](const JointState& next, double reward, std::span<const Action> acts) {
          const std::uint64_t key = codec_.encode(next);
          const double v = value + reward;
          if (const auto it = next_index.find(key)) {
            Node& old = nodes_[*it];
            if (old.value >= v) return;
            old.value = v;
            old.parent = u;
            std::copy(acts.begin(), acts.end(), actions_of_.begin() + static_cast<std::ptrdiff_t>(*it * n_));
            return;
          }
          const std::uint32_t w = add_node(key, u, t + 1, v, acts);
          next_index.insert(key, w);
          next_layer.push_back(w);
        });
      }
      layer = std::move(next_layer);
    }
    return plan_to(*best);
  }

  const Scenario& sc_;
  const AllowedActions& allowed_;
  OptimalOptions opt_;
  detail::StateCodec codec_;
  std::size_t n_;
  JointState s0_;
  bool nonnegative_costs_ = true;
  std::vector<std::vector<Cell>> targets_;                    // per agent: its goal cell, or its coins' indices
  std::vector<std::vector<std::vector<std::int32_t>>> dist_;  // per agent and target: BFS distances
  std::vector<std::vector<std::vector<std::int32_t>>> tour_;  // per agent: tours(i)
  std::vector<std::vector<std::size_t>> group_;               // per coin agent: the agents of its colour
  std::vector<Node> nodes_;
  std::vector<Action> actions_of_;  // n per node: the joint action that reached it
  std::uint64_t explored_ = 0;
  // successors() scratch
  std::vector<std::vector<Choice>> choices_;
  std::vector<std::size_t> pick_;
  std::vector<std::uint8_t> active_now_;
  std::vector<Action> actions_;
  JointState next_;
};

}  // namespace

OptimalResult solve_optimal(const Scenario& scenario, const AllowedActions& allowed, const OptimalOptions& options) {
  return Search(scenario, allowed, options).run();
}

OptimalResult solve_optimal(const Shield& shield, const OptimalOptions& options) {
  const Scenario& sc = shield.scenario();
  ObservationBuffer buf;
  const AllowedActions allowed = [&](std::size_t i, const JointState& s) -> ActionMask {
    const AgentSpec& a = sc.agents()[i];
    if (a.shielded) return shield.allowed(shield.observe(i, s, buf));
    ActionMask m = 1;  // stay
    for (Action mv : a.motion.moves()) m = static_cast<ActionMask>(m | (ActionMask{1} << static_cast<int>(mv)));
    return m;
  };
  return solve_optimal(sc, allowed, options);
}

}  // namespace pshield
