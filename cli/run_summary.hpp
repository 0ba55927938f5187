#pragma once
// What `pshield run` reports once its episodes are over: a row per episode
// and a summary that says what matters (episodes finished, the spread of
// return and steps, interventions, protocol activations, timings) and, for
// a run that got stuck, which agents never arrived and where they stood.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pshield/models/scenario.hpp"
#include "pshield/runtime/simulator.hpp"

namespace pshield::cli {

// Min, median, max and the population standard deviation of some values.
struct Spread {
  std::size_t n = 0;
  double min = 0, median = 0, max = 0, mean = 0, sd = 0;
};
[[nodiscard]] Spread spread_of(std::vector<double> values);

class RunSummary {
 public:
  RunSummary(const Scenario& scenario, std::string method, bool shielded, double t_pre_s);

  void add(std::uint64_t seed, const EpisodeResult& result);

  // The fields `run --json` adds beside `episodes` and `mean`: `finished`,
  // `spread` (of return, and of steps over the finished episodes) and
  // `stuck` (the first unfinished episode: who never arrived, where, and
  // whether parked agents had sealed it off).
  [[nodiscard]] nlohmann::ordered_json json_extras() const;

  // The table and the summary for people.
  [[nodiscard]] std::string text() const;

 private:
  struct Row {
    std::uint64_t seed = 0;
    double total_return = 0;
    std::optional<int> steps;
    std::size_t arrived = 0;
    std::size_t sealed = 0;  // of the others, those sealed off (sealed_off)
    std::uint64_t collisions = 0;
    std::uint64_t interventions = 0;
    std::uint64_t protocol_activations = 0;
    double decision_seconds = 0;
    double max_step_seconds = 0;
  };
  struct Stuck {
    std::uint64_t seed = 0;
    std::vector<std::size_t> agents;  // who never arrived
    std::vector<Cell> cells;          // where each stood at the end
    std::vector<bool> sealed;         // whether each was sealed off (sealed_off)
  };
  const Scenario& scenario_;
  std::string method_;
  bool shielded_;
  double t_pre_s_;
  std::vector<Row> rows_;
  std::optional<Stuck> stuck_;  // the first unfinished episode
};

}  // namespace pshield::cli
