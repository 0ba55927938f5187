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

  // Single agents: walls and hazards, under every presence of the coins
  // within one step. Agents that share motion model, sensing range and task
  // colour behave alike alone; one representative of each is checked, on the
  // shield restricted to it.
  std::vector<std::size_t> representatives;
  auto colour_of = [&](std::size_t i) {
    const auto* t = std::get_if<CoinTask>(&agents[i].task);
    return t ? t->colour : std::string();
  };
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const bool seen = std::any_of(representatives.begin(), representatives.end(), [&](std::size_t r) {
      return agents[r].motion == agents[i].motion && agents[r].sensing_range == agents[i].sensing_range &&
             colour_of(r) == colour_of(i);
    });
    if (!seen) representatives.push_back(i);
  }
  ObservationBuffer buf;
  for (std::size_t i : representatives) {
    const std::size_t one[] = {i};
    const S alone = shield.restricted_to(one);
    JointState s;
    s.positions.assign(1, 0);
    s.on_grid.assign(1, 1);
    s.coin_present.assign(sc.coins().size(), 1);
    SingleResult single{i, 0, std::nullopt, 0};
    const MotionModel m = agents[i].motion;
    for (Cell p = 0; p < g.cell_count() && !single.witness; ++p) {
      if (!g.is_free(p)) continue;
      std::vector<std::size_t> near;
      for (std::size_t c = 0; c < sc.coins().size(); ++c) {
        if (m.distance(g.coord(p), g.coord(sc.coins()[c].cell)) <= 1 && sc.coins()[c].cell != p) near.push_back(c);
      }
      s.positions[0] = p;
      for (std::uint64_t subset = 0; subset < (std::uint64_t{1} << near.size()) && !single.witness; ++subset) {
        std::fill(s.coin_present.begin(), s.coin_present.end(), std::uint8_t{1});
        for (std::size_t k = 0; k < near.size(); ++k) s.coin_present[near[k]] = (subset >> k) & 1U;
        ++single.configurations;
        const ActionMask mask = alone.allowed(alone.observe(0, s, buf));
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
      // The shield of just these two agents; they observe each other through
      // the shield's own observe(). Coins are all absent: the most permissive
      // beliefs (present coins only remove moves, and hazards are the single
      // agents' part above).
      const std::size_t two[] = {i, j};
      const S pair = shield.restricted_to(two);
      const Scenario& psc = pair.scenario();
      // Under on_done "stay" with parked "static" a finished agent only stays
      // and its observers forbid only its cell (THEOREM.md, Lemma 4b), so
      // besides (mobile, mobile) the pair premise covers (mobile, parked) and
      // (parked, mobile). (parked, parked) needs no check: both stay on
      // distinct cells.
      const bool parks = psc.parks_done_agents();
      JointState s;
      s.positions.assign(2, 0);
      s.coin_present.assign(sc.coins().size(), 0);
      PairResult pr{ka, kb, 0, 0, std::nullopt};
      std::vector<Action> ai;
      std::vector<Action> aj;
      constexpr ActionMask kStayOnly = ActionMask{1} << static_cast<int>(Action::stay);
      for (Cell p = 0; p < g.cell_count() && !pr.witness; ++p) {
        if (!g.is_free(p)) continue;
        const Coord cp = g.coord(p);
        for (std::int64_t dy = -2; dy <= 2 && !pr.witness; ++dy) {
          for (std::int64_t dx = -2; dx <= 2 && !pr.witness; ++dx) {
            const Coord cq{cp.x + dx, cp.y + dy};
            if ((dx == 0 && dy == 0) || !g.is_free(cq)) continue;
            const Cell q = g.index(cq);
            s.positions[0] = p;
            s.positions[1] = q;
            s.on_grid.assign(2, 1);
            // Premise: observe() flags a neighbour parked exactly when it is
            // done and parking applies. Checked on the observations below
            // (every coin absent) and, when there are coins, once more with
            // every coin present, so that coin agents are seen both done and
            // not done.
            auto check_flags = [&](const Observation& o) {
              for (const Neighbour& n : o.neighbours) {
                if (n.parked != (parks && agent_done(psc, s, n.agent))) {
                  inconclusive("the shield's observation flags agent \"" + psc.agents()[n.agent].name + "\" " +
                               (n.parked ? "parked" : "not parked") + " at " + to_string(g.coord(n.cell)) +
                               ", but it is " + (n.parked ? "not done" : "done and parks"));
                }
              }
            };
            if (!sc.coins().empty()) {
              std::fill(s.coin_present.begin(), s.coin_present.end(), std::uint8_t{1});
              check_flags(pair.observe(0, s, buf));
              check_flags(pair.observe(1, s, buf));
              std::fill(s.coin_present.begin(), s.coin_present.end(), std::uint8_t{0});
            }
            // Neighbours as the shield's observe() senses them, with the
            // parked flag set as the configuration says (not derived from
            // the coins, which are all absent here); no coin believed present,
            // whatever the range (the most permissive case).
            auto permissive = [&](std::size_t who, bool other_parked, bool check = false) {
              Observation o = pair.observe(who, s, buf);
              if (check) check_flags(o);
              std::fill(buf.coin_believed.begin(), buf.coin_believed.end(), std::uint8_t{0});
              for (Neighbour& n : buf.neighbours) n.parked = other_parked;
              return pair.allowed(o);
            };
            const ActionMask mask_i = permissive(0, false, true);
            const ActionMask mask_j = permissive(1, false, true);
            const ActionMask parked_i = parks ? permissive(0, true) : mask_i;  // i's mask, j parked
            const ActionMask parked_j = parks ? permissive(1, true) : mask_j;
            // Monotonicity at this configuration: seeing the other agent may
            // only remove actions, and a mobile neighbour removes at least
            // those a parked one does.
            s.on_grid = {1, 0};
            const ActionMask alone_i = permissive(0, false);
            s.on_grid = {0, 1};
            const ActionMask alone_j = permissive(1, false);
            s.on_grid.assign(2, 1);
            if ((mask_i & ~alone_i) != 0 || (mask_j & ~alone_j) != 0 || (parked_i & ~alone_i) != 0 ||
                (parked_j & ~alone_j) != 0 || (mask_i & ~parked_i) != 0 || (mask_j & ~parked_j) != 0) {
              inconclusive("the shield is not monotone: seeing a neighbour allows a move it forbids alone at " +
                           to_string(cp));
            }
            // (mobile, mobile), then (mobile, parked) and (parked, mobile): a
            // parked agent's only action is stay.
            const std::pair<ActionMask, ActionMask> configs[] = {
                {mask_i, mask_j}, {parked_i, kStayOnly}, {kStayOnly, parked_j}};
            const std::size_t n_configs = parks ? 3 : 1;
            for (std::size_t c = 0; c < n_configs && !pr.witness; ++c) {
              ++pr.configurations;
              if (c > 0) ++pr.parked_configurations;
              const auto ti = targets_of(g, mi, p, configs[c].first, &ai);
              const auto tj = targets_of(g, mj, q, configs[c].second, &aj);
              for (std::size_t x = 0; x < ti.size() && !pr.witness; ++x) {
                for (std::size_t y = 0; y < tj.size() && !pr.witness; ++y) {
                  if (ti[x] == std::numeric_limits<Cell>::max() || tj[y] == std::numeric_limits<Cell>::max()) {
                    continue;
                  }
                  if (ti[x] == tj[y]) {
                    pr.witness = PairWitness{p, q, ai[x], aj[y], ViolationKind::vertex_conflict, c == 2, c == 1};
                  } else if (ti[x] == q && tj[y] == p) {
                    pr.witness = PairWitness{p, q, ai[x], aj[y], ViolationKind::swap, c == 2, c == 1};
                  }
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
                     std::string(to_string(pr.witness->second_action)) + ")" +
                     (pr.witness->first_parked    ? ", the first parked"
                      : pr.witness->second_parked ? ", the second parked"
                                                  : ""));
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
