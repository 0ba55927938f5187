#pragma once
// Seeded random grid instances of the paper's scalability study (Section 7:
// "a 10 x 10 grid ... 45 random initialisations", free space with more and
// more agents, or four agents among more and more static obstacles). Shared by
// `pshield experiment sweep` and bench/coordination.cpp, so that both measure
// the same instances.

#include <cstdint>
#include <optional>

#include "pshield/models/scenario.hpp"

namespace pshield {

struct RandomInstanceSpec {
  int size = 10;            // the grid is size x size
  double density = 0;       // each cell is blocked with this probability
  std::size_t agents = 4;   // goal agents, distinct starts and goals
  int sensing_range = 2;    // every agent's
  Horizons horizons{7, 2};  // the scenario's (k_stat, k_dyna)
  int max_attempts = 1000;  // draws before giving up
};

struct RandomInstance {
  Scenario scenario;
  int lower_bound = 0;  // the longest single-agent shortest path on the static map
};

// An instance drawn from `seed` through Rng: every cell blocked with
// probability density, then starts and goals from a shuffle of the free cells;
// a draw in which some start cannot reach its goal (or fewer than 2 x agents
// cells are free) is rejected and drawn again. Every instance returned is
// solvable in the sense that each start reaches its goal on the static map.
// nullopt when max_attempts draws all failed. Named
// "random-<size>-<density>-<agents>-<seed>".
[[nodiscard]] std::optional<RandomInstance> random_instance(const RandomInstanceSpec& spec, std::uint64_t seed);

}  // namespace pshield
