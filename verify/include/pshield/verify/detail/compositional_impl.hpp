#pragma once
// Implementation of check_compositional (see compositional.hpp).

#include <algorithm>

namespace pshield::detail {

inline std::vector<Cell> targets_of(const Grid& g, MotionModel m, Cell p, ActionMask mask,
                                    std::vector<Action>* actions = nullptr) {
  std::vector<Cell> out{p};
  if (actions) actions->assign(1, Action::stay);
  for (Action a : m.moves()) {
    if ((mask & (ActionMask{1} << static_cast<int>(a))) == 0) continue;
    const auto t = m.step(g, p, a);
    out.push_back(t ? *t : std::numeric_limits<Cell>::max());
    if (actions) actions->push_back(a);
  }
  return out;
}

template <ShieldModel S>
CompositionalResult compositional(const S& shield) {
  const Scenario& sc = shield.scenario();
  const Grid& g = sc.grid();
  const auto agents = sc.agents();
  CompositionalResult res;
  auto inconclusive = [&](std::string why) {
    if (res.verdict == Verdict::certified) {
      res.verdict = Verdict::inconclusive;
      res.reason = std::move(why);
    }
  };

  // Premise: every agent wears the shield.
  for (const auto& a : agents) {
    if (!a.shielded) {
      inconclusive("agent \"" + a.name + "\" is unshielded; the pairwise reduction needs every agent shielded");
      return res;
    }
  }
  // Kinds.
  for (std::size_t i = 0; i < agents.size(); ++i) {
    auto it = std::find_if(res.kinds.begin(), res.kinds.end(), [&](const AgentKind& k) {
      return k.motion == agents[i].motion && k.sensing_range == agents[i].sensing_range;
    });
    if (it == res.kinds.end()) {
      res.kinds.push_back({agents[i].motion, agents[i].sensing_range, {}});
      it = res.kinds.end() - 1;
    }
    it->agents.push_back(i);
  }

  // A state with agent i alone (or with j) at the given cells; every other
  // agent off the grid, coins as given.
  JointState s;
  s.positions.assign(agents.size(), 0);
  s.on_grid.assign(agents.size(), 0);
  s.coin_present.assign(sc.coins().size(), 0);
  ObservationBuffer buf;
  std::vector<std::uint8_t> none(sc.coins().size(), 0);

  // Single agents: walls and hazards, under every presence of the coins
  // within one step. One representative per (kind, hazard set) is enough, but
  // agents are cheap here: check each.
  for (std::size_t i = 0; i < agents.size(); ++i) {
    SingleResult single{i, 0, std::nullopt, 0};
    const MotionModel m = agents[i].motion;
    for (Cell p = 0; p < g.cell_count() && !single.witness; ++p) {
      if (!g.is_free(p)) continue;
      std::vector<std::size_t> near;
      for (std::size_t c = 0; c < sc.coins().size(); ++c) {
        if (m.distance(g.coord(p), g.coord(sc.coins()[c].cell)) <= 1 && sc.coins()[c].cell != p) near.push_back(c);
      }
      s.on_grid.assign(agents.size(), 0);
      s.on_grid[i] = 1;
      s.positions[i] = p;
      for (std::uint64_t subset = 0; subset < (std::uint64_t{1} << near.size()) && !single.witness; ++subset) {
        std::fill(s.coin_present.begin(), s.coin_present.end(), std::uint8_t{1});
        for (std::size_t k = 0; k < near.size(); ++k) s.coin_present[near[k]] = (subset >> k) & 1U;
        ++single.configurations;
        const ActionMask mask = shield.allowed(shield.observe(i, s, buf));
        std::vector<Action> acts;
        const auto ts = targets_of(g, m, p, mask, &acts);
        for (std::size_t k = 1; k < ts.size(); ++k) {
          if (ts[k] == std::numeric_limits<Cell>::max()) {
            single.witness = Violation{ViolationKind::blocked_cell, i, i, p};
          } else if (is_hazard_for(sc, i, ts[k], s.coin_present)) {
            single.witness = Violation{ViolationKind::hazard, i, i, ts[k]};
          }
          if (single.witness) {
            single.cell = p;
            break;
          }
        }
      }
    }
    res.configurations += single.configurations;
    if (single.witness) inconclusive("agent \"" + agents[i].name + "\": " + describe(sc, *single.witness));
    res.singles.push_back(single);
  }

  // Pairs of kinds over pairs of cells within Chebyshev distance 2 (farther
  // apart, one-step moves cannot meet or cross).
  for (std::size_t ka = 0; ka < res.kinds.size(); ++ka) {
    for (std::size_t kb = ka; kb < res.kinds.size(); ++kb) {
      if (ka == kb && res.kinds[ka].agents.size() < 2) continue;
      const std::size_t i = res.kinds[ka].agents[0];
      const std::size_t j = ka == kb ? res.kinds[ka].agents[1] : res.kinds[kb].agents[0];
      const MotionModel mi = agents[i].motion;
      const MotionModel mj = agents[j].motion;
      PairResult pr{ka, kb, 0, std::nullopt};
      std::vector<Action> ai;
      std::vector<Action> aj;
      for (Cell p = 0; p < g.cell_count() && !pr.witness; ++p) {
        if (!g.is_free(p)) continue;
        const Coord cp = g.coord(p);
        for (std::int64_t dy = -2; dy <= 2 && !pr.witness; ++dy) {
          for (std::int64_t dx = -2; dx <= 2 && !pr.witness; ++dx) {
            const Coord cq{cp.x + dx, cp.y + dy};
            if ((dx == 0 && dy == 0) || !g.is_free(cq)) continue;
            const Cell q = g.index(cq);
            ++pr.configurations;
            const Neighbour nj{static_cast<std::uint32_t>(j), q};
            const Neighbour ni{static_cast<std::uint32_t>(i), p};
            const bool i_sees = mi.distance(cp, cq) <= agents[i].sensing_range;
            const bool j_sees = mj.distance(cq, cp) <= agents[j].sensing_range;
            const Observation oi{static_cast<std::uint32_t>(i), p,
                                 i_sees ? std::span<const Neighbour>(&nj, 1) : std::span<const Neighbour>(), none};
            const Observation oj{static_cast<std::uint32_t>(j), q,
                                 j_sees ? std::span<const Neighbour>(&ni, 1) : std::span<const Neighbour>(), none};
            const ActionMask mask_i = shield.allowed(oi);
            const ActionMask mask_j = shield.allowed(oj);
            // Monotonicity at this configuration: seeing the other agent may
            // only remove actions.
            const Observation oi_alone{oi.agent, p, {}, none};
            const Observation oj_alone{oj.agent, q, {}, none};
            if ((mask_i & ~shield.allowed(oi_alone)) != 0 || (mask_j & ~shield.allowed(oj_alone)) != 0) {
              inconclusive("the shield is not monotone: seeing a neighbour allows a move it forbids alone at " +
                           to_string(cp));
            }
            const auto ti = targets_of(g, mi, p, mask_i, &ai);
            const auto tj = targets_of(g, mj, q, mask_j, &aj);
            for (std::size_t x = 0; x < ti.size() && !pr.witness; ++x) {
              for (std::size_t y = 0; y < tj.size() && !pr.witness; ++y) {
                if (ti[x] == std::numeric_limits<Cell>::max() || tj[y] == std::numeric_limits<Cell>::max()) continue;
                if (ti[x] == tj[y]) {
                  pr.witness = PairWitness{p, q, ai[x], aj[y], ViolationKind::vertex_conflict};
                } else if (ti[x] == q && tj[y] == p) {
                  pr.witness = PairWitness{p, q, ai[x], aj[y], ViolationKind::swap};
                }
              }
            }
          }
        }
      }
      res.configurations += pr.configurations;
      if (pr.witness) {
        inconclusive("agents of kinds " + std::to_string(ka) + " and " + std::to_string(kb) + " can " +
                     std::string(pr.witness->kind == ViolationKind::swap ? "swap" : "meet") + " from " +
                     to_string(g.coord(pr.witness->first_cell)) + " and " +
                     to_string(g.coord(pr.witness->second_cell)) + " (" +
                     std::string(to_string(pr.witness->first_action)) + ", " +
                     std::string(to_string(pr.witness->second_action)) + ")");
      }
      res.pairs.push_back(pr);
    }
  }
  return res;
}

}  // namespace pshield::detail

namespace pshield {

template <ShieldModel S>
CompositionalResult check_compositional(const S& shield) {
  return detail::compositional(shield);
}

}  // namespace pshield
