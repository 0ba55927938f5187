#include "pshield/runtime/instances.hpp"

#include <algorithm>
#include <cstdio>

#include "pshield/models/motion.hpp"
#include "pshield/models/rng.hpp"

namespace pshield {

std::optional<RandomInstance> random_instance(const RandomInstanceSpec& spec, std::uint64_t seed) {
  const std::size_t n = spec.agents;
  Rng rng(seed);
  for (int attempt = 0; attempt < spec.max_attempts; ++attempt) {
    std::vector<std::uint8_t> blocked(static_cast<std::size_t>(spec.size) * static_cast<std::size_t>(spec.size), 0);
    for (auto& b : blocked) b = rng.unit() < spec.density ? 1 : 0;
    const Grid grid(spec.size, spec.size, blocked);
    std::vector<Cell> free;
    for (Cell c = 0; c < grid.cell_count(); ++c) {
      if (grid.is_free(c)) free.push_back(c);
    }
    if (free.size() < 2 * n) continue;
    for (std::size_t i = 0; i + 1 < free.size(); ++i) std::swap(free[i], free[i + rng.below(free.size() - i)]);
    std::vector<AgentSpec> agents(n);
    int lb = 0;
    bool ok = true;
    for (std::size_t i = 0; i < n && ok; ++i) {
      agents[i].name = "a" + std::to_string(i);
      agents[i].sensing_range = spec.sensing_range;
      agents[i].start = free[i];
      agents[i].task = GoalTask{free[n + i]};
      const int d = bfs_distances(grid, MotionModel(), free[i])[free[n + i]];
      ok = d > 0;
      lb = std::max(lb, d);
    }
    if (!ok) continue;
    char name[96];
    std::snprintf(name, sizeof name, "random-%d-%.2f-%zu-%llu", spec.size, spec.density, n,
                  static_cast<unsigned long long>(seed));
    return RandomInstance{
        Scenario(name, grid, std::move(agents), std::vector<Coin>{}, Rewards{}, EpisodeSettings{}, spec.horizons), lb};
  }
  return std::nullopt;
}

}  // namespace pshield
