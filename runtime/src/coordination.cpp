#include "pshield/runtime/coordination.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <unordered_map>
#include <vector>

namespace pshield {

std::uint64_t priority_rank(std::string_view name, std::uint64_t epoch) noexcept {
  std::uint64_t h = 0xCBF29CE484222325ULL;  // FNV-1a offset basis
  for (const char ch : name) {
    h ^= static_cast<unsigned char>(ch);
    h *= 0x100000001B3ULL;
  }
  return stream_seed(h, epoch);
}

std::vector<std::uint8_t> passage_cells(const Grid& grid, const PassageSettings& settings) {
  if (settings.width < 0 || settings.open_width < 0 || settings.radius < 0 || settings.open_cells < 0) {
    throw std::invalid_argument("passage_cells: a negative setting");
  }
  const std::int64_t w = grid.width();
  const std::int64_t h = grid.height();
  // The free runs through each cell, along its row (rows) or its column.
  auto runs = [&](bool rows) {
    std::vector<std::int64_t> out(grid.cell_count(), 0);
    const std::int64_t lines = rows ? h : w;
    const std::int64_t length = rows ? w : h;
    auto at = [&](std::int64_t line, std::int64_t k) { return rows ? Coord{k, line} : Coord{line, k}; };
    for (std::int64_t line = 0; line < lines; ++line) {
      for (std::int64_t k = 0; k < length;) {
        std::int64_t end = k;
        while (end < length && grid.is_free(at(line, end))) ++end;
        for (std::int64_t j = k; j < end; ++j) out[grid.index(at(line, j))] = end - k;
        k = std::max(end, k + 1);
      }
    }
    return out;
  };
  const std::vector<std::int64_t> row_run = runs(true);
  const std::vector<std::int64_t> col_run = runs(false);
  auto width_of = [&](Cell c) { return std::min(row_run[c], col_run[c]); };
  // Summed-area table of the open cells: sums over windows in O(1).
  const auto stride = static_cast<std::size_t>(w + 1);
  std::vector<std::int64_t> sums(stride * static_cast<std::size_t>(h + 1), 0);
  auto sum_at = [&](std::int64_t x, std::int64_t y) -> std::int64_t& {
    return sums[static_cast<std::size_t>(y) * stride + static_cast<std::size_t>(x)];
  };
  for (std::int64_t y = 0; y < h; ++y) {
    for (std::int64_t x = 0; x < w; ++x) {
      const Cell c = grid.index({x, y});
      const std::int64_t open = grid.is_free(c) && width_of(c) >= settings.open_width ? 1 : 0;
      sum_at(x + 1, y + 1) = sum_at(x, y + 1) + sum_at(x + 1, y) - sum_at(x, y) + open;
    }
  }
  std::vector<std::uint8_t> out(grid.cell_count(), 0);
  const std::int64_t r = settings.radius;
  for (std::int64_t y = 0; y < h; ++y) {
    for (std::int64_t x = 0; x < w; ++x) {
      const Cell c = grid.index({x, y});
      if (!grid.is_free(c) || width_of(c) > settings.width) continue;
      const std::int64_t x0 = std::max<std::int64_t>(0, x - r);
      const std::int64_t x1 = std::min<std::int64_t>(w, x + r + 1);
      const std::int64_t y0 = std::max<std::int64_t>(0, y - r);
      const std::int64_t y1 = std::min<std::int64_t>(h, y + r + 1);
      const std::int64_t open = sum_at(x1, y1) - sum_at(x0, y1) - sum_at(x1, y0) + sum_at(x0, y0);
      out[c] = open >= settings.open_cells ? 1 : 0;
    }
  }
  return out;
}

namespace {

// A square window of the map around a cell, and breadth-first distances
// inside it under a motion model: what the movers' drift fields and their
// trails' destinations are computed over.
struct Window {
  Coord origin{0, 0};  // the top-left cell
  std::int64_t side = 0;
  [[nodiscard]] static Window around(Coord p, int radius) {
    return {{p.x - radius, p.y - radius}, 2 * static_cast<std::int64_t>(radius) + 1};
  }
  [[nodiscard]] bool inside(Coord c) const {
    return c.x >= origin.x && c.y >= origin.y && c.x < origin.x + side && c.y < origin.y + side;
  }
  [[nodiscard]] std::size_t slot(Coord c) const {
    return static_cast<std::size_t>((c.y - origin.y) * side + (c.x - origin.x));
  }
  [[nodiscard]] std::size_t size() const { return static_cast<std::size_t>(side * side); }
  // Distances by slot from `start` (-1: not reached inside the window);
  // visit(c) is called on each reached cell, in breadth-first order.
  template <class Visit>
  [[nodiscard]] std::vector<std::int32_t> distances(const Grid& g, const MotionModel& m, Coord start,
                                                    const Visit& visit) const {
    std::vector<std::int32_t> d(size(), -1);
    if (!inside(start)) return d;
    std::vector<Coord> queue{start};
    d[slot(start)] = 0;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const Coord c = queue[head];
      visit(c);
      for (Action b : m.moves()) {
        const auto t = m.step(g, g.index(c), b);
        if (!t) continue;
        const Coord q = g.coord(*t);
        if (!inside(q) || d[slot(q)] >= 0) continue;
        d[slot(q)] = d[slot(c)] + 1;
        queue.push_back(q);
      }
    }
    return d;
  }
};

// The modelled world of one plan: the agent's cell and its neighbours' cells.
class Model {
 public:
  Model(const Shield& shield, const Observation& o, std::size_t observed, std::span<const Mover> movers,
        const ResponseSettings& settings)
      : shield_(shield),
        o_(o),
        observed_(observed),
        movers_(movers),
        sc_(shield.scenario()),
        g_(sc_.grid()),
        settings_(settings) {
    if (settings.drift_targets) {
      for (const Mover& mv : movers) fields_.push_back(drift_field(mv, settings.horizon + 6));
    }
    if (settings.infer_intent) {
      std::vector<Cell> cells;
      for (const Neighbour& n : o.neighbours) cells.push_back(n.cell);
      std::vector<Neighbour> buf;
      for (std::size_t k = 0; k < movers.size(); ++k) {
        intents_.push_back(intent(movers[k], settings.horizon + 6));
        Intent& in = intents_.back();
        if (!settings.intent_from_standing || movers[k].standing == 0 || !in.valid()) continue;
        // Seen standing: the moves its shield allows now are not where it goes.
        const Cell from = cells[movers[k].neighbour];
        const MotionModel& motion = sc_.agents()[o.neighbours[movers[k].neighbour].agent].motion;
        const Observation seen = mover_view(k, o.self, cells, true, buf);
        std::vector<Cell> free;
        for (const Intent::Option& op : in.options(g_, motion, from, movers[k].heading)) {
          if (shield_.is_safe(seen, op.move)) free.push_back(op.to);
        }
        for (const Cell to : free) in.drop(g_, motion, from, to);
      }
    }
  }

  // The agent's observation with itself on `self` and the neighbours on `cells`.
  // At t = 0 every neighbour counts (the shield that runs now); later only
  // the movers do: the lower-ranked neighbours are expected to make way.
  [[nodiscard]] Observation mine(int t, Cell self, std::span<const Cell> cells, std::vector<Neighbour>& buf) const {
    buf.clear();
    const AgentSpec& me = sc_.agents()[o_.agent];
    for (std::size_t n = 0; n < o_.neighbours.size(); ++n) {
      if (t > 0 ? !is_mover(n) : n >= observed_) continue;
      if (me.motion.distance(g_.coord(self), g_.coord(cells[n])) > me.sensing_range) continue;
      Neighbour nb = o_.neighbours[n];
      nb.cell = cells[n];
      buf.push_back(nb);
    }
    return Observation{o_.agent, self, buf, o_.coin_believed};
  }

  // Where mover k goes from `cells` with the agent on `self`, and whether
  // its shield refused the move only because of the agent.
  // Its heading is where it moved or tried to move: it persists from step to
  // step of the plan.
  struct MoverStep {
    Cell next;
    bool blocked_by_agent;
    Coord heading;
  };
  [[nodiscard]] MoverStep mover_step(std::size_t k, Cell self, std::span<const Cell> cells, Coord heading,
                                     std::vector<Neighbour>& buf) const {
    const Mover& mv = movers_[k];
    const Cell from = cells[mv.neighbour];
    const std::size_t j = o_.neighbours[mv.neighbour].agent;
    const AgentSpec& spec = sc_.agents()[j];
    const Coord p = g_.coord(from);
    const bool sees_agent = spec.motion.distance(p, g_.coord(self)) <= spec.sensing_range;
    auto observe = [&](bool with_agent) { return mover_view(k, self, cells, with_agent, buf); };
    // Whether the agent's cell alone makes j's shield refuse the move (even
    // if others hold it too: two agents flanking a cell each hold it).
    auto agent_alone_refuses = [&](Action b) {
      if (!sees_agent) return false;
      buf.clear();
      Neighbour me{};
      me.agent = o_.agent;
      me.cell = self;
      buf.push_back(me);
      return !shield_.is_safe(Observation{static_cast<std::uint32_t>(j), from, buf, o_.coin_believed}, b);
    };
    auto dir_to = [&](Cell c) {
      const Coord q = g_.coord(c);
      return Coord{q.x - p.x, q.y - p.y};
    };
    auto held_up = [&](Action b) {
      const bool any =
          settings_.blocked_by_any || (settings_.blocked_by_any_after > 0 && mv.held >= settings_.blocked_by_any_after);
      if (!any) return shield_.is_safe(observe(false), b);
      return agent_alone_refuses(b);
    };
    if (!intents_.empty() && intents_[k].valid()) {
      // Towards its possible destinations: the moves that stay on a shortest
      // path to most of them, in that order; it takes the first its shield
      // allows among those that serve at least intent_share as many as the best,
      // and otherwise stays, held up by the agent when the agent holds its
      // best move.
      const std::vector<Intent::Option>& options = intents_[k].options(g_, spec.motion, from, heading);
      if (options.empty()) return {from, false, heading};  // at the only destination left
      const std::size_t best = options.front().destinations;
      for (const Intent::Option& op : options) {
        if (static_cast<double>(op.destinations) < settings_.intent_share * static_cast<double>(best)) break;
        if (shield_.is_safe(observe(true), op.move)) return {op.to, false, dir_to(op.to)};
      }
      const Intent::Option& first = options.front();
      return {from, held_up(first.move), dir_to(first.to)};
    }
    if (!fields_.empty()) {
      // Down the drift field: the move that brings it closest to its far
      // cell (ties to the one nearest its heading), when its shield allows
      // it; otherwise it stays, held up by the agent when the agent alone
      // would refuse that move. (Trying its next-best moves as well measured
      // worse: docs/benchmarks.md.)
      const Field& f = fields_[k];
      const std::int32_t here = f.at(p);
      struct Candidate {
        std::int32_t d;
        std::int64_t turn;
        Action move;
        Cell to;
      };
      std::vector<Candidate> cands;
      if (here > 0) {
        for (Action b : spec.motion.moves()) {
          const auto c = spec.motion.step(g_, from, b);
          if (!c) continue;
          const std::int32_t d = f.at(g_.coord(*c));
          if (d < 0 || d >= here) continue;
          const Coord dir = dir_to(*c);
          cands.push_back({d, std::abs(dir.x - heading.x) + std::abs(dir.y - heading.y), b, *c});
        }
      }
      std::sort(cands.begin(), cands.end(),
                [](const Candidate& x, const Candidate& y) { return std::tie(x.d, x.turn) < std::tie(y.d, y.turn); });
      if (cands.empty()) return {from, false, heading};
      const Candidate& c = cands.front();
      if (shield_.is_safe(observe(true), c.move)) return {c.to, false, dir_to(c.to)};
      return {from, agent_alone_refuses(c.move), dir_to(c.to)};
    }
    Coord t{p.x + heading.x, p.y + heading.y};
    if (!g_.is_free(t) || (heading.x == 0 && heading.y == 0)) {
      // A wall ahead (or no heading): expect it to come towards the agent.
      const Coord me = g_.coord(self);
      const std::int64_t dx = me.x - p.x;
      const std::int64_t dy = me.y - p.y;
      auto sign = [](std::int64_t v) { return static_cast<std::int64_t>((v > 0) - (v < 0)); };
      const Coord along_x{p.x + sign(dx), p.y};
      const Coord along_y{p.x, p.y + sign(dy)};
      const bool x_first = std::abs(dx) >= std::abs(dy);
      const Coord first = x_first ? along_x : along_y;
      const Coord second = x_first ? along_y : along_x;
      t = g_.is_free(first) && first != p ? first : second;
      if (t == p || !g_.is_free(t)) return {from, false, heading};
    }
    const Coord dir{t.x - p.x, t.y - p.y};
    std::optional<Action> move;
    for (Action b : spec.motion.moves()) {
      if (spec.motion.step(g_, from, b) == g_.index(t)) move = b;
    }
    if (!move) return {from, false, heading};
    if (shield_.is_safe(observe(true), *move)) return {g_.index(t), false, dir};
    return {from, held_up(*move), dir};
  }

  // Mover k's observation with the agent on `self` (when it sees it and
  // with_agent) and the other neighbours on `cells`, within its range.
  [[nodiscard]] Observation mover_view(std::size_t k, Cell self, std::span<const Cell> cells, bool with_agent,
                                       std::vector<Neighbour>& buf) const {
    const Mover& mv = movers_[k];
    const Cell from = cells[mv.neighbour];
    const std::size_t j = o_.neighbours[mv.neighbour].agent;
    const AgentSpec& spec = sc_.agents()[j];
    const Coord p = g_.coord(from);
    buf.clear();
    if (with_agent && spec.motion.distance(p, g_.coord(self)) <= spec.sensing_range) {
      Neighbour me{};
      me.agent = o_.agent;
      me.cell = self;
      buf.push_back(me);
    }
    for (std::size_t n = 0; n < o_.neighbours.size(); ++n) {
      if (n == mv.neighbour || spec.motion.distance(p, g_.coord(cells[n])) > spec.sensing_range) continue;
      Neighbour nb = o_.neighbours[n];
      nb.cell = cells[n];
      buf.push_back(nb);
    }
    return Observation{static_cast<std::uint32_t>(j), from, buf, o_.coin_believed};
  }

  [[nodiscard]] std::size_t mover_count() const noexcept { return movers_.size(); }
  [[nodiscard]] bool is_mover(std::size_t n) const noexcept {
    return std::any_of(movers_.begin(), movers_.end(), [&](const Mover& m) { return m.neighbour == n; });
  }
  [[nodiscard]] std::size_t mover_neighbour(std::size_t k) const noexcept { return movers_[k].neighbour; }
  [[nodiscard]] Coord mover_heading(std::size_t k) const noexcept { return movers_[k].heading; }

 private:
  // A mover's possible destinations, read from its trail (infer_intent):
  // inside a square window around it, the free cells g with
  //   d(t_0, g) = (moves from t_0 to the mover's cell) + d(mover, g)
  // for the first trail cell t_0 from which the rest of the trail is a
  // shortest path (d: shortest-path distance inside the window under the
  // mover's motion model). Distances from a cell are computed once.
  class Intent {
   public:
    struct Option {
      std::size_t destinations;  // how many destinations the move stays on a shortest path to
      std::int64_t turn;         // how far it turns from the heading (ties: straight on first)
      Action move;
      Cell to;
    };
    Intent() = default;
    Intent(const Grid& g, const MotionModel& m, std::span<const Cell> trail, int radius) {
      if (trail.size() < 2) return;
      const Coord p = g.coord(trail.back());
      window_ = Window::around(p, radius);
      std::size_t first = 0;
      while (first < trail.size() && !window_.inside(g.coord(trail[first]))) ++first;
      const std::vector<std::int32_t>& here = distances(g, m, trail.back());
      for (; first + 1 < trail.size(); ++first) {
        const std::vector<std::int32_t>& from = distances(g, m, trail[first]);
        const auto moves = static_cast<std::int32_t>(trail.size() - 1 - first);
        if (from[window_.slot(p)] != moves) continue;  // a detour: a later start
        goal_.assign(here.size(), 0);
        for (std::size_t c = 0; c < here.size(); ++c) {
          if (here[c] >= 0 && from[c] == moves + here[c]) {
            goal_[c] = 1;
            ++count_;
          }
        }
        break;
      }
    }
    [[nodiscard]] bool valid() const noexcept { return count_ > 0; }
    // Drops the destinations to which the move from `at` to `to` stays on a
    // shortest path.
    void drop(const Grid& g, const MotionModel& m, Cell at, Cell to) {
      const std::vector<std::int32_t>& here = distances(g, m, at);
      const std::vector<std::int32_t>& there = distances(g, m, to);
      for (std::size_t s = 0; s < goal_.size(); ++s) {
        if (goal_[s] != 0 && here[s] > 0 && there[s] == here[s] - 1) {
          goal_[s] = 0;
          --count_;
        }
      }
      options_.clear();
    }
    // The moves from `at` that stay on a shortest path to some destination,
    // most destinations first.
    const std::vector<Option>& options(const Grid& g, const MotionModel& m, Cell at, Coord heading) {
      if (auto it = options_.find(at); it != options_.end()) return it->second;
      std::vector<Option> out;
      const Coord p = g.coord(at);
      if (window_.inside(p)) {
        const std::vector<std::int32_t> here = distances(g, m, at);
        for (Action b : m.moves()) {
          const auto c = m.step(g, at, b);
          if (!c || !window_.inside(g.coord(*c))) continue;
          const std::vector<std::int32_t>& there = distances(g, m, *c);
          std::size_t n = 0;
          for (std::size_t s = 0; s < goal_.size(); ++s) {
            if (goal_[s] != 0 && here[s] > 0 && there[s] == here[s] - 1) ++n;
          }
          if (n == 0) continue;
          const Coord q = g.coord(*c);
          out.push_back({n, std::abs(q.x - p.x - heading.x) + std::abs(q.y - p.y - heading.y), b, *c});
        }
      }
      std::stable_sort(out.begin(), out.end(), [](const Option& x, const Option& y) {
        return x.destinations != y.destinations ? x.destinations > y.destinations : x.turn < y.turn;
      });
      return options_.emplace(at, std::move(out)).first->second;
    }

   private:
    // Distances from `start` inside the window, computed once per cell.
    const std::vector<std::int32_t>& distances(const Grid& g, const MotionModel& m, Cell start) {
      if (auto it = dist_.find(start); it != dist_.end()) return it->second;
      return dist_.emplace(start, window_.distances(g, m, g.coord(start), [](Coord) {})).first->second;
    }
    Window window_;
    std::vector<std::uint8_t> goal_;  // by window slot: a possible destination
    std::size_t count_ = 0;
    std::unordered_map<Cell, std::vector<std::int32_t>> dist_;
    std::unordered_map<Cell, std::vector<Option>> options_;
  };
  [[nodiscard]] Intent intent(const Mover& mv, int radius) const {
    const MotionModel m = sc_.agents()[o_.neighbours[mv.neighbour].agent].motion;
    const Cell at = o_.neighbours[mv.neighbour].cell;
    if (mv.trail.size() < 2 || mv.trail.back() != at) return {};
    return Intent(g_, m, mv.trail, radius);
  }

  // Shortest-path distances, under the mover's motion model, to the free
  // cell furthest along its drift, inside a square window around it.
  struct Field {
    Window window;
    std::vector<std::int32_t> dist;  // by window slot; -1: not reached inside the window
    [[nodiscard]] std::int32_t at(Coord c) const { return window.inside(c) ? dist[window.slot(c)] : -1; }
  };
  [[nodiscard]] Field drift_field(const Mover& mv, int radius) const {
    const MotionModel m = sc_.agents()[o_.neighbours[mv.neighbour].agent].motion;
    const Coord p = g_.coord(o_.neighbours[mv.neighbour].cell);
    Field f{Window::around(p, radius), {}};
    double dx = mv.drift_x;
    double dy = mv.drift_y;
    if (std::hypot(dx, dy) < 0.5) {
      dx = static_cast<double>(mv.heading.x);
      dy = static_cast<double>(mv.heading.y);
    }
    // The far cell: reachable from the mover inside the window, furthest
    // along the drift, then nearest its line, then the first found.
    Coord target = p;
    double best_along = 0;
    double best_off = 0;
    const double norm = std::max(std::hypot(dx, dy), 1e-9);
    (void)f.window.distances(g_, m, p, [&](Coord c) {
      const double rx = static_cast<double>(c.x - p.x);
      const double ry = static_cast<double>(c.y - p.y);
      const double along = (rx * dx + ry * dy) / norm;
      const double off = std::abs(rx * dy - ry * dx) / norm;
      if (along > best_along + 1e-9 || (std::abs(along - best_along) <= 1e-9 && off < best_off - 1e-9)) {
        best_along = along;
        best_off = off;
        target = c;
      }
    });
    f.dist = f.window.distances(g_, m, target, [](Coord) {});
    return f;
  }

  const Shield& shield_;
  const Observation& o_;
  std::size_t observed_;  // o_.neighbours[0 .. observed_) are seen now, the rest remembered
  std::span<const Mover> movers_;
  const Scenario& sc_;
  const Grid& g_;
  const ResponseSettings& settings_;
  std::vector<Field> fields_;            // one per mover, under drift_targets
  mutable std::vector<Intent> intents_;  // one per mover, under infer_intent (memoised distances)
};

constexpr double kTie = 1e-4;  // plan values closer than this are equal (float tables)

// Values by key (a list of integers) for one plan: open addressing over a
// power-of-two table with the keys in one arena, so that neither a lookup
// nor an insertion allocates (but for the occasional growth).
class NodeMemo {
 public:
  // The value stored under `key`, null when there is none.
  [[nodiscard]] const double* find(std::span<const std::int64_t> key) const {
    if (slots_.empty()) return nullptr;
    const std::uint64_t h = hash(key);
    for (std::size_t i = h & mask(); slots_[i].at != kEmpty; i = (i + 1) & mask()) {
      const Slot& s = slots_[i];
      if (s.hash == h && s.length == key.size() &&
          std::equal(key.begin(), key.end(), arena_.begin() + static_cast<std::ptrdiff_t>(s.at))) {
        return &s.value;
      }
    }
    return nullptr;
  }
  // \pre no value is stored under `key`.
  void insert(std::span<const std::int64_t> key, double value) {
    if (2 * (used_ + 1) > slots_.size()) grow();
    const std::uint64_t h = hash(key);
    std::size_t i = h & mask();
    while (slots_[i].at != kEmpty) i = (i + 1) & mask();
    slots_[i] = {h, arena_.size(), key.size(), value};
    arena_.insert(arena_.end(), key.begin(), key.end());
    ++used_;
  }

 private:
  static constexpr std::size_t kEmpty = SIZE_MAX;
  struct Slot {
    std::uint64_t hash = 0;
    std::size_t at = kEmpty;  // the key's start in arena_
    std::size_t length = 0;
    double value = 0;
  };
  [[nodiscard]] static std::uint64_t hash(std::span<const std::int64_t> key) noexcept {
    std::uint64_t h = 0xCBF29CE484222325ULL;  // FNV-1a over the words, then a splitmix64 finish
    for (const std::int64_t x : key) h = (h ^ static_cast<std::uint64_t>(x)) * 0x100000001B3ULL;
    return stream_seed(h, 0);
  }
  [[nodiscard]] std::size_t mask() const noexcept { return slots_.size() - 1; }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(std::max<std::size_t>(64, 2 * old.size()), Slot{});
    for (const Slot& s : old) {
      if (s.at == kEmpty) continue;
      std::size_t i = s.hash & mask();
      while (slots_[i].at != kEmpty) i = (i + 1) & mask();
      slots_[i] = s;
    }
  }
  std::vector<Slot> slots_;
  std::vector<std::int64_t> arena_;
  std::size_t used_ = 0;
};

struct Planner {
  const Shield& shield;
  const Observation& o;
  const StaticFrameProblem& frame;
  const StaticValues& terminal;
  const Model& model;
  const ResponseSettings& settings;
  Cell previous;
  std::vector<Action> actions;     // the candidates, in tie-breaking order
  std::vector<std::size_t> index;  // each move's index among the agent's moves
  std::vector<std::vector<Neighbour>> bufs;
  // Scratch per plan step t: the neighbours' cells and the movers' headings
  // after step t (what step t + 1 starts from).
  std::vector<std::vector<Cell>> cell_bufs;
  std::vector<std::vector<Coord>> heading_bufs;
  std::vector<double> block_penalty;  // per plan step t: block_penalty x decay^t
  // The plan's cells all lie within `horizon` moves of o.self, so inside
  // this window: the frame's outcomes and the terminal values depend on the
  // cell alone and are computed once per plan, on first use, by slot.
  Window window;
  std::vector<std::uint8_t> outcome_known;  // [slot * actions + a]
  std::vector<StaticFrameProblem::Outcome> outcomes;
  std::vector<std::uint8_t> max_known;  // [slot]
  std::vector<float> max_value;
  // Below the root, a node's value depends on (t, self, cells, headings)
  // alone (the root's `previous` and tie key are read at t = 0 only), and
  // different plans often reach the same node (stay then move, move then
  // stay, with the movers unaffected): each is valued once per plan.
  NodeMemo memo;
  std::vector<std::vector<std::int64_t>> key_bufs;  // per plan step t: the key of the node valued there

  void prepare() {
    const auto h = static_cast<std::size_t>(std::max(settings.horizon, 1));
    bufs.resize(h);
    key_bufs.resize(h);
    cell_bufs.resize(h);
    heading_bufs.resize(h);
    for (std::size_t t = 0; t < h; ++t) {
      block_penalty.push_back(settings.block_penalty * std::pow(settings.penalty_decay, static_cast<int>(t)));
    }
    window = Window::around(shield.scenario().grid().coord(o.self), std::max(settings.horizon, 0));
    outcome_known.assign(window.size() * actions.size(), 0);
    outcomes.resize(window.size() * actions.size());
    max_known.assign(window.size(), 0);
    max_value.resize(window.size());
  }

  // frame.step(c, index[a]), memoised.
  StaticFrameProblem::Outcome outcome(Cell c, std::size_t a) {
    const Coord p = shield.scenario().grid().coord(c);
    if (!window.inside(p)) return frame.step(c, index[a]);
    const std::size_t k = window.slot(p) * actions.size() + a;
    if (outcome_known[k] == 0) {
      outcomes[k] = frame.step(c, index[a]);
      outcome_known[k] = 1;
    }
    return outcomes[k];
  }

  // terminal.max(c), memoised.
  float terminal_max(Cell c) {
    const Coord p = shield.scenario().grid().coord(c);
    if (!window.inside(p)) return terminal.max(c);
    const std::size_t k = window.slot(p);
    if (max_known[k] == 0) {
      max_value[k] = terminal.max(c);
      max_known[k] = 1;
    }
    return max_value[k];
  }

  double value(int t, Cell self, const std::vector<Cell>& cells, const std::vector<Coord>& headings,
               std::optional<Action>* first) {
    if (t == settings.horizon) return terminal_max(self);
    if (t > 0) {
      std::vector<std::int64_t>& key = key_bufs[static_cast<std::size_t>(t)];
      key.clear();
      key.push_back(t);
      key.push_back(self);
      for (const Cell c : cells) key.push_back(c);
      for (const Coord& h : headings) {
        key.push_back(h.x);
        key.push_back(h.y);
      }
      if (const double* known = memo.find(key)) return *known;
      const double v = expand(t, self, cells, headings, first);
      memo.insert(key, v);
      return v;
    }
    return expand(t, self, cells, headings, first);
  }

  // value() of a node not yet valued: its children.
  double expand(int t, Cell self, const std::vector<Cell>& cells, const std::vector<Coord>& headings,
                std::optional<Action>* first) {
    const Rewards& r = shield.scenario().rewards();
    std::vector<Neighbour>& buf = bufs[static_cast<std::size_t>(t)];
    double best = -std::numeric_limits<double>::infinity();
    double best_key = -std::numeric_limits<double>::infinity();
    // The neighbours' next cells do not depend on the agent's action (they
    // see where it stands now), so compute them once per node.
    std::vector<Cell>& next_cells = cell_bufs[static_cast<std::size_t>(t)];
    std::vector<Coord>& next_headings = heading_bufs[static_cast<std::size_t>(t)];
    next_cells.assign(cells.begin(), cells.end());
    next_headings.assign(headings.begin(), headings.end());
    double penalty = 0;
    for (std::size_t k = 0; k < model.mover_count(); ++k) {
      const auto s = model.mover_step(k, self, cells, headings[k], buf);
      next_cells[model.mover_neighbour(k)] = s.next;
      next_headings[k] = s.heading;
      if (s.blocked_by_agent) penalty += block_penalty[static_cast<std::size_t>(t)];
    }
    // The tie key (below) is read only at the root under wait_on_ties.
    const bool keyed = first != nullptr && settings.wait_on_ties;
    const Observation mine = model.mine(t, self, cells, buf);
    for (std::size_t a = 0; a < actions.size(); ++a) {
      double v = -penalty;
      Cell next = self;
      bool terminal_hit = false;
      if (actions[a] == Action::stay) {
        v += r.step;
      } else {
        if (!shield.is_safe(mine, actions[a])) continue;  // the shield would make it a stay
        const StaticFrameProblem::Outcome out = outcome(self, a);
        if (!out.terminal && out.next == self) continue;  // a static constraint: no better than stay
        v += out.value;
        next = out.next;
        terminal_hit = out.terminal;
      }
      if (t == 0 && next == previous && next != self) v -= settings.reversal_penalty;  // no back-and-forth
      if (!terminal_hit) v += settings.gamma * value(t + 1, next, next_cells, next_headings, nullptr);
      // Plans of equal value (within float noise) differ in where the first
      // step leaves the agent: take the one whose next cell is worth most
      // (progress now, and otherwise waiting in place rather than wandering
      // off and back within the horizon).
      const double key =
          !keyed || terminal_hit ? std::numeric_limits<double>::infinity() : static_cast<double>(terminal_max(next));
      if (v > best + kTie || (keyed && v >= best - kTie && key > best_key)) {
        best = std::max(best, v);
        best_key = key;
        if (first) *first = actions[a];
      }
    }
    return best;
  }
};

}  // namespace

Action best_response(const Shield& shield, const Observation& o, std::size_t observed, const StaticFrameProblem& frame,
                     const StaticValues& terminal, std::span<const Mover> movers, Cell previous,
                     const ResponseSettings& settings) {
  const Model model(shield, o, observed, movers, settings);
  // Candidates in the order that breaks ties: the moves, best terminal value
  // first, then stay (among equal plans, progress now beats progress later).
  // The moves are the first columns of the agent's tables under either action
  // set; stay is planned here whatever the set (it is always executable).
  const auto moves = shield.scenario().agents()[o.agent].motion.moves();
  std::vector<std::size_t> order(moves.size());
  for (std::size_t a = 0; a < order.size(); ++a) order[a] = a;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return terminal.at(o.self, x) > terminal.at(o.self, y); });
  // Stepping aside to the right (sidestep_right).
  if (settings.sidestep_right && !order.empty()) {
    const Delta r = right_of(delta(moves[order.front()]));
    std::size_t right = order.size();
    std::size_t left = order.size();
    for (std::size_t i = 1; i < order.size(); ++i) {
      const Delta d = delta(moves[order[i]]);
      if (d.dx == r.dx && d.dy == r.dy) right = i;
      if (d.dx == -r.dx && d.dy == -r.dy) left = i;
    }
    if (right < order.size() && left < right &&
        std::abs(terminal.at(o.self, order[right]) - terminal.at(o.self, order[left])) <= kTie) {
      std::swap(order[right], order[left]);
    }
  }
  Planner p{shield, o, frame, terminal, model, settings, previous, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  for (std::size_t a : order) {
    p.actions.push_back(moves[a]);
    p.index.push_back(a);
  }
  p.actions.push_back(Action::stay);
  p.index.push_back(0);
  std::vector<Cell> cells;
  for (const Neighbour& n : o.neighbours) cells.push_back(n.cell);
  std::optional<Action> first;
  if (settings.horizon <= 0) return Action::stay;
  p.prepare();
  std::vector<Coord> headings;
  for (std::size_t k = 0; k < model.mover_count(); ++k) headings.push_back(model.mover_heading(k));
  p.value(0, o.self, cells, headings, &first);
  return first.value_or(Action::stay);
}

bool blocks_mover(const Shield& shield, const Observation& o, const Mover& m, const ResponseSettings& settings) {
  const Mover one[] = {m};
  const Model model(shield, o, o.neighbours.size(), one, settings);
  std::vector<Cell> cells;
  for (const Neighbour& n : o.neighbours) cells.push_back(n.cell);
  std::vector<Neighbour> buf;
  return model.mover_step(0, o.self, cells, m.heading, buf).blocked_by_agent;
}

}  // namespace pshield
