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

// The phases of compositional() below, which decides the premises of
// proofs/THEOREM.md, Lemma 4 on the real map, as its remark (iv) says.

// A premise or a check failed: the verdict is inconclusive, and the first
// failure found stays the reason.
inline void mark_inconclusive(CompositionalResult& res, std::string why) {
  if (res.verdict == Verdict::certified) {
    res.verdict = Verdict::inconclusive;
    res.reason = std::move(why);
  }
}

// Premise (H1) of Lemma 4 (its remark (ii)): every agent wears the shield.
inline bool every_agent_shielded(std::span<const AgentSpec> agents, CompositionalResult& res) {
  for (const auto& a : agents) {
    if (!a.shielded) {
      mark_inconclusive(res,
                        "agent \"" + a.name + "\" is unshielded; the pairwise reduction needs every agent shielded");
      return false;
    }
  }
  return true;
}

// The kinds (motion model, sensing range), in the order of their first
// agents: by Lemma 4, remark (iv), one representative pair per pair of kinds
// decides the pair premise PP for all pairs of agents of those kinds.
inline std::vector<AgentKind> agent_kinds(std::span<const AgentSpec> agents) {
  std::vector<AgentKind> kinds;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    auto it = std::find_if(kinds.begin(), kinds.end(), [&](const AgentKind& k) {
      return k.motion == agents[i].motion && k.sensing_range == agents[i].sensing_range;
    });
    if (it == kinds.end()) {
      kinds.push_back({agents[i].motion, agents[i].sensing_range, {}});
      it = kinds.end() - 1;
    }
    it->agents.push_back(i);
  }
  return kinds;
}

// The single-agent representatives: agents that share motion model, sensing
// range and task colour behave alike alone, so the first of each is checked.
inline std::vector<std::size_t> single_representatives(std::span<const AgentSpec> agents) {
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
  return representatives;
}

// The one-agent part of Lemma 4's proof, Lemma 1(c) checked rather than
// assumed: agent i alone, on the shield restricted to it, on every free cell
// and under every presence of the coins within one step, is never allowed
// into a wall or a present hazard. Stops at the first witness.
template <ShieldModel S>
SingleResult check_single(const S& shield, std::size_t i, ObservationBuffer& buf) {
  const Scenario& sc = shield.scenario();
  const Grid& g = sc.grid();
  const std::size_t one[] = {i};
  const S alone = shield.restricted_to(one);
  JointState s;
  s.positions.assign(1, 0);
  s.on_grid.assign(1, 1);
  s.coin_present.assign(sc.coins().size(), 1);
  SingleResult single{i, 0, std::nullopt, 0};
  const MotionModel m = sc.agents()[i].motion;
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
  return single;
}

// What the pair's shield allows each of its two agents at one configuration
// of cells: with the other agent flagged mobile, and flagged parked.
struct PairMasks {
  ActionMask mask_i;
  ActionMask mask_j;
  ActionMask parked_i;  // i's mask, j parked
  ActionMask parked_j;
};

// The allowed sets Allow_i^j and Allow_i^{j,p} of THEOREM.md's pair premise
// at the configuration s (two agents on distinct free cells, every coin
// absent), and the premises the proof of Lemma 4 uses there, checked:
// observe() flags a neighbour parked exactly when it is done and parking
// applies (Lemma 3a; Lemma 5a needs the flag tied to Done), and monotonicity
// (Lemma 2): seeing the other agent only removes actions, and a mobile
// neighbour removes at least those a parked one does.
template <ShieldModel S>
PairMasks pair_masks(const Scenario& sc, const S& pair, bool parks, JointState& s, Coord cp, ObservationBuffer& buf,
                     CompositionalResult& res) {
  const Grid& g = sc.grid();
  const Scenario& psc = pair.scenario();
  // Premise: observe() flags a neighbour parked exactly when it is
  // done and parking applies. Checked on the observations below
  // (every coin absent) and, when there are coins, once more with
  // every coin present, so that coin agents are seen both done and
  // not done.
  auto check_flags = [&](const Observation& o) {
    for (const Neighbour& n : o.neighbours) {
      if (n.parked != (parks && agent_done(psc, s, n.agent))) {
        mark_inconclusive(res, "the shield's observation flags agent \"" + psc.agents()[n.agent].name + "\" " +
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
  PairMasks m{};
  m.mask_i = permissive(0, false, true);
  m.mask_j = permissive(1, false, true);
  m.parked_i = parks ? permissive(0, true) : m.mask_i;
  m.parked_j = parks ? permissive(1, true) : m.mask_j;
  // Monotonicity at this configuration: seeing the other agent may
  // only remove actions, and a mobile neighbour removes at least
  // those a parked one does.
  s.on_grid = {1, 0};
  const ActionMask alone_i = permissive(0, false);
  s.on_grid = {0, 1};
  const ActionMask alone_j = permissive(1, false);
  s.on_grid.assign(2, 1);
  if ((m.mask_i & ~alone_i) != 0 || (m.mask_j & ~alone_j) != 0 || (m.parked_i & ~alone_i) != 0 ||
      (m.parked_j & ~alone_j) != 0 || (m.mask_i & ~m.parked_i) != 0 || (m.mask_j & ~m.parked_j) != 0) {
    mark_inconclusive(
        res, "the shield is not monotone: seeing a neighbour allows a move it forbids alone at " + to_string(cp));
  }
  return m;
}

// The pair premise at one configuration: no pair of allowed moves, of i from
// p and j from q, meets in a cell or swaps (Bad_2 of THEOREM.md, Lemma 3).
// The first such pair of moves, in the order of the moves, or none. `parked`
// is the configuration: 0 both mobile, 1 j parked, 2 i parked.
inline std::optional<PairWitness> pair_conflict(const Grid& g, MotionModel mi, MotionModel mj, Cell p, Cell q,
                                                ActionMask allowed_i, ActionMask allowed_j, std::size_t parked,
                                                std::vector<Action>& ai, std::vector<Action>& aj) {
  const auto ti = targets_of(g, mi, p, allowed_i, &ai);
  const auto tj = targets_of(g, mj, q, allowed_j, &aj);
  for (std::size_t x = 0; x < ti.size(); ++x) {
    for (std::size_t y = 0; y < tj.size(); ++y) {
      if (ti[x] == std::numeric_limits<Cell>::max() || tj[y] == std::numeric_limits<Cell>::max()) {
        continue;
      }
      if (ti[x] == tj[y]) {
        return PairWitness{p, q, ai[x], aj[y], ViolationKind::vertex_conflict, parked == 2, parked == 1};
      }
      if (ti[x] == q && tj[y] == p) {
        return PairWitness{p, q, ai[x], aj[y], ViolationKind::swap, parked == 2, parked == 1};
      }
    }
  }
  return std::nullopt;
}

// The two-agent part of Lemma 4's proof for the kinds ka and kb: the pair
// premise PP (case (a)) and, under Park, the parked pair premise PP^p both
// ways (case (b); Lemma 5a), on the shield of one representative pair, over
// every pair of free cells within Chebyshev distance 2 (farther apart,
// one-step moves cannot meet or cross: remark (iv)). Stops at the first
// witness.
template <ShieldModel S>
PairResult check_pair(const S& shield, std::size_t ka, std::size_t kb, ObservationBuffer& buf,
                      CompositionalResult& res) {
  const Scenario& sc = shield.scenario();
  const Grid& g = sc.grid();
  const auto agents = sc.agents();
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
  // and its observers forbid only its cell (THEOREM.md, Lemma 4, case (b)), so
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
        const PairMasks m = pair_masks(sc, pair, parks, s, cp, buf, res);
        // (mobile, mobile), then (mobile, parked) and (parked, mobile): a
        // parked agent's only action is stay.
        const std::pair<ActionMask, ActionMask> configs[] = {
            {m.mask_i, m.mask_j}, {m.parked_i, kStayOnly}, {kStayOnly, m.parked_j}};
        const std::size_t n_configs = parks ? 3 : 1;
        for (std::size_t c = 0; c < n_configs && !pr.witness; ++c) {
          ++pr.configurations;
          if (c > 0) ++pr.parked_configurations;
          pr.witness = pair_conflict(g, mi, mj, p, q, configs[c].first, configs[c].second, c, ai, aj);
        }
      }
    }
  }
  res.configurations += pr.configurations;
  if (pr.witness) {
    mark_inconclusive(res, "agents of kinds " + std::to_string(ka) + " and " + std::to_string(kb) + " can " +
                               std::string(pr.witness->kind == ViolationKind::swap ? "swap" : "meet") + " from " +
                               to_string(g.coord(pr.witness->first_cell)) + " and " +
                               to_string(g.coord(pr.witness->second_cell)) + " (" +
                               std::string(to_string(pr.witness->first_action)) + ", " +
                               std::string(to_string(pr.witness->second_action)) + ")" +
                               (pr.witness->first_parked    ? ", the first parked"
                                : pr.witness->second_parked ? ", the second parked"
                                                            : ""));
  }
  return pr;
}

// THEOREM.md, Lemma 4 (with remark (iv)): premise (H1), then the one-agent
// part (Lemma 1(c)) per single-agent representative, then the two-agent part
// (PP, and PP^p under Park) per pair of kinds that two agents form: every
// pair of distinct kinds, and a kind with itself when it has two agents or
// more. A failure makes the verdict inconclusive (the first one found is the
// reason); the other checks still run, each up to its own first witness.
template <ShieldModel S>
CompositionalResult compositional(const S& shield) {
  const Scenario& sc = shield.scenario();
  const auto agents = sc.agents();
  CompositionalResult res;
  if (!every_agent_shielded(agents, res)) return res;
  res.kinds = agent_kinds(agents);
  ObservationBuffer buf;
  for (std::size_t i : single_representatives(agents)) {
    const SingleResult single = check_single(shield, i, buf);
    res.configurations += single.configurations;
    if (single.witness) mark_inconclusive(res, "agent \"" + agents[i].name + "\": " + describe(sc, *single.witness));
    res.singles.push_back(single);
  }
  for (std::size_t ka = 0; ka < res.kinds.size(); ++ka) {
    for (std::size_t kb = ka; kb < res.kinds.size(); ++kb) {
      if (ka == kb && res.kinds[ka].agents.size() < 2) continue;
      res.pairs.push_back(check_pair(shield, ka, kb, buf, res));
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
