#include "pshield/synth/winning.hpp"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/graphml.hpp>
#include <map>
#include <sstream>

#include "pshield/models/error.hpp"

namespace pshield {

namespace {

std::string state_label(const Scenario& sc, const JointState& s) {
  std::string out;
  for (std::size_t i = 0; i < s.positions.size(); ++i) {
    if (i) out += ' ';
    out += sc.agents()[i].name + (s.on_grid[i] ? "" : "(gone)") + to_string(sc.grid().coord(s.positions[i]));
  }
  if (!s.coin_present.empty()) {
    out += " coins:";
    for (auto b : s.coin_present) out += b ? '1' : '0';
  }
  return out;
}

std::string action_label(const std::vector<Action>& a) {
  std::string out;
  for (std::size_t i = 0; i < a.size(); ++i) out += (i ? "," : "") + std::string(to_string(a[i]));
  return out;
}

// Agent i's choices at s: an action for each distinct attempted target (what
// the shield allows; unshielded agents try every move). An attempt into a
// wall or a present hazard is kept: the world leaves the agent in place, and
// the transition is marked unsafe.
struct Choice {
  Cell target;
  Action action;
  bool unsafe;
};

std::vector<Choice> choices(const Shield& shield, const JointState& s, std::size_t i, ObservationBuffer& buf) {
  const Scenario& sc = shield.scenario();
  std::vector<Choice> out{{s.positions[i], Action::stay, false}};
  if (s.on_grid[i] == 0 || agent_done(sc, s, i)) return out;
  const AgentSpec& a = sc.agents()[i];
  const ActionMask mask = a.shielded ? shield.allowed(shield.observe(i, s, buf)) : ActionMask{0xFFFF};
  for (Action m : a.motion.moves()) {
    if ((mask & (ActionMask{1} << static_cast<int>(m))) == 0) continue;
    const auto t = a.motion.step(sc.grid(), s.positions[i], m);
    const bool unsafe = !t || is_hazard_for(sc, i, *t, s.coin_present);
    out.push_back({unsafe ? s.positions[i] : *t, m, unsafe});
  }
  return out;
}

}  // namespace

JointGraph build_joint_graph(const Shield& shield, Initial initial, std::size_t max_states) {
  const Scenario& sc = shield.scenario();
  const Grid& g = sc.grid();
  const std::size_t n = sc.agents().size();
  JointGraph out;
  std::map<std::tuple<std::vector<Cell>, std::vector<std::uint8_t>, std::vector<std::uint8_t>>, std::uint32_t> index;
  auto add = [&](const JointState& s, std::uint32_t level) -> std::uint32_t {
    auto key = std::make_tuple(s.positions, s.coin_present, s.on_grid);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    if (out.states.size() >= max_states) {
      throw Error(errc::verify_budget, {},
                  "the joint graph exceeds " + std::to_string(max_states) +
                      " states; graph exports are for small instances (certify counts larger ones)");
    }
    const auto id = static_cast<std::uint32_t>(out.states.size());
    index.emplace(std::move(key), id);
    out.states.push_back(s);
    out.level.push_back(level);
    return id;
  };
  if (initial == Initial::given) {
    add(initial_state(sc), 0);
  } else {
    JointState s = initial_state(sc);
    std::vector<Cell> free;
    for (Cell c = 0; c < g.cell_count(); ++c) {
      if (g.is_free(c) && !sc.coin_at(c)) free.push_back(c);
    }
    std::vector<std::size_t> r(n, 0);
    while (!free.empty()) {
      for (std::size_t i = 0; i < n; ++i) s.positions[i] = free[r[i]];
      if (sc.episode().on_done == OnDone::vanish) {
        for (std::size_t i = 0; i < n; ++i) s.on_grid[i] = agent_done(sc, s, i) ? 0 : 1;
      }
      if (!check_state(sc, s)) add(s, 0);
      std::size_t k = 0;
      while (k < n && ++r[k] == free.size()) r[k++] = 0;
      if (k == n) break;
    }
  }
  out.level_sizes.push_back(out.states.size());
  ObservationBuffer buf;
  std::size_t begin = 0;
  for (std::uint32_t level = 0;; ++level) {
    const std::size_t end = out.states.size();
    for (std::size_t id = begin; id < end; ++id) {
      const JointState s = out.states[id];
      std::vector<std::vector<Choice>> per(n);
      for (std::size_t i = 0; i < n; ++i) per[i] = choices(shield, s, i, buf);
      std::vector<std::size_t> pick(n, 0);
      for (;;) {
        std::vector<Action> acts(n);
        bool attempts_unsafe = false;
        for (std::size_t i = 0; i < n; ++i) {
          acts[i] = per[i][pick[i]].action;
          attempts_unsafe = attempts_unsafe || per[i][pick[i]].unsafe;
        }
        const StepResult r = step(sc, s, acts);
        const bool safe = !attempts_unsafe && r.conflicts.empty() && !check_state(sc, r.next);
        const std::uint32_t to = add(r.next, level + 1);
        out.edges.push_back({static_cast<std::uint32_t>(id), to, acts, safe});
        std::size_t k = 0;
        while (k < n && ++pick[k] == per[k].size()) pick[k++] = 0;
        if (k == n) break;
      }
    }
    if (out.states.size() == end) break;
    // States first reached through an unsafe transition are not expanded.
    begin = end;
    out.level_sizes.push_back(out.states.size());
  }
  return out;
}

std::string joint_graph_dot(const Scenario& sc, const JointGraph& graph) {
  std::ostringstream out;
  out << "digraph \"" << sc.name() << "\" {\n  node [shape=box, fontname=monospace];\n";
  for (std::size_t i = 0; i < graph.states.size(); ++i) {
    out << "  s" << i << " [label=\"" << state_label(sc, graph.states[i]) << "\\nW_" << graph.level[i] << "\""
        << (graph.level[i] == 0 ? ", style=bold" : "") << "];\n";
  }
  for (const auto& e : graph.edges) {
    out << "  s" << e.from << " -> s" << e.to << " [label=\"" << action_label(e.actions) << "\""
        << (e.safe ? "" : ", color=red") << "];\n";
  }
  out << "}\n";
  return out.str();
}

std::string joint_graph_graphml(const Scenario& sc, const JointGraph& graph) {
  struct VertexProps {
    std::string label;
    int level = 0;
  };
  struct EdgeProps {
    std::string actions;
    bool safe = true;
  };
  using G = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, VertexProps, EdgeProps>;
  G g(graph.states.size());
  for (std::size_t i = 0; i < graph.states.size(); ++i) {
    g[i].label = state_label(sc, graph.states[i]);
    g[i].level = static_cast<int>(graph.level[i]);
  }
  for (const auto& e : graph.edges) boost::add_edge(e.from, e.to, EdgeProps{action_label(e.actions), e.safe}, g);
  boost::dynamic_properties dp;
  dp.property("label", boost::get(&VertexProps::label, g));
  dp.property("level", boost::get(&VertexProps::level, g));
  dp.property("actions", boost::get(&EdgeProps::actions, g));
  dp.property("safe", boost::get(&EdgeProps::safe, g));
  std::ostringstream out;
  boost::write_graphml(out, g, dp, true);
  return out.str();
}

}  // namespace pshield
