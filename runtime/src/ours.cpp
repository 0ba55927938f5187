#include "pshield/runtime/ours.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace pshield {

double SwitchSchedule::operator()(std::uint64_t c) const {
  return std::max(floor, initial / (1.0 + rate * std::log1p(static_cast<double>(c))));
}

Action best_safe_action(const Shield& shield, const Observation& o, std::span<const Action> moves,
                        std::span<const float> values, std::span<const Action> excluded) {
  std::optional<std::size_t> best;
  for (std::size_t a = 0; a < moves.size(); ++a) {
    if (std::find(excluded.begin(), excluded.end(), moves[a]) != excluded.end()) continue;
    if (!shield.is_safe(o, moves[a])) continue;
    if (!best || values[a] > values[*best]) best = a;
  }
  return best ? moves[*best] : Action::stay;  // pi_backup
}

namespace {

// Moves whose Q^st lies within this of the best count as equally good
// (keep_right); sampled tables differ in float noise.
constexpr float kWayTie = 1e-4F;

// The shield's mask when it allows an agent nothing but stay.
constexpr ActionMask kStayOnly = ActionMask{1} << static_cast<int>(Action::stay);

// The direction of a neighbour of motion `kind` on `from` expected to come
// towards `to`: along the longer axis, or both axes for an 8-connected one.
Coord heading_towards(MotionModel::Kind kind, Coord from, Coord to) {
  const std::int64_t dx = to.x - from.x;
  const std::int64_t dy = to.y - from.y;
  auto sign = [](std::int64_t v) { return static_cast<std::int64_t>((v > 0) - (v < 0)); };
  if (kind == MotionModel::Kind::eight_connected) return {sign(dx), sign(dy)};
  if (std::abs(dx) >= std::abs(dy)) return {sign(dx), 0};
  return {0, sign(dy)};
}

// A lane's frame for a move of direction h: a cell's offset from the agent
// along h and to its right (right_of).
struct LaneOffset {
  std::int64_t along;
  std::int64_t lateral;
};
LaneOffset lane_offset(Coord self, Coord p, Delta h) {
  const Delta r = right_of(h);
  return {(p.x - self.x) * h.dx + (p.y - self.y) * h.dy, (p.x - self.x) * r.dx + (p.y - self.y) * r.dy};
}

// A neighbour's trail, seen on `cell` now: stays collapsed, the last
// kTrailLength cells kept.
void extend_trail(std::vector<Cell>& trail, Cell cell) {
  if (trail.empty() || trail.back() != cell) trail.push_back(cell);
  if (trail.size() > kTrailLength) trail.erase(trail.begin());
}

// One atlas per motion kind the fleet uses, to `horizon` moves.
void build_atlases(const Scenario& sc, int horizon, std::vector<std::unique_ptr<ReachAtlas>>& storage,
                   std::vector<const ReachAtlas*>& by_kind) {
  by_kind.assign(2, nullptr);
  for (const AgentSpec& a : sc.agents()) {
    const auto kind = static_cast<std::size_t>(a.motion.kind());
    if (kind >= by_kind.size()) by_kind.resize(kind + 1, nullptr);
    if (by_kind[kind] != nullptr) continue;
    storage.push_back(std::make_unique<ReachAtlas>(sc.grid(), a.motion, horizon));
    by_kind[kind] = storage.back().get();
  }
}

}  // namespace

OursController::OursController(const Shield& shield, const PretrainedFleet& fleet, OursSettings settings)
    : shield_(shield), fleet_(fleet), settings_(settings) {
  build_atlases(shield.scenario(), std::max(settings.dyna.horizon, 1), atlas_storage_, atlases_);
  if (settings.passage_first && shield.scenario().shield().rule == Rule::paper) {
    passage_ = passage_cells(shield.scenario().grid(), settings.passage);
  }
}

void OursController::reset(const Scenario& scenario, std::uint64_t seed) {
  known_.reset(scenario, seed);
  salt_ = seed;
  agents_.clear();
  agents_.resize(scenario.agents().size());
  frames_.resize(scenario.agents().size());
  models_.resize(scenario.agents().size());
  for (std::size_t i = 0; i < agents_.size(); ++i) agents_[i].rng.seed(stream_seed(seed, i));
}

OursStats OursController::stats() const {
  OursStats s;
  for (const AgentState& a : agents_) {
    s.decisions += a.stats.decisions;
    s.static_triggers += a.stats.static_triggers;
    s.static_cache_hits += a.stats.static_cache_hits;
    s.replans += a.stats.replans;
    s.dynamic_triggers += a.stats.dynamic_triggers;
    s.game_iterations += a.stats.game_iterations;
    s.protocol_activations += a.stats.protocol_activations;
    s.nominal_branches += a.stats.nominal_branches;
    s.held_off_goal += a.stats.held_off_goal;
  }
  return s;
}

const QTable& OursController::q_tr(std::size_t agent) const {
  const AgentState& st = agents_[agent];
  return st.detour ? *st.detour : fleet_.tables[agent].q;
}

void OursController::plan_with_walls(std::size_t agent, Cell self) {
  AgentState& st = agents_[agent];
  const AgentMdp& mdp = fleet_.mdps[agent];
  // On a map without walls the empty map is the one it trained on.
  const Grid& g = shield_.scenario().grid();
  if (g.free_count() == g.cell_count() || st.walled || !mdp.goal() || mdp.with_obstacles() ||
      mdp.state_count() != mdp.cells())
    return;
  auto walled = std::make_unique<AgentMdp>(shield_.scenario(), agent, true);
  const PretrainSettings ps;
  std::vector<std::int32_t> dist;
  auto v = exact_values_by_distance(*walled, ps, st.parked_seen, &dist);
  st.walled = std::move(walled);
  // Rewards the closed form does not cover, or shut out by the parked
  // agents it knows of (it can only wait): keep Q^tr, as replan does.
  if (!v || dist[self] < 0) return;
  install_detour(st, mdp, std::move(*v), std::move(dist));
  // Progress is measured on the new table from here.
  st.best_value = -std::numeric_limits<float>::infinity();
  st.stalled = 0;
}

void OursController::install_detour(AgentState& st, const AgentMdp& mdp, std::vector<float> values,
                                    std::vector<std::int32_t> distances) {
  st.detoured = st.parked_seen;
  st.goal_distance = std::move(distances);
  st.detour = std::make_unique<QTable>(mdp, std::move(values), PretrainSettings{}.gamma);
  st.static_cache.clear();  // frames solved with the old terminal values
  ++st.stats.replans;
}

void OursController::replan(std::size_t agent, Cell self) {
  AgentState& st = agents_[agent];
  // Its moves on the real map: those of its training when it trained with
  // the walls, else those of plan_with_walls (none yet: no replan).
  const AgentMdp& fleet_mdp = fleet_.mdps[agent];
  const AgentMdp& mdp = st.walled ? *st.walled : fleet_mdp;
  if (!mdp.goal() || !mdp.with_obstacles() || mdp.state_count() != mdp.cells()) return;
  const Scenario& sc = shield_.scenario();
  const Grid& g = sc.grid();
  const MotionModel m = sc.agents()[agent].motion;
  const PretrainSettings ps;
  if (st.goal_distance.empty()) {
    (void)exact_values_by_distance(mdp, ps, st.detoured, &st.goal_distance);
    if (st.goal_distance.empty()) return;  // rewards the closed form does not cover
  }
  // A parked cell it has not planned around, on a shortest path from here
  // (the step metric bounds the distance to it from below).
  const std::int32_t here = st.goal_distance[self];
  bool on_path = false;
  for (const Cell c : st.parked_seen) {
    if (std::binary_search(st.detoured.begin(), st.detoured.end(), c)) continue;
    const std::int32_t there = st.goal_distance[c];
    if (here >= 0 && there >= 0 && m.distance(g.coord(self), g.coord(c)) + there <= here) on_path = true;
  }
  if (!on_path) return;
  std::vector<std::int32_t> dist;
  auto v = exact_values_by_distance(mdp, ps, st.parked_seen, &dist);
  if (!v || dist[self] < 0) {
    // Shut out for good by what it knows: keep the table it has (it can
    // only wait), and do not try again for these cells.
    st.detoured = st.parked_seen;
    return;
  }
  install_detour(st, fleet_mdp, std::move(*v), std::move(dist));
}

bool OursController::static_trigger(std::size_t agent, std::size_t state, const Observation& o,
                                    std::span<const Cell> parked) const {
  const Scenario& sc = shield_.scenario();
  const AgentMdp& mdp = fleet_.mdps[agent];
  const QTable& q = q_tr(agent);
  const MotionModel m = sc.agents()[agent].motion;
  Cell c = o.self;
  std::size_t s = state;
  for (int t = 0; t < settings_.stat.horizon; ++t) {
    const std::size_t a = q.argmax(s);
    const auto target = m.step(sc.grid(), c, mdp.action(a));
    if (!target) return true;  // a wall the table never saw
    if (std::find(parked.begin(), parked.end(), *target) != parked.end()) {
      return true;  // a parked agent: a static obstacle from now on
    }
    if (const auto coin = sc.coin_at(*target);
        coin && o.coin_believed[*coin] != 0 && coin_is_hazard_for(sc, agent, *coin)) {
      return true;
    }
    const std::size_t next = mdp.step(s, a).next;
    if (mdp.terminal(next)) return false;
    s = next;
    c = *target;
  }
  return false;
}

StaticFrameProblem OursController::frame_problem(std::size_t agent, std::size_t state, const Observation& o,
                                                 std::span<const Cell> parked) {
  const Scenario& sc = shield_.scenario();
  const AgentMdp& mdp = fleet_.mdps[agent];
  if (sc.grid().cell_count() > kFrameCacheCells) {
    return {sc, agent, mdp, q_tr(agent), state, o, parked, settings_.stat};
  }
  const Cell at = mdp.cell_of(state);
  auto& frames = frames_[agent];
  auto it = frames.find(at);
  if (it == frames.end()) {
    it = frames.emplace(at, local_reach(sc.grid(), sc.agents()[agent].motion, at, settings_.stat.horizon).cells).first;
  }
  return {sc, agent, mdp, q_tr(agent), state, o, parked, settings_.stat, it->second};
}

const FrameQ* OursController::static_table(std::size_t agent, std::size_t state, const Observation& o,
                                           const StaticFrameProblem& frame) {
  AgentState& st = agents_[agent];
  // The static game is stationary: its solution depends on the cell, the
  // task state and the coin beliefs only, so it is solved once per key.
  CacheKey key{o.self,
               fleet_.mdps[agent].coins_of(state),
               {o.coin_believed.begin(), o.coin_believed.end()},
               {frame.blocked().begin(), frame.blocked().end()}};
  if (auto it = st.static_cache.find(key); it != st.static_cache.end()) {
    ++st.stats.static_cache_hits;
    return it->second.get();
  }
  ++st.stats.static_triggers;
  std::unique_ptr<FrameQ> q;
  if (settings_.exact) {
    q = std::make_unique<FrameQ>(frame.solve_exact());
  } else if (st.detour || shield_.scenario().grid().cell_count() > kFrameCacheCells) {
    q = std::make_unique<FrameQ>(frame.solve_sampled(st.rng));
  } else {
    auto& models = models_[agent];
    auto m = models.find(key);
    if (m == models.end()) {
      if (models.size() >= kModelCacheSize) models.clear();
      m = models.emplace(key, frame.sampled_model()).first;
    }
    q = std::make_unique<FrameQ>(frame.solve_sampled(st.rng, m->second));
  }
  if (st.static_cache.size() >= 4096) st.static_cache.clear();
  return st.static_cache.emplace(std::move(key), std::move(q)).first->second.get();
}

const OursController::Seen* OursController::seen_of(const AgentState& st, std::uint32_t agent) {
  const auto it = std::find_if(st.seen.begin(), st.seen.end(), [&](const Seen& x) { return x.agent == agent; });
  return it == st.seen.end() ? nullptr : &*it;
}

std::vector<Mover> OursController::movers(std::size_t agent, const Observation& o, std::span<const Action> ways) const {
  const AgentState& st = agents_[agent];
  const Scenario& sc = shield_.scenario();
  const Grid& g = sc.grid();
  const MotionModel m = sc.agents()[agent].motion;
  // The epoch, salted with the episode's seed (shared configuration, like
  // the map): different episodes draw different orders.
  const std::uint64_t epoch =
      (st.clock / static_cast<std::uint64_t>(std::max(1, settings_.epoch_steps))) ^ (salt_ * 0x9E3779B97F4A7C15ULL);
  const std::uint64_t mine = priority_rank(sc.agents()[agent].name, epoch);
  const Coord self = g.coord(o.self);
  // The agent's side of a standoff: it has stood on its cell, or made no
  // progress, long enough (standoff_patience, stall_patience).
  const bool self_held = (st.last_cell == o.self && st.still + 1 >= settings_.standoff_patience) ||
                         (settings_.stall_patience > 0 && st.stalled >= settings_.stall_patience);
  std::vector<Mover> out;
  for (std::size_t n = 0; n < o.neighbours.size(); ++n) {
    const Neighbour& nb = o.neighbours[n];
    const Coord p = g.coord(nb.cell);
    if (nb.parked || m.distance(self, p) > settings_.response.horizon + 2) continue;  // a parked one never moves
    const Seen* it = seen_of(st, nb.agent);
    const bool standoff = settings_.standoff_patience > 0 && it != nullptr && it->age == 0 && it->cell == nb.cell &&
                          self_held && it->held + 1 >= settings_.standoff_patience;
    // Keep right, head-on (ways: only one best move, or none under keep_right).
    int first = ways.size() == 1 ? head_on_first(agent, o, nb, ways.front()) : -1;
    // Passage first: the one of the two on a passage goes first.
    if (!passage_.empty() && passage_[o.self] != passage_[nb.cell]) first = passage_[nb.cell] != 0 ? 1 : 0;
    if (!standoff && (first >= 0 ? first == 0 : priority_rank(sc.agents()[nb.agent].name, epoch) <= mine)) continue;
    Coord heading{0, 0};
    double drift_x = 0;
    double drift_y = 0;
    int held = 0;
    if (it != nullptr) {
      // Seen at the last step and moved since: that move is its heading now
      // (the record is the last step's; remember() files this one after).
      const Motion since = settings_.latest_heading ? motion_since(g, *it, nb.cell)
                                                    : Motion{it->heading, it->drift_x, it->drift_y, false};
      heading = since.heading;
      drift_x = since.drift_x;
      drift_y = since.drift_y;
      held = since.moved ? 0 : it->held;
      // Held in place: its last heading is where it came from, not where it
      // is trying to go (a neighbour free to go on along it would have).
      if (settings_.stale_heading_steps > 0 && held >= settings_.stale_heading_steps) heading = {0, 0};
    }
    if (heading.x == 0 && heading.y == 0) {
      // Never seen moving: expect it to come towards the agent.
      heading = heading_towards(sc.agents()[nb.agent].motion.kind(), p, self);
    }
    const bool standing = it != nullptr && it->age == 0 && it->cell == nb.cell;
    out.push_back({n, heading, drift_x, drift_y, held, {}, standing ? it->held + 1 : 0});
    // Its trail (read only by the trail model): the cells it was seen on at
    // the last steps, and now.
    if (settings_.response.infer_intent) {
      if (it != nullptr && it->age == 0) out.back().trail = it->trail;
      extend_trail(out.back().trail, nb.cell);
    }
  }
  return out;
}

OursController::Motion OursController::motion_since(const Grid& g, const Seen& it, Cell now) {
  if (it.age != 0 || it.cell == now) return {it.heading, it.drift_x, it.drift_y, false};
  const Coord a = g.coord(it.cell);
  const Coord b = g.coord(now);
  const Coord move{b.x - a.x, b.y - a.y};
  return {move, kDriftDecay * it.drift_x + static_cast<double>(move.x),
          kDriftDecay * it.drift_y + static_cast<double>(move.y), true};
}

void OursController::remember(std::size_t agent, const Observation& o) {
  AgentState& st = agents_[agent];
  const Grid& g = shield_.scenario().grid();
  std::vector<Seen> next;
  next.reserve(o.neighbours.size());
  for (const Neighbour& nb : o.neighbours) {
    Seen s{nb.agent, nb.cell, {0, 0}, 0, nb.parked, 0, 0, 0, {}};
    const Seen* it = seen_of(st, nb.agent);
    if (it != nullptr) {
      // A neighbour held in place keeps its drift: it still means to go there.
      const Motion m = motion_since(g, *it, nb.cell);
      s.heading = m.heading;
      s.drift_x = m.drift_x;
      s.drift_y = m.drift_y;
      s.held = it->cell == nb.cell && it->age == 0 ? it->held + 1 : 0;
      // Its trail goes on while it stays in sight; seen again after a gap,
      // it starts over.
      if (it->age == 0 && settings_.response.infer_intent) s.trail = it->trail;
    }
    if (settings_.response.infer_intent) extend_trail(s.trail, nb.cell);
    next.push_back(s);
  }
  // A neighbour that went out of sight is remembered for a few steps, moved
  // on along its heading while the map allows: the agent's memory of its
  // own observations, nothing communicated.
  for (const Seen& old : st.seen) {
    if (old.age + 1 >= kMemory || old.parked) continue;
    if (std::any_of(next.begin(), next.end(), [&](const Seen& x) { return x.agent == old.agent; })) continue;
    Seen s = old;
    ++s.age;
    const Coord p = g.coord(old.cell);
    const Coord t{p.x + old.heading.x, p.y + old.heading.y};
    if (g.is_free(t) && g.index(t) != o.self) s.cell = g.index(t);
    next.push_back(s);
  }
  st.seen = std::move(next);
}

int OursController::shuts_in(std::size_t agent, const Observation& known, Cell goal) const {
  if (std::none_of(known.neighbours.begin(), known.neighbours.end(), [](const Neighbour& n) { return !n.parked; })) {
    return -1;
  }
  const Scenario& sc = shield_.scenario();
  const Grid& g = sc.grid();
  const MotionModel m = sc.agents()[agent].motion;
  const AgentState& st = agents_[agent];
  // The map as it would be with the agent parked on its goal: the walls,
  // the parked agents it knows of, and the goal.
  std::vector<std::uint8_t> closed(g.cell_count(), 0);
  closed[goal] = 1;
  for (const Cell c : st.parked_seen) closed[c] = 1;
  for (const Neighbour& n : known.neighbours) {
    if (n.parked) closed[n.cell] = 1;
  }
  const Components comp = connected_components(g, m, closed);
  // The sides of the goal: the parts its free neighbours fall into. One
  // side: parking there cuts nobody off (but from the goal itself).
  std::vector<std::uint32_t> sides;
  for (const Cell c : m.one_step_reach(g, goal)) {
    if (c == goal || comp.label[c] == Components::kNoComponent) continue;
    if (std::find(sides.begin(), sides.end(), comp.label[c]) == sides.end()) sides.push_back(comp.label[c]);
  }
  const std::uint32_t own = comp.label[known.self];
  if (sides.size() < 2 || own == Components::kNoComponent) return -1;
  for (std::size_t k = 0; k < known.neighbours.size(); ++k) {
    const Neighbour& n = known.neighbours[k];
    if (n.parked) continue;
    const std::uint32_t l = comp.label[n.cell];
    if (l != own && std::find(sides.begin(), sides.end(), l) != sides.end()) return static_cast<int>(k);
  }
  return -1;
}

Observation OursController::recalled(std::size_t agent, const Observation& o, std::vector<Neighbour>& buf) const {
  const AgentState& st = agents_[agent];
  buf.assign(o.neighbours.begin(), o.neighbours.end());
  for (const Seen& s : st.seen) {
    if (s.cell == o.self) continue;  // a stale memory of the agent's own cell
    if (std::any_of(buf.begin(), buf.end(), [&](const Neighbour& n) { return n.agent == s.agent || n.cell == s.cell; }))
      continue;
    Neighbour n{};
    n.agent = s.agent;
    n.cell = s.cell;
    n.parked = s.parked;
    buf.push_back(n);
  }
  return Observation{o.agent, o.self, buf, o.coin_believed};
}

Coord OursController::seen_heading(std::size_t agent, const Neighbour& nb, Coord assumed) const {
  const AgentState& st = agents_[agent];
  const Seen* it = seen_of(st, nb.agent);
  if (it == nullptr) return assumed;
  // Seen at the last step and moved since: that move. Otherwise (standing,
  // or remembered out of sight) its last observed move.
  if (it->age == 0 && it->cell != nb.cell) {
    const Grid& g = shield_.scenario().grid();
    const Coord a = g.coord(it->cell);
    const Coord b = g.coord(nb.cell);
    return {b.x - a.x, b.y - a.y};
  }
  return it->heading.x != 0 || it->heading.y != 0 ? it->heading : assumed;
}

bool OursController::coming_back(std::size_t agent, const Neighbour& nb, Delta h) const {
  if (nb.parked) return false;
  const Coord back{-h.dx, -h.dy};
  const Coord heading = seen_heading(agent, nb, back);  // never seen moving: expected to come this way
  return heading.x == back.x && heading.y == back.y;
}

int OursController::head_on_first(std::size_t agent, const Observation& o, const Neighbour& nb, Action way) const {
  const Delta h = delta(way);
  if (!coming_back(agent, nb, h)) return -1;
  const Grid& g = shield_.scenario().grid();
  const Coord self = g.coord(o.self);
  const Coord p = g.coord(nb.cell);
  const LaneOffset off = lane_offset(self, p, h);
  if (off.lateral != 0 || off.along < 1 || off.along > settings_.response.horizon + 2) return -1;
  // Each would make way to its own right: the agent to self + r, the
  // neighbour (heading the other way) to p - r.
  const Delta r = right_of(h);
  const bool mine = g.is_free(Coord{self.x + r.dx, self.y + r.dy});
  const bool theirs = g.is_free(Coord{p.x - r.dx, p.y - r.dy});
  if (mine == theirs) return -1;
  return theirs ? 0 : 1;
}

Action OursController::lane_choice(std::size_t agent, const Observation& o, Action first,
                                   std::span<const Action> ways) const {
  const Grid& g = shield_.scenario().grid();
  const Coord self = g.coord(o.self);
  // Whether move w is sideways to one of `ways` and takes the agent into the
  // lane of a neighbour coming the other way along it, not yet past (at
  // most one cell behind: an eastbound neighbour just past still outranks
  // a northward step into its lane; counted alike in every direction).
  auto into_oncoming = [&](Action w) {
    const Delta d = delta(w);
    for (const Action way : ways) {
      const Delta h = delta(way);
      if (h.dx * d.dx + h.dy * d.dy != 0) continue;
      const std::int64_t shift = lane_offset({0, 0}, {d.dx, d.dy}, h).lateral;  // how far w moves it right
      for (const Neighbour& nb : o.neighbours) {
        if (!coming_back(agent, nb, h)) continue;
        const LaneOffset off = lane_offset(self, g.coord(nb.cell), h);
        if (off.along >= -1 && off.along <= settings_.response.horizon + 2 && off.lateral != 0 &&
            off.lateral == shift) {
          return true;
        }
      }
    }
    return false;
  };
  if (!into_oncoming(first)) return first;
  for (const Action w : ways) {
    if (!into_oncoming(w)) return w;
  }
  return first;
}

bool OursController::frozen_at(const Observation& o, Cell c) const {
  return shield_.allowed(Observation{o.agent, c, o.neighbours, o.coin_believed}) == kStayOnly;
}

std::optional<Cell> OursController::freezing_target(std::size_t agent, const Observation& o, Action a) const {
  // Alone, an agent can always step back the way it came.
  if (a == Action::stay || o.neighbours.empty()) return std::nullopt;
  const Scenario& sc = shield_.scenario();
  const auto target = sc.agents()[agent].motion.step(sc.grid(), o.self, a);
  const std::optional<Cell>& goal = fleet_.mdps[agent].goal();
  if (!target || (goal && *goal == *target) || !frozen_at(o, *target)) return std::nullopt;
  return target;
}

bool OursController::deadlock_applies(std::size_t agent) const {
  // Where "never again" holds: goal tasks, no coins (a coin collected frees
  // its cell; a coin agent can finish without a move). Under the precedence
  // rule no such part ever forms: the cell the agent left is free, and of
  // those who could step into it the one of highest direction rank may, so
  // someone can always move.
  const Scenario& sc = shield_.scenario();
  return sc.shield().rule == Rule::paper && sc.coins().empty() && fleet_.mdps[agent].goal().has_value();
}

bool OursController::closes_deadlock(const Observation& o, Cell target) const {
  const Scenario& sc = shield_.scenario();
  const Grid& g = sc.grid();
  // The agents at work in the configuration after the move: the agent on
  // `target`, the neighbours it sees where they stand.
  struct Member {
    std::uint32_t agent;
    Cell cell;
  };
  std::vector<Member> set{{o.agent, target}};
  for (const Neighbour& n : o.neighbours) {
    if (n.parked) continue;
    if (!sc.agents()[n.agent].shielded) return false;  // nothing holds it
    set.push_back({n.agent, n.cell});
  }
  if (set.size() < 2) return false;
  // The largest part of it in which no agent could move with only the
  // others of that part (and the parked agents) around: found by dropping,
  // until none is left to drop, every agent that could. Others only add
  // constraints, so that part never moves again.
  std::vector<Neighbour> seen;
  for (bool dropped = true; dropped;) {
    dropped = false;
    for (std::size_t k = 0; k < set.size(); ++k) {
      const Member x = set[k];
      const AgentSpec& spec = sc.agents()[x.agent];
      const Coord p = g.coord(x.cell);
      seen.clear();
      for (const Member& y : set) {
        if (y.agent != x.agent && spec.motion.distance(p, g.coord(y.cell)) <= spec.sensing_range) {
          seen.push_back({y.agent, y.cell, false});
        }
      }
      for (const Neighbour& n : o.neighbours) {
        if (n.parked && spec.motion.distance(p, g.coord(n.cell)) <= spec.sensing_range) seen.push_back(n);
      }
      if (shield_.allowed(Observation{x.agent, x.cell, seen, o.coin_believed}) == kStayOnly) continue;
      if (x.agent == o.agent) return false;  // the agent itself could move on
      set.erase(set.begin() + static_cast<std::ptrdiff_t>(k));
      --k;
      dropped = true;
    }
  }
  return true;  // none of them could move again: a deadlock for good
}

Action OursController::propose(std::size_t agent, const Observation& o) {
  AgentState& st = agents_[agent];
  // Under the priority protocol an activation is a conflict: whether the
  // agent's last decision was taken in one.
  const bool last_in_conflict = st.activated;
  st.activated = false;
  ++st.stats.decisions;
  const Scenario& sc = shield_.scenario();
  const AgentMdp& mdp = fleet_.mdps[agent];
  const std::size_t state = known_.known_state(agent, o);
  const std::uint32_t coins = mdp.coins_of(state);
  const auto moves = sc.policy_actions(agent);  // the policy actions, the Q-tables' columns
  const bool priority = settings_.protocol && settings_.protocol_kind == ProtocolKind::priority;

  // Parked neighbours are static obstacles of the frame: they never move
  // again, so those seen before count as well (within reach of the frame).
  std::vector<Cell> parked;
  for (const Neighbour& n : o.neighbours) {
    if (!n.parked) continue;
    parked.push_back(n.cell);
    if (!settings_.remember_parked) continue;
    const auto at = std::lower_bound(st.parked_seen.begin(), st.parked_seen.end(), n.cell);
    if (at == st.parked_seen.end() || *at != n.cell) st.parked_seen.insert(at, n.cell);
  }
  if (settings_.remember_parked) {
    const Grid& g = sc.grid();
    const MotionModel m = sc.agents()[agent].motion;
    parked.clear();
    for (const Cell c : st.parked_seen) {
      if (m.distance(g.coord(c), g.coord(o.self)) <= settings_.stat.horizon + 1) parked.push_back(c);
    }
    if (settings_.replan_around_parked && st.parked_seen.size() > st.detoured.size()) replan(agent, o.self);
  }
  if (settings_.walls_after > 0 && st.stalled >= settings_.walls_after) plan_with_walls(agent, o.self);
  const QTable& q_tr = this->q_tr(agent);

  // Steps 1 and 2: Q^st.
  const bool needs_static = static_trigger(agent, state, o, parked);
  const bool second_conservative = st.pending == Pending::conservative;
  const bool needs_game = !o.neighbours.empty();
  std::optional<StaticFrameProblem> frame;
  if (needs_static || needs_game) frame.emplace(frame_problem(agent, state, o, parked));
  const FrameQ* frame_q = needs_static ? static_table(agent, state, o, *frame) : nullptr;
  const StaticValues q_st(mdp, q_tr, coins, frame_q);
  const std::size_t a_nom = q_st.argmax(o.self);
  const bool refused = !shield_.is_safe(o, moves[a_nom]);

  // Step 3: MB-FH-IQL when the greedy rollout of Q^st meets the worst case
  // within k_dyna + 1 moves (always in the protocol's conservative steps,
  // which act on Q^0). Under the priority protocol such a step is a
  // conflict, which best_response decides, so Q^0 is not solved there: the
  // prediction alone is used.
  std::optional<TimedQTables> q0;
  bool predicted = false;
  if (needs_game) {
    const DynamicGame game(shield_, *frame, q_st, o, atlases_, settings_.dyna);
    predicted = game.greedy_rollout_violates();
    if (second_conservative || refused || predicted) ++st.stats.dynamic_triggers;
    if (!priority && (second_conservative || refused || predicted)) {
      q0.emplace(settings_.exact ? game.solve_exact() : game.solve_sampled(st.rng));
      st.stats.game_iterations += static_cast<std::uint64_t>(q0->iterations);
    }
  }
  const std::size_t a_safe = q0 ? q0->argmax(0, o.self) : a_nom;

  // Step 4, priority roles: a conflict is a refusal now, a worst-case
  // intervention predicted within k_dyna + 1 moves, or a higher-ranked
  // neighbour near enough to meet within the plan's horizon; then the agent
  // plans its best response to the higher-ranked ones (none for the first in
  // rank, which plans around the others where they stand).
  if (priority) {
    // The neighbours it sees, and those it saw a moment ago (recalled).
    std::vector<Neighbour> buf;
    const Observation known = recalled(agent, o, buf);
    // Progress: the best max Q^tr it has stood at (stall_patience).
    if (const float v = q_tr.max(state); v > st.best_value + 1e-6F) {
      st.best_value = v;
      st.stalled = 0;
    } else {
      ++st.stalled;
    }
    // Keep right (precedence rule, 4-connected): the agent's best moves,
    // those within float noise of argmax Q^st.
    std::vector<Action> ways;
    if (settings_.keep_right && sc.shield().rule == Rule::precedence &&
        sc.agents()[agent].motion.kind() == MotionModel::Kind::four_connected) {
      for (std::size_t a = 0; a < moves.size(); ++a) {
        if (moves[a] != Action::stay && q_st.at(o.self, a) >= q_st.at(o.self, a_nom) - kWayTie) {
          ways.push_back(moves[a]);
        }
      }
    }
    const std::vector<Mover> mv = movers(agent, known, ways);
    const Action nominal = ways.size() > 1 ? lane_choice(agent, known, moves[a_safe], ways) : moves[a_safe];
    const bool conflict = (needs_game && (refused || predicted)) || !mv.empty();
    remember(agent, o);
    ++st.clock;
    const Cell previous = st.last_cell;
    // Where a plan's step back is penalised: the cell just left, when the
    // step that left it was taken in a conflict (or after any step).
    const Cell undone =
        settings_.reversal_in_conflict_only && !last_in_conflict ? std::numeric_limits<Cell>::max() : previous;
    st.still = previous == o.self ? st.still + 1 : 0;
    st.last_cell = o.self;
    // Never into a cell where it and some of the neighbours it sees would
    // hold each other for good (avoid_deadlock); and not into a cell where
    // the shield, with the neighbours where they are, would leave the agent
    // no move (but for its goal), for up to freeze_patience decisions on
    // one cell.
    const bool patient = settings_.freeze_patience > 0 && st.still < settings_.freeze_patience;
    const bool lock_checked = settings_.avoid_deadlock && deadlock_applies(agent);
    auto unless_freezing = [&](Action a) {
      if (!patient && !lock_checked) return a;
      const std::optional<Cell> held = freezing_target(agent, o, a);
      if (!held) return a;
      if (lock_checked && closes_deadlock(o, *held)) return Action::stay;
      return patient && !frozen_at(o, o.self) ? Action::stay : a;
    };
    // Waiting out a tie has a patience: an agent held on one cell for
    // wait_patience decisions breaks ties by moving again. Under the
    // precedence rule agents pass closer and ties are broken by moving
    // throughout (measured: docs/benchmarks.md, "The mover model and waiting").
    ResponseSettings response = settings_.response;
    response.wait_on_ties =
        response.wait_on_ties && sc.shield().rule == Rule::paper && st.still < response.wait_patience;
    // Stepping aside to the right among equal plans only on its side of a
    // standoff (stood standoff_patience decisions): in the meetings that
    // resolve sooner the moves' own order decides, as before.
    response.sidestep_right =
        response.sidestep_right && settings_.standoff_patience > 0 && st.still >= settings_.standoff_patience;
    // Not onto its goal while parking there would cut a neighbour at work
    // it knows of off from the agent's side of the goal (avoid_shutting_in):
    // it makes way for that neighbour, planned as a mover heading for the
    // goal (or along its observed heading, when it is a mover already), for
    // up to shut_in_patience such decisions in the episode.
    const bool shut_checked = settings_.avoid_shutting_in && sc.parks_done_agents() && sc.coins().empty() &&
                              mdp.goal().has_value() && st.held_off < settings_.shut_in_patience;
    auto unless_shutting_in = [&](Action a) {
      const MotionModel m = sc.agents()[agent].motion;
      if (!shut_checked || m.step(sc.grid(), o.self, a) != mdp.goal()) return a;
      const int victim = shuts_in(agent, known, *mdp.goal());
      if (victim < 0) return a;
      ++st.held_off;
      ++st.stats.held_off_goal;
      if (!frame) frame.emplace(frame_problem(agent, state, o, parked));
      std::vector<Mover> with = mv;
      const auto v = static_cast<std::size_t>(victim);
      if (std::none_of(with.begin(), with.end(), [&](const Mover& x) { return x.neighbour == v; })) {
        const Grid& g = sc.grid();
        Mover x;
        x.neighbour = v;
        x.heading = heading_towards(sc.agents()[known.neighbours[v].agent].motion.kind(),
                                    g.coord(known.neighbours[v].cell), g.coord(*mdp.goal()));
        with.push_back(x);
      }
      const Action r = best_response(shield_, known, o.neighbours.size(), *frame, q_st, with, undone, response);
      return m.step(sc.grid(), o.self, r) == mdp.goal() ? Action::stay : r;
    };
    if (!conflict) return unless_freezing(unless_shutting_in(nominal));
    st.activated = true;
    ++st.stats.protocol_activations;
    ++st.coordination;
    // First in rank among the neighbours it sees (no movers): it goes on
    // along argmax Q^st and the shield holds it where it must wait, so that
    // the others' model of it (straight on) holds; planning around them
    // where they stand made it swerve into the lane they were yielding to.
    // Held on one cell standoff_patience decisions or more, it plans again
    // (a way round, or making way).
    if (mv.empty() && settings_.leader_goes_on && (!refused || st.still < settings_.standoff_patience)) {
      return unless_freezing(unless_shutting_in(nominal));
    }
    if (!frame) frame.emplace(frame_problem(agent, state, o, parked));
    const Action r = best_response(shield_, known, o.neighbours.size(), *frame, q_st, mv, undone, response);
    // Its plan is to wait, among movers, and it has stood on its cell
    // planned_wait_patience decisions: in a standoff each side makes the
    // other a mover, and both may be waiting for each other, so it goes on
    // (its shield holds it where it must wait).
    if (settings_.planned_wait_patience > 0 && st.still >= settings_.planned_wait_patience && r == Action::stay &&
        !mv.empty()) {
      return unless_freezing(unless_shutting_in(nominal));
    }
    return unless_freezing(unless_shutting_in(r));
  }

  std::vector<float> values(moves.size());
  for (std::size_t a = 0; a < moves.size(); ++a) values[a] = q0 ? q0->at(0, o.self, a) : q_st.at(o.self, a);

  // Step 4, the paper's Algorithm 2: the second of its two steps.
  if (st.pending == Pending::nominal) {
    st.pending = Pending::none;
    return moves[a_nom];  // a_{i,stat,2}; the shield makes it phi_i(o, .)
  }
  if (st.pending == Pending::conservative) {
    st.pending = Pending::none;
    // A^ex(s_{t+1}, s_t): the moves that return to the previous cell.
    std::vector<Action> back;
    for (Action a : moves) {
      if (sc.agents()[agent].motion.step(sc.grid(), o.self, a) == st.previous) back.push_back(a);
    }
    return best_safe_action(shield_, o, moves, values, back);
  }
  // Its first step, when argmax Q^st is verified unsafe now.
  if (settings_.protocol && refused) {
    st.activated = true;
    ++st.stats.protocol_activations;
    ++st.coordination;
    if (st.rng.unit() < settings_.schedule(st.coordination)) {
      ++st.stats.nominal_branches;
      st.pending = Pending::nominal;
      return moves[a_nom];  // a_{i,stat,1} = phi_i(o, argmax Q^st): the shield holds it
    }
    st.pending = Pending::conservative;
    st.previous = o.self;
    const Action excluded[] = {moves[a_nom]};
    return best_safe_action(shield_, o, moves, values, excluded);
  }
  return moves[a_safe];
}

DmpsController::DmpsController(const Shield& shield, const PretrainedFleet& fleet, int horizon)
    : shield_(shield), fleet_(fleet), horizon_(horizon) {
  build_atlases(shield.scenario(), std::max(horizon, 1), atlas_storage_, atlases_);
}

void DmpsController::reset(const Scenario& scenario, std::uint64_t seed) {
  known_.reset(scenario, seed);
  replans_.assign(scenario.agents().size(), 0);
  rngs_.clear();
  for (std::size_t i = 0; i < scenario.agents().size(); ++i) rngs_.emplace_back(stream_seed(seed, i));
}

std::uint64_t DmpsController::replans() const {
  std::uint64_t n = 0;
  for (auto r : replans_) n += r;
  return n;
}

Action DmpsController::propose(std::size_t agent, const Observation& o) {
  const Scenario& sc = shield_.scenario();
  const AgentMdp& mdp = fleet_.mdps[agent];
  const QTable& q_tr = fleet_.tables[agent].q;
  const std::size_t state = known_.known_state(agent, o);
  StaticShieldSettings frame_settings;
  frame_settings.horizon = horizon_ + 1;  // the game's moves never leave the frame early
  const StaticFrameProblem frame(sc, agent, mdp, q_tr, state, o, {}, frame_settings);
  const StaticValues terminal(mdp, q_tr, mdp.coins_of(state), nullptr);
  DynamicGameSettings game_settings;
  game_settings.horizon = horizon_;
  game_settings.penalty = DynamicGameSettings::Penalty::obstacle;
  const DynamicGame game(shield_, frame, terminal, o, atlases_, game_settings);
  std::vector<float> row(mdp.action_count());
  if (!game.greedy_rollout_violates(true)) {
    for (std::size_t a = 0; a < row.size(); ++a) row[a] = q_tr.at(state, a);
    return mdp.action(argmax_random_ties(row, rngs_[agent]));
  }
  ++replans_[agent];
  const TimedQTables q0 = game.solve_exact();
  for (std::size_t a = 0; a < row.size(); ++a) row[a] = q0.at(0, o.self, a);
  return mdp.action(argmax_random_ties(row, rngs_[agent]));
}

}  // namespace pshield
