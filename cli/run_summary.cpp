#include "run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <variant>

#include "format.hpp"
#include "pshield/models/error.hpp"

namespace pshield::cli {

namespace {
// Agents named in a stuck run's summary; the rest are counted.
constexpr std::size_t kNamedStuck = 5;
// Episode rows printed; --json lists every one.
constexpr std::size_t kRowsShown = 40;

// Right-aligned columns, the first left-aligned.
std::string table(const std::vector<std::vector<std::string>>& rows, const std::string& indent) {
  std::vector<std::size_t> width;
  for (const auto& r : rows) {
    width.resize(std::max(width.size(), r.size()), 0);
    for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
  }
  std::string out;
  for (const auto& r : rows) {
    std::string line = indent;
    for (std::size_t c = 0; c < r.size(); ++c) {
      const std::string pad(width[c] - r[c].size(), ' ');
      if (c > 0) line += "  ";
      line += c == 0 ? r[c] + pad : pad + r[c];
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  }
  return out;
}

std::string spread_text(const Spread& s, int digits) {
  return number(s.mean, digits) + " (min " + number(s.min, digits) + ", median " + number(s.median, digits) + ", max " +
         number(s.max, digits) + ", sd " + number(s.sd, digits) + ")";
}

nlohmann::ordered_json spread_json(const Spread& s) {
  if (s.n == 0) return nullptr;
  return {{"min", s.min}, {"median", s.median}, {"max", s.max}, {"sd", s.sd}};
}
}  // namespace

Spread spread_of(std::vector<double> values) {
  Spread s;
  s.n = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  s.min = values.front();
  s.max = values.back();
  const std::size_t h = values.size() / 2;
  s.median = values.size() % 2 == 1 ? values[h] : (values[h - 1] + values[h]) / 2;
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  double sq = 0;
  for (const double v : values) sq += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(sq / static_cast<double>(values.size()));
  return s;
}

RunSummary::RunSummary(const Scenario& scenario, std::string method, bool shielded, double t_pre_s)
    : scenario_(scenario), method_(std::move(method)), shielded_(shielded), t_pre_s_(t_pre_s) {}

void RunSummary::add(std::uint64_t seed, const EpisodeResult& r) {
  Row row{.seed = seed,
          .total_return = r.total_return,
          .steps = r.steps,
          .arrived = static_cast<std::size_t>(std::count(r.success.begin(), r.success.end(), true)),
          .sealed = r.sealed_count(),
          .collisions = r.collisions,
          .interventions = r.interventions,
          .protocol_activations = r.protocol_activations,
          .decision_seconds = r.decision_seconds,
          .max_step_seconds = r.max_step_seconds};
  rows_.push_back(row);
  if (!r.steps && !stuck_) {
    Stuck s;
    s.seed = seed;
    for (std::size_t i = 0; i < r.success.size(); ++i) {
      if (r.success[i]) continue;
      s.agents.push_back(i);
      s.cells.push_back(i < r.final_cells.size() ? r.final_cells[i] : scenario_.agents()[i].start);
      s.sealed.push_back(i < r.sealed.size() && r.sealed[i]);
    }
    stuck_ = std::move(s);
  }
}

nlohmann::ordered_json RunSummary::json_extras() const {
  std::vector<double> returns, steps;
  std::size_t finished = 0;
  for (const auto& r : rows_) {
    returns.push_back(r.total_return);
    if (r.steps) {
      steps.push_back(*r.steps);
      ++finished;
    }
  }
  nlohmann::ordered_json j;
  j["finished"] = finished;
  j["spread"] = {{"return", spread_json(spread_of(returns))}, {"steps", spread_json(spread_of(steps))}};
  if (stuck_) {
    const Grid& g = scenario_.grid();
    nlohmann::ordered_json agents = nlohmann::ordered_json::array();
    for (std::size_t k = 0; k < stuck_->agents.size(); ++k) {
      const auto& a = scenario_.agents()[stuck_->agents[k]];
      const Coord at = g.coord(stuck_->cells[k]);
      nlohmann::ordered_json agent{{"name", a.name}, {"at", {at.x, at.y}}};
      if (const auto* goal = std::get_if<GoalTask>(&a.task)) {
        const Coord gc = g.coord(goal->goal);
        agent["goal"] = {gc.x, gc.y};
        agent["sealed"] = static_cast<bool>(stuck_->sealed[k]);
      }
      agents.push_back(std::move(agent));
    }
    j["stuck"] = {{"seed", stuck_->seed}, {"agents", agents}};
  } else {
    j["stuck"] = nullptr;
  }
  return j;
}

std::string RunSummary::text() const {
  const std::size_t n_agents = scenario_.agents().size();
  const int max_steps = scenario_.episode().max_steps;
  std::string out = escape_control(scenario_.name()) + ": " + method_ + (shielded_ ? " (shielded)" : " (unshielded)") +
                    ", " + count(n_agents, "agent") + ", " + count(rows_.size(), "episode");
  if (!rows_.empty()) {
    out += rows_.size() == 1
               ? ", seed " + std::to_string(rows_.front().seed)
               : ", seeds " + std::to_string(rows_.front().seed) + " to " + std::to_string(rows_.back().seed);
  }
  out += "\n";
  std::vector<std::vector<std::string>> cells{
      {"seed", "return", "steps", "arrived", "collisions", "interventions", "activations", "T_dep"}};
  std::vector<double> returns, steps;
  std::uint64_t collisions = 0, interventions = 0, activations = 0, arrived = 0, sealed = 0;
  double t_dep = 0, step_max = 0, joint_steps = 0;
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    const Row& r = rows_[k];
    returns.push_back(r.total_return);
    if (r.steps) steps.push_back(*r.steps);
    collisions += r.collisions;
    interventions += r.interventions;
    activations += r.protocol_activations;
    arrived += r.arrived;
    sealed += r.sealed;
    t_dep += r.decision_seconds;
    step_max = std::max(step_max, r.max_step_seconds);
    joint_steps += r.steps ? *r.steps : max_steps;
    if (k < kRowsShown) {
      cells.push_back({std::to_string(r.seed), number(r.total_return, 4),
                       r.steps ? grouped(*r.steps) : "capped " + grouped(max_steps),
                       grouped(r.arrived) + "/" + grouped(n_agents), grouped(r.collisions), grouped(r.interventions),
                       grouped(r.protocol_activations), duration(r.decision_seconds)});
    }
  }
  out += table(cells, "  ");
  if (rows_.size() > kRowsShown) {
    out += "  (" + count(rows_.size() - kRowsShown, "more episode") + "; --json lists every one)\n";
  }
  const std::size_t n = rows_.size();
  if (n == 0) return out;
  const double nd = static_cast<double>(n);
  std::vector<std::vector<std::string>> summary;
  std::string finished = grouped(steps.size()) + " of " + count(n, "episode");
  if (steps.size() == n) {
    finished += n_agents == 1 ? ": the agent reached its goal" : ": every agent reached its goal";
  } else {
    finished += ": in " + count(n - steps.size(), "episode") + " some agents never reached their goals within " +
                "max_steps " + grouped(max_steps);
  }
  summary.push_back({"finished", finished});
  summary.push_back({"return", spread_text(spread_of(returns), 4)});
  if (steps.empty()) {
    summary.push_back({"steps", "capped at max_steps " + grouped(max_steps) + " in every episode"});
  } else {
    std::string s = spread_text(spread_of(steps), 4);
    if (steps.size() < n) s += " over the finished " + noun(steps.size(), "episode");
    summary.push_back({"steps", s});
  }
  summary.push_back({"arrived", percent(static_cast<double>(arrived) / (nd * static_cast<double>(n_agents))) +
                                    " of the agents (" + grouped(arrived) + " of " +
                                    grouped(static_cast<std::uint64_t>(n * n_agents)) + ")" +
                                    (sealed > 0 ? "; of the others " + grouped(sealed) +
                                                      " sealed off by parked agents (no way left to their goals)"
                                                : std::string())});
  summary.push_back({"collisions", grouped(collisions)});
  summary.push_back({"interventions", grouped(interventions) + " (" + number(static_cast<double>(interventions) / nd) +
                                          " per episode)"});
  summary.push_back({"protocol", count(activations, "activation") + " (" +
                                     number(static_cast<double>(activations) / nd) + " per episode)"});
  summary.push_back({"time", "T_pre " + duration(t_pre_s_) + "; T_dep " + duration(t_dep / nd) + " per episode, " +
                                 duration(joint_steps > 0 ? t_dep / joint_steps : 0) + " per step (slowest step " +
                                 duration(step_max) + ")"});
  if (stuck_) {
    const Grid& g = scenario_.grid();
    std::string who = "seed " + std::to_string(stuck_->seed) + ": " + count(stuck_->agents.size(), "agent") +
                      " never reached " + (stuck_->agents.size() == 1 ? "its goal" : "their goals") + "; ";
    for (std::size_t k = 0; k < stuck_->agents.size() && k < kNamedStuck; ++k) {
      const AgentSpec& a = scenario_.agents()[stuck_->agents[k]];
      who += (k > 0 ? ", " : "") + escape_control(a.name) + " at " + to_string(g.coord(stuck_->cells[k]));
      if (const auto* goal = std::get_if<GoalTask>(&a.task)) {
        who += " (goal " + to_string(g.coord(goal->goal)) + (stuck_->sealed[k] ? ", sealed off" : "") + ")";
      }
    }
    if (stuck_->agents.size() > kNamedStuck) who += " and " + grouped(stuck_->agents.size() - kNamedStuck) + " more";
    summary.push_back({"stuck", who});
  }
  out += "  summary\n";
  // Left-aligned labels and values.
  std::size_t w = 0;
  for (const auto& r : summary) w = std::max(w, r[0].size());
  for (const auto& r : summary) out += "    " + r[0] + std::string(w - r[0].size() + 2, ' ') + r[1] + "\n";
  return out;
}

}  // namespace pshield::cli
