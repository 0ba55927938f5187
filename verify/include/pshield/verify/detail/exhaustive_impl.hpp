#pragma once
// Implementation of check_exhaustive (see exhaustive.hpp). Not a public header.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <mutex>
#include <new>
#include <system_error>
#include <thread>

#include "pshield/models/assert.hpp"
#include "pshield/models/error.hpp"

namespace pshield::detail {

// A state count for a message: an integer with grouped thousands
// ("10,556,001"), or "about 1.23e+25" beyond 64 bits.
inline std::string state_count_text(long double n) {
  if (n >= 1.8e19L) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "about %.3Lg", n);
    return buf;
  }
  const std::string digits = std::to_string(static_cast<std::uint64_t>(n));
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

// The perfect mixed-radix numbering of joint states.
class StateCodec {
 public:
  explicit StateCodec(const Scenario& sc) : n_(sc.agents().size()), coins_(sc.coins().size()) {
    const Grid& g = sc.grid();
    rank_.assign(g.cell_count(), kNone);
    for (Cell c = 0; c < g.cell_count(); ++c) {
      if (g.is_free(c)) {
        rank_[c] = static_cast<std::uint32_t>(cell_.size());
        cell_.push_back(c);
      }
    }
    vanish_ = sc.episode().on_done == OnDone::vanish;
    flag_bits_ = coins_ + (vanish_ ? n_ : 0);
    long double space = 1;
    pow_.assign(n_ + 1, 1);
    for (std::size_t i = 0; i < n_; ++i) {
      space *= static_cast<long double>(cell_.size());
      if (i + 1 <= n_ && space < 1.8e19L) pow_[i + 1] = static_cast<std::uint64_t>(space);
    }
    space *= std::pow(2.0L, static_cast<long double>(flag_bits_));
    space_ = space;
  }

  static constexpr std::uint32_t kNone = UINT32_MAX;

  [[nodiscard]] long double space() const noexcept { return space_; }
  [[nodiscard]] std::uint64_t free_cells() const noexcept { return cell_.size(); }
  [[nodiscard]] std::uint32_t rank(Cell c) const noexcept { return rank_[c]; }
  [[nodiscard]] Cell cell(std::uint32_t r) const noexcept { return cell_[r]; }
  [[nodiscard]] std::uint64_t stride(std::size_t agent) const noexcept { return pow_[agent]; }
  [[nodiscard]] std::uint64_t flag_stride() const noexcept { return pow_[n_]; }
  [[nodiscard]] bool has_flags() const noexcept { return flag_bits_ > 0; }

  [[nodiscard]] std::uint64_t flags(const JointState& s) const {
    std::uint64_t f = 0;
    for (std::size_t c = 0; c < coins_; ++c) f |= std::uint64_t{s.coin_present[c] != 0} << c;
    if (vanish_) {
      for (std::size_t i = 0; i < n_; ++i) f |= std::uint64_t{s.on_grid[i] != 0} << (coins_ + i);
    }
    return f;
  }

  [[nodiscard]] std::uint64_t encode(const JointState& s) const {
    std::uint64_t idx = flags(s) * pow_[n_];
    for (std::size_t i = 0; i < n_; ++i) idx += rank_[s.positions[i]] * pow_[i];
    return idx;
  }

  void decode(std::uint64_t idx, JointState& s) const {
    s.positions.resize(n_);
    s.coin_present.resize(coins_);
    s.on_grid.assign(n_, 1);
    const std::uint64_t f = idx / pow_[n_];
    std::uint64_t rest = idx % pow_[n_];
    const std::uint64_t base = cell_.size();
    for (std::size_t i = 0; i < n_; ++i) {
      s.positions[i] = cell_[rest % base];
      rest /= base;
    }
    for (std::size_t c = 0; c < coins_; ++c) s.coin_present[c] = static_cast<std::uint8_t>((f >> c) & 1U);
    if (vanish_) {
      for (std::size_t i = 0; i < n_; ++i) s.on_grid[i] = static_cast<std::uint8_t>((f >> (coins_ + i)) & 1U);
    }
  }

  [[nodiscard]] std::size_t coin_bits() const noexcept { return coins_; }
  [[nodiscard]] bool vanish() const noexcept { return vanish_; }

 private:
  std::size_t n_;
  std::size_t coins_;
  bool vanish_ = false;
  std::size_t flag_bits_ = 0;
  std::vector<std::uint32_t> rank_;
  std::vector<Cell> cell_;
  std::vector<std::uint64_t> pow_;
  long double space_ = 0;
};

// One agent's possible moves from a state: its distinct targets.
struct Choice {
  Cell target;
  Action action;
  std::int32_t collects;  // coin index collected by this move, -1 for none
};

template <ShieldModel S>
class Exhaustive {
 public:
  Exhaustive(const S& shield, const ExhaustiveOptions& options)
      : shield_(shield), sc_(shield.scenario()), opt_(options), codec_(sc_), n_(sc_.agents().size()) {
    for (std::size_t i = 0; i < n_; ++i) {
      std::uint64_t m = 0;
      if (const auto* t = std::get_if<CoinTask>(&sc_.agents()[i].task)) {
        // More than 63 coins never fit the index (set_up() refuses them); keep
        // the shifts defined meanwhile.
        for (std::size_t c = 0; c < std::min<std::size_t>(sc_.coins().size(), 63); ++c) {
          if (sc_.coins()[c].colour == t->colour) m |= std::uint64_t{1} << c;
        }
      }
      colour_mask_.push_back(m);
    }
  }

  ExhaustiveResult run();

 private:
  static constexpr std::uint8_t kUnseen = 255;

  // A violation: the state's index, and the joint action that violates.
  using Witness = std::pair<std::uint64_t, std::vector<Action>>;

  struct Workspace {
    JointState state;
    ObservationBuffer buf;
    std::vector<std::vector<Choice>> choices;
    std::vector<std::uint64_t> next;
    std::uint64_t transitions = 0;
    std::uint64_t enumerated = 0;
    std::uint64_t new_states = 0;
    // The violation found with the smallest state index in this level.
    std::optional<Witness> witness;
  };

  // The states of the level being expanded: a sorted list of state indices,
  // or, when that list would be large, implicit: every index whose level
  // byte is `byte`.
  struct Frontier {
    std::vector<std::uint64_t> list;
    bool implicit = false;
    std::uint8_t byte = 0;
  };

  bool test_and_set(std::uint64_t idx) {
    const std::uint64_t bit = std::uint64_t{1} << (idx & 63U);
    std::uint64_t& word = visited_[idx >> 6];
    if (opt_.threads <= 1) {
      if (word & bit) return false;
      word |= bit;
      return true;
    }
    return (std::atomic_ref<std::uint64_t>(word).fetch_or(bit, std::memory_order_relaxed) & bit) == 0;
  }

  // A state seen for the first time: its level, and the next frontier while
  // that stays small (beyond frontier_cap_ the next level is found by
  // scanning the level bytes instead, so memory stays ~1.25 bytes per index).
  void record(std::uint64_t idx, std::uint8_t level_byte, Workspace& ws) {
    level_[idx] = level_byte;
    ++ws.new_states;
    if (overflow_.load(std::memory_order_relaxed)) return;
    ws.next.push_back(idx);
    if (ws.next.size() * std::max(1U, opt_.threads) > frontier_cap_) {
      overflow_.store(true, std::memory_order_relaxed);
      std::vector<std::uint64_t>().swap(ws.next);
    }
  }

  // The phases of run(), in its order.
  void set_up(ExhaustiveResult& res);
  void seed(const JointState& s, Frontier& frontier);
  bool seed_given(ExhaustiveResult& res, Frontier& frontier);
  void seed_all(Frontier& frontier);
  void expand_level(const Frontier& frontier, std::uint8_t byte, std::vector<Workspace>& ws);
  std::optional<Witness> next_frontier(Frontier& frontier, std::uint8_t byte, std::vector<Workspace>& ws);
  void tally(ExhaustiveResult& res, const std::vector<Workspace>& ws) const;

  void choices_of(Workspace& ws) const;
  std::optional<std::vector<Action>> find_violation(const Workspace& ws) const;
  void expand(std::uint64_t idx, std::uint8_t level_byte, Workspace& ws);
  void enumerate(std::size_t agent, std::uint64_t partial, std::uint64_t coins, std::uint8_t level_byte, Workspace& ws,
                 std::vector<std::size_t>& pick);
  Counterexample reconstruct(std::uint64_t idx, std::size_t level, const std::vector<Action>& last) const;
  std::uint64_t successor_flags(const Workspace& ws, std::uint64_t coins, const std::vector<std::size_t>& pick) const;

  const S& shield_;
  const Scenario& sc_;
  ExhaustiveOptions opt_;
  StateCodec codec_;
  std::size_t n_;
  std::vector<std::uint64_t> colour_mask_;
  std::vector<std::uint64_t> visited_;
  std::vector<std::uint8_t> level_;
  std::atomic<std::uint64_t> visited_count_{0};
  std::atomic<bool> overflow_{false};
  std::uint64_t space_ = 0;  // the index space, once set_up has checked the budget
  std::uint64_t frontier_cap_ = 0;
  std::uint64_t capacity_ = 0;  // safe states in the flag-free layer (0: not known)
};

template <ShieldModel S>
void Exhaustive<S>::choices_of(Workspace& ws) const {
  const Grid& g = sc_.grid();
  const JointState& s = ws.state;
  ws.choices.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    auto& out = ws.choices[i];
    out.clear();
    out.push_back({s.positions[i], Action::stay, -1});
    if (s.on_grid[i] == 0 || agent_done(sc_, s, i)) continue;
    const AgentSpec& a = sc_.agents()[i];
    ActionMask mask = 0;
    if (a.shielded) {
      mask = shield_.allowed(shield_.observe(i, s, ws.buf));
    } else {
      for (Action m : a.motion.moves()) mask = static_cast<ActionMask>(mask | (ActionMask{1} << static_cast<int>(m)));
    }
    for (Action m : a.motion.moves()) {
      if ((mask & (ActionMask{1} << static_cast<int>(m))) == 0) continue;
      const auto t = a.motion.step(g, s.positions[i], m);
      // An attempted move into a wall or off the map stays a choice: it is
      // a violation the pair checks below report.
      const Cell target = t ? *t : std::numeric_limits<Cell>::max();
      std::int32_t collects = -1;
      if (t) {
        if (const auto c = sc_.coin_at(*t); c && s.coin_present[*c] != 0 && !coin_is_hazard_for(sc_, i, *c)) {
          collects = static_cast<std::int32_t>(*c);
        }
      }
      out.push_back({target, m, collects});
    }
  }
}

template <ShieldModel S>
std::optional<std::vector<Action>> Exhaustive<S>::find_violation(const Workspace& ws) const {
  const JointState& s = ws.state;
  auto witness = [&](std::size_t i, Action ai, std::size_t j, Action aj) {
    std::vector<Action> acts(n_, Action::stay);
    acts[i] = ai;
    acts[j] = aj;
    return acts;
  };
  for (std::size_t i = 0; i < n_; ++i) {
    if (s.on_grid[i] == 0) continue;
    for (const Choice& c : ws.choices[i]) {
      if (c.target == std::numeric_limits<Cell>::max() || is_hazard_for(sc_, i, c.target, s.coin_present)) {
        return witness(i, c.action, i, c.action);
      }
    }
  }
  for (std::size_t i = 0; i < n_; ++i) {
    if (s.on_grid[i] == 0) continue;
    for (std::size_t j = i + 1; j < n_; ++j) {
      if (s.on_grid[j] == 0) continue;
      for (const Choice& ci : ws.choices[i]) {
        for (const Choice& cj : ws.choices[j]) {
          const bool vertex = ci.target == cj.target;
          const bool swap = ci.target == s.positions[j] && cj.target == s.positions[i] && ci.action != Action::stay;
          if (vertex || swap) return witness(i, ci.action, j, cj.action);
        }
      }
    }
  }
  return std::nullopt;
}

template <ShieldModel S>
std::uint64_t Exhaustive<S>::successor_flags(const Workspace& ws, std::uint64_t coins,
                                             const std::vector<std::size_t>& pick) const {
  std::uint64_t f = coins;
  if (codec_.vanish()) {
    for (std::size_t i = 0; i < n_; ++i) {
      bool on = ws.state.on_grid[i] != 0;
      if (on) {
        const Cell t = ws.choices[i][pick[i]].target;
        if (const auto* g = std::get_if<GoalTask>(&sc_.agents()[i].task)) {
          on = t != g->goal;
        } else {
          on = (coins & colour_mask_[i]) != 0;
        }
      }
      f |= std::uint64_t{on} << (codec_.coin_bits() + i);
    }
  }
  return f;
}

template <ShieldModel S>
void Exhaustive<S>::enumerate(std::size_t agent, std::uint64_t partial, std::uint64_t coins, std::uint8_t level_byte,
                              Workspace& ws, std::vector<std::size_t>& pick) {
  const auto& list = ws.choices[agent];
  const std::uint64_t stride = codec_.stride(agent);
  if (agent + 1 == n_ && !codec_.has_flags()) {
    // The hot loop: no flags to compute, only the last digit varies.
    for (const Choice& c : list) {
      const std::uint64_t idx = partial + codec_.rank(c.target) * stride;
      ++ws.enumerated;
      if (test_and_set(idx)) record(idx, level_byte, ws);
    }
    return;
  }
  for (std::size_t k = 0; k < list.size(); ++k) {
    const Choice& c = list[k];
    pick[agent] = k;
    const std::uint64_t p = partial + codec_.rank(c.target) * stride;
    const std::uint64_t next_coins = c.collects >= 0 ? coins & ~(std::uint64_t{1} << c.collects) : coins;
    if (agent + 1 < n_) {
      enumerate(agent + 1, p, next_coins, level_byte, ws, pick);
      continue;
    }
    const std::uint64_t idx = p + successor_flags(ws, next_coins, pick) * codec_.flag_stride();
    ++ws.enumerated;
    if (test_and_set(idx)) record(idx, level_byte, ws);
  }
}

template <ShieldModel S>
void Exhaustive<S>::expand(std::uint64_t idx, std::uint8_t level_byte, Workspace& ws) {
  codec_.decode(idx, ws.state);
  choices_of(ws);
  std::uint64_t product = 1;
  for (const auto& c : ws.choices) product *= c.size();
  ws.transitions += product;
  if (auto v = find_violation(ws)) {
    if (!ws.witness || idx < ws.witness->first) ws.witness.emplace(idx, std::move(*v));
    return;
  }
  // Every successor is safe (no pair conflicts). When every safe state of
  // this layer has been seen, none of them is new: skip generating them.
  if (capacity_ != 0 && visited_count_.load(std::memory_order_relaxed) == capacity_) return;
  std::vector<std::size_t> pick(n_, 0);
  const std::uint64_t coins = codec_.flags(ws.state) & ((std::uint64_t{1} << codec_.coin_bits()) - 1);
  enumerate(0, 0, coins, level_byte, ws, pick);
}

// The search of docs/verification.md, "Exhaustive method": W_0, then
// W_t = Post(W_{t-1}) level by level (proofs/THEOREM.md, section 1.4) up to
// the fixpoint, or up to the first level with a violating state, whose
// counterexample is rebuilt. The figures are those of docs/semantics.md,
// "Joint state, for counting".
template <ShieldModel S>
ExhaustiveResult Exhaustive<S>::run() {
  ExhaustiveResult res;
  set_up(res);
  Frontier frontier;
  if (opt_.initial == Initial::given) {
    if (!seed_given(res, frontier)) return res;  // the start is unsafe: it is the counterexample
  } else {
    seed_all(frontier);
  }
  res.level_sizes.push_back(visited_count_.load());

  const unsigned threads = std::max(1U, opt_.threads);
  std::vector<Workspace> ws(threads);
  std::uint64_t frontier_size = visited_count_.load();
  for (std::size_t level = 0;; ++level) {
    if (opt_.progress) opt_.progress({level, visited_count_.load(), frontier_size, space_});
    const auto byte = static_cast<std::uint8_t>((level + 1) % kUnseen);
    const std::uint64_t before = visited_count_.load();
    expand_level(frontier, byte, ws);
    if (const auto witness = next_frontier(frontier, byte, ws)) {
      res.verdict = Verdict::violated;
      res.depth = level;  // the level whose expansion broke the property
      res.counterexample = reconstruct(witness->first, level, witness->second);
      break;
    }
    frontier_size = visited_count_.load() - before;
    if (frontier_size == 0) {
      res.depth = level;
      break;
    }
    // Sorted frontiers (and implicit ones, scanned in index order) make the
    // order of exploration, and so every reported figure, independent of
    // the number of threads.
    std::sort(frontier.list.begin(), frontier.list.end());
    res.level_sizes.push_back(visited_count_.load());
  }
  tally(res, ws);
  return res;
}

// Set-up and limits (docs/verification.md, "State numbering"): the index
// space within --max-states before anything is allocated
// (pshield.verify.E001 otherwise), the visited bits and level bytes, the
// number of safe states of a flag-free layer (for skipping complete layers,
// "Product structure"), and the largest explicit frontier.
template <ShieldModel S>
void Exhaustive<S>::set_up(ExhaustiveResult& res) {
  if (codec_.space() > static_cast<long double>(opt_.max_states)) {
    throw Error(errc::verify_budget, {},
                "the joint state space has " + state_count_text(codec_.space()) + " states, beyond the budget of " +
                    state_count_text(static_cast<long double>(opt_.max_states)) +
                    " (--max-states); use --method compositional, or raise --max-states (about 1.25 bytes each)");
  }
  space_ = static_cast<std::uint64_t>(codec_.space());
  res.index_space = space_;
  try {
    visited_.assign((space_ + 63) / 64, 0);
    level_.assign(space_, kUnseen);
  } catch (const std::bad_alloc&) {
    throw Error(errc::verify_budget, {},
                "not enough memory for " + state_count_text(static_cast<long double>(space_)) +
                    " joint states; lower --max-states or use --method compositional");
  }
  if (!codec_.has_flags() && opt_.skip_complete_layers) {
    capacity_ = 1;
    for (std::size_t i = 0; i < n_; ++i) capacity_ *= codec_.free_cells() - i;
  }
  frontier_cap_ =
      opt_.frontier_cap != 0 ? opt_.frontier_cap : std::max<std::uint64_t>(std::uint64_t{1} << 16, space_ / 64);
}

// Puts a joint state into W_0 (nothing when it is there already).
template <ShieldModel S>
void Exhaustive<S>::seed(const JointState& s, Frontier& frontier) {
  const std::uint64_t idx = codec_.encode(s);
  if (test_and_set(idx)) {
    level_[idx] = 0;
    visited_count_.fetch_add(1, std::memory_order_relaxed);
    if (!frontier.implicit && frontier.list.size() < frontier_cap_) {
      frontier.list.push_back(idx);
    } else if (!frontier.implicit) {
      frontier.implicit = true;
      std::vector<std::uint64_t>().swap(frontier.list);
    }
  }
}

// W_0 for initial "given" (docs/semantics.md, "Safety property"): the
// scenario's start. False when the start is itself unsafe: then it is the
// counterexample, and res is complete.
template <ShieldModel S>
bool Exhaustive<S>::seed_given(ExhaustiveResult& res, Frontier& frontier) {
  const JointState s0 = initial_state(sc_);
  if (auto v = check_state(sc_, s0)) {
    res.verdict = Verdict::violated;
    res.counterexample = Counterexample{{s0}, {}, {}, *v};
    res.states = 1;
    res.level_sizes = {1};
    return false;
  }
  seed(s0, frontier);
  return true;
}

// W_0 for initial "all" (docs/semantics.md, "Safety property"): every agent
// on any free cell that holds no coin, all coins present, under "vanish" an
// agent that is done off the grid; the states that are not safe are left
// out.
template <ShieldModel S>
void Exhaustive<S>::seed_all(Frontier& frontier) {
  JointState s;
  s.coin_present.assign(sc_.coins().size(), 1);
  s.on_grid.assign(n_, 1);
  s.positions.assign(n_, 0);
  std::vector<std::uint32_t> r(n_, 0);
  const auto F = static_cast<std::uint32_t>(codec_.free_cells());
  bool more = F > 0;
  while (more) {
    bool ok = true;
    for (std::size_t i = 0; i < n_ && ok; ++i) {
      s.positions[i] = codec_.cell(r[i]);
      if (sc_.coin_at(s.positions[i])) ok = false;
    }
    if (ok) {
      if (codec_.vanish()) {
        for (std::size_t i = 0; i < n_; ++i) s.on_grid[i] = agent_done(sc_, s, i) ? 0 : 1;
      }
      if (!check_state(sc_, s)) seed(s, frontier);
    }
    std::size_t k = 0;
    while (k < n_ && ++r[k] == F) r[k++] = 0;
    more = k < n_;
  }
}

// Level expansion: every state of the frontier expanded (expand: its
// successors are the product of each agent's allowed targets, THEOREM.md,
// section 1.4 and (F3); its violations are found on single target sets and
// pairs of them, Lemma 3), the level split into chunks among the threads
// (docs/verification.md, "Threads"). The new states are recorded with the
// level byte `byte`.
template <ShieldModel S>
void Exhaustive<S>::expand_level(const Frontier& frontier, std::uint8_t byte, std::vector<Workspace>& ws) {
  overflow_ = false;
  constexpr std::uint64_t kChunk = 4096;
  const bool implicit = frontier.implicit;
  const std::uint8_t frontier_byte = frontier.byte;
  const std::vector<std::uint64_t>& list = frontier.list;
  const std::uint64_t range = implicit ? space_ : list.size();
  std::atomic<std::uint64_t> cursor{0};
  // An exception in a worker (bad_alloc growing a frontier, say) must not
  // reach std::terminate: the first one is kept, the other workers stop at
  // their next chunk, and the main thread rethrows it after the join.
  std::exception_ptr failure;
  std::mutex failure_mutex;
  std::atomic<bool> stop{false};
  auto work = [&](Workspace& w) {
    for (;;) {
      if (stop.load(std::memory_order_relaxed)) break;
      const std::uint64_t begin = cursor.fetch_add(kChunk);
      if (begin >= range) break;
      const std::uint64_t end = std::min(range, begin + kChunk);
      for (std::uint64_t k = begin; k < end; ++k) {
        if (implicit) {
          if (level_[k] == frontier_byte) expand(k, byte, w);
        } else {
          expand(list[k], byte, w);
        }
        if (w.new_states > 0) {
          visited_count_.fetch_add(w.new_states, std::memory_order_relaxed);
          w.new_states = 0;
        }
      }
    }
  };
  auto worker = [&](Workspace& w) noexcept {
    try {
      work(w);
    } catch (...) {
      stop.store(true, std::memory_order_relaxed);
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  if (ws.size() == 1) {
    worker(ws[0]);
  } else {
    std::vector<std::thread> pool;
    try {
      for (auto& w : ws) pool.emplace_back(worker, std::ref(w));
    } catch (...) {
      // Could not start a thread (no memory): stop and join the started ones.
      stop.store(true, std::memory_order_relaxed);
      for (auto& t : pool) t.join();
      throw;
    }
    for (auto& t : pool) t.join();
  }
  if (failure) std::rethrow_exception(failure);
}

// After a level's expansion: the next frontier, the workers' lists of new
// states joined (or implicit: the states whose level byte is `byte`), and
// the level's violation, if any: the violating state of smallest index, the
// same for any number of threads (docs/verification.md, "Counterexamples").
template <ShieldModel S>
std::optional<typename Exhaustive<S>::Witness> Exhaustive<S>::next_frontier(Frontier& frontier, std::uint8_t byte,
                                                                            std::vector<Workspace>& ws) {
  std::optional<Witness> witness;
  frontier.list.clear();
  frontier.implicit = overflow_.load();
  frontier.byte = byte;
  for (auto& w : ws) {
    if (w.witness && (!witness || w.witness->first < witness->first)) witness = w.witness;
    w.witness.reset();
    if (!frontier.implicit) frontier.list.insert(frontier.list.end(), w.next.begin(), w.next.end());
    std::vector<std::uint64_t>().swap(w.next);
  }
  return witness;
}

// The figures (docs/semantics.md, "Joint state, for counting"): the states
// seen, and the transitions and enumerated successors summed over the
// workers.
template <ShieldModel S>
void Exhaustive<S>::tally(ExhaustiveResult& res, const std::vector<Workspace>& ws) const {
  res.states = visited_count_.load();
  for (const auto& w : ws) {
    res.transitions += w.transitions;
    res.enumerated += w.enumerated;
  }
}

// Counterexample rebuild (docs/verification.md, "Counterexamples"): the
// path from W_0 to the violating state idx of level `level`, then the
// violating joint action `last`, replayed through T.
template <ShieldModel S>
Counterexample Exhaustive<S>::reconstruct(std::uint64_t idx, std::size_t level, const std::vector<Action>& last) const {
  // Walk back level by level: a predecessor of x at level L is a state of
  // level L-1 whose allowed choices lead to x under T.
  std::vector<JointState> states;
  std::vector<std::vector<Action>> actions;
  JointState x;
  codec_.decode(idx, x);
  Workspace ws;
  for (std::size_t l = level; l > 0; --l) {
    const auto want = static_cast<std::uint8_t>((l - 1) % kUnseen);
    bool found = false;
    for (std::uint64_t y = 0; y < level_.size() && !found; ++y) {
      if (level_[y] != want) continue;
      codec_.decode(y, ws.state);
      choices_of(ws);
      std::vector<Action> acts(n_, Action::stay);
      bool ok = true;
      for (std::size_t i = 0; i < n_ && ok; ++i) {
        ok = false;
        for (const Choice& c : ws.choices[i]) {
          if (c.target == x.positions[i]) {
            acts[i] = c.action;
            ok = true;
            break;
          }
        }
      }
      if (ok && step(sc_, ws.state, acts).next == x) {
        states.push_back(x);
        actions.push_back(acts);
        x = ws.state;
        found = true;
      }
    }
    // Every state of level l > 0 was reached from one of level l - 1.
    PSHIELD_ASSERT(found, "a counterexample state has no predecessor at level " + std::to_string(l - 1));
  }
  states.push_back(x);
  std::reverse(states.begin(), states.end());
  std::reverse(actions.begin(), actions.end());
  actions.push_back(last);
  Counterexample cex;
  cex.actions = actions;
  cex.proposals = actions;  // an allowed action is proposed as itself
  JointState from = states.back();
  const auto violation = transition_violation(sc_, from, last);
  PSHIELD_ASSERT(violation.has_value(), "the counterexample's last step violates nothing");
  cex.violation = *violation;
  states.push_back(step(sc_, from, last).next);
  cex.states = std::move(states);
  return cex;
}

}  // namespace pshield::detail

namespace pshield {

template <ShieldModel S>
ExhaustiveResult check_exhaustive(const S& shield, const ExhaustiveOptions& options) {
  // Running out of memory (or of threads, which is the same under a memory
  // limit) anywhere in the search is a limit hit, not a crash.
  try {
    detail::Exhaustive<S> checker(shield, options);
    return checker.run();
  } catch (const std::bad_alloc&) {
    throw Error(errc::verify_budget, {},
                "the exhaustive check ran out of memory; lower --max-states, use fewer --threads, or use --method "
                "compositional");
  } catch (const std::system_error& e) {
    if (e.code() != std::errc::resource_unavailable_try_again && e.code() != std::errc::not_enough_memory) throw;
    throw Error(errc::verify_budget, {},
                "the exhaustive check could not start its threads (out of memory); lower --threads or --max-states");
  }
}

}  // namespace pshield
