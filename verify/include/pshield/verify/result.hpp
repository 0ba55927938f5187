#pragma once
// What a check reports: verdict, counts, the levels |W_t|, and the shortest
// counterexample when the property fails.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pshield/models/motion.hpp"
#include "pshield/models/world.hpp"

namespace pshield {

enum class Verdict : std::uint8_t { certified, violated, inconclusive };
[[nodiscard]] std::string_view to_string(Verdict v) noexcept;

// A trace of the joint shielded system: states[0] in W_0, and for each step t
// the proposals, the shielded actions and the state they lead to. The last
// step's transition (or state) breaks the property as `violation` says.
struct Counterexample {
  std::vector<JointState> states;              // length steps + 1
  std::vector<std::vector<Action>> proposals;  // length steps
  std::vector<std::vector<Action>> actions;    // length steps
  Violation violation;
};

struct Progress {
  std::size_t level = 0;
  std::uint64_t states = 0;
  std::uint64_t frontier = 0;
  std::uint64_t index_space = 0;  // the size of the joint state index: an upper bound on states
};

struct ExhaustiveOptions {
  Initial initial = Initial::given;
  // Budget on the size of the joint index space (positions x coin and on-grid
  // bits). The check needs about 1.25 bytes per index; beyond the budget it
  // throws pshield.verify.E001 before allocating.
  std::uint64_t max_states = std::uint64_t{1} << 32;
  unsigned threads = 1;
  // Once every safe state of a layer without coin or on-grid bits has been
  // seen, the successors of its states (all safe: the pair checks passed) are
  // known to be seen too, and are not generated one by one. Counts are the
  // same either way; false generates every successor (for benchmarks).
  bool skip_complete_layers = true;
  // Longest explicit frontier (state indices) kept between levels; beyond it
  // the next level is found by scanning the level bytes. 0: index space / 64
  // (at least 65536), so the frontier never costs more than the bitset.
  std::uint64_t frontier_cap = 0;
  std::function<void(const Progress&)> progress;  // called once per level
};

struct ExhaustiveResult {
  Verdict verdict = Verdict::certified;
  std::uint64_t states = 0;                // |W_0 ∪ W_1 ∪ ...| (= |W_depth|: stay is always allowed)
  std::uint64_t transitions = 0;           // distinct (s, s') pairs over every explored s
  std::uint64_t index_space = 0;           // size of the mixed-radix state index
  std::vector<std::uint64_t> level_sizes;  // |W_t| for t = 0..depth
  std::size_t depth = 0;                   // the fixpoint: W_depth = W_{depth+1}
  std::uint64_t enumerated = 0;            // successors generated one by one
  std::optional<Counterexample> counterexample;
};

}  // namespace pshield
