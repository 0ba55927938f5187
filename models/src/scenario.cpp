#include "pshield/models/scenario.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace pshield {

namespace {
constexpr std::array<std::string_view, 6> kPalette{"red", "green", "blue", "purple", "yellow", "grey"};

std::string quoted(std::string_view s) {
  return "\"" + std::string(s) + "\"";
}
}  // namespace

std::span<const std::string_view> coin_palette() noexcept {
  return kPalette;
}

bool is_palette_colour(std::string_view colour) noexcept {
  return std::find(kPalette.begin(), kPalette.end(), colour) != kPalette.end();
}

std::string_view to_string(OnDone d) noexcept {
  return d == OnDone::vanish ? "vanish" : "stay";
}

std::string_view to_string(Parked p) noexcept {
  return p == Parked::mobile ? "mobile" : "static";
}

std::optional<Parked> parked_from_string(std::string_view s) noexcept {
  if (s == "static") return Parked::static_;
  if (s == "mobile") return Parked::mobile;
  return std::nullopt;
}

std::string_view to_string(Rule r) noexcept {
  return r == Rule::precedence ? "precedence" : "paper";
}

std::optional<Rule> rule_from_string(std::string_view s) noexcept {
  if (s == "paper") return Rule::paper;
  if (s == "precedence") return Rule::precedence;
  return std::nullopt;
}

std::string_view to_string(ActionSet a) noexcept {
  return a == ActionSet::with_stay ? "with_stay" : "paper";
}

std::optional<ActionSet> action_set_from_string(std::string_view s) noexcept {
  if (s == "paper") return ActionSet::paper;
  if (s == "with_stay") return ActionSet::with_stay;
  return std::nullopt;
}

Scenario::Scenario(std::string name, Grid grid, std::vector<AgentSpec> agents, std::vector<Coin> coins, Rewards rewards,
                   EpisodeSettings episode, Horizons horizons, ShieldSpec shield, MapSource map_source,
                   const Locator& locate)
    : name_(std::move(name)),
      grid_(std::move(grid)),
      agents_(std::move(agents)),
      coins_(std::move(coins)),
      rewards_(rewards),
      episode_(episode),
      horizons_(horizons),
      shield_(shield),
      map_source_(std::move(map_source)) {
  validate(locate);
}

Scenario Scenario::with_shield(ShieldSpec shield) const {
  Scenario out = *this;
  out.shield_ = shield;  // no rule of validate() involves the shield spec
  return out;
}

Scenario Scenario::with_actions(ActionSet actions) const {
  Scenario out = *this;
  out.episode_.actions = actions;  // no rule of validate() involves the action set
  return out;
}

std::optional<std::size_t> Scenario::coin_at(Cell cell) const noexcept {
  for (std::size_t i = 0; i < coins_.size(); ++i) {
    if (coins_[i].cell == cell) return i;
  }
  return std::nullopt;
}

void Scenario::validate(const Locator& locate) const {
  auto fail = [&](std::string_view id, const std::string& pointer, const std::string& message) {
    throw Error(id, locate ? locate(pointer) : SourceLocation{{}, pointer, 0, 0}, message);
  };
  auto agent_ptr = [](std::size_t i, std::string_view field) {
    return "/agents/" + std::to_string(i) + (field.empty() ? "" : "/" + std::string(field));
  };
  auto cell_text = [&](Cell c) { return to_string(grid_.coord(c)); };
  auto check_cell = [&](Cell c, const std::string& pointer, std::string_view what) {
    if (c >= grid_.cell_count()) fail(errc::off_map, pointer, std::string(what) + " is off the map");
    if (!grid_.is_free(c)) fail(errc::blocked_cell, pointer, cell_text(c) + " is a blocked cell");
  };

  if (name_.empty()) fail(errc::bad_name, "/name", "the scenario name is empty");

  // Episode, shield and reward settings.
  if (episode_.max_steps < 1 || episode_.max_steps > EpisodeSettings::kMaxSteps) {
    fail(errc::out_of_range, "/episode/max_steps",
         std::to_string(episode_.max_steps) + " is outside 1.." + std::to_string(EpisodeSettings::kMaxSteps));
  }
  if (horizons_.stat < 1 || horizons_.stat > Horizons::kMax) {
    fail(errc::out_of_range, "/shield/k_stat",
         std::to_string(horizons_.stat) + " is outside 1.." + std::to_string(Horizons::kMax));
  }
  if (horizons_.dyna < 1 || horizons_.dyna > Horizons::kMax) {
    fail(errc::out_of_range, "/shield/k_dyna",
         std::to_string(horizons_.dyna) + " is outside 1.." + std::to_string(Horizons::kMax));
  }
  const std::array<std::pair<const char*, double>, 6> rewards{{{"goal", rewards_.goal},
                                                               {"coin", rewards_.coin},
                                                               {"step", rewards_.step},
                                                               {"collision", rewards_.collision},
                                                               {"obstacle", rewards_.obstacle},
                                                               {"wrong_coin", rewards_.wrong_coin}}};
  for (const auto& [key, value] : rewards) {
    if (!std::isfinite(value)) fail(errc::out_of_range, std::string("/rewards/") + key, "must be a finite number");
  }

  // Coins: on free cells, palette colours, one per cell.
  std::vector<std::pair<Cell, std::size_t>> coin_cells;
  coin_cells.reserve(coins_.size());
  for (std::size_t i = 0; i < coins_.size(); ++i) {
    const std::string base = "/coins/" + std::to_string(i);
    check_cell(coins_[i].cell, base + "/at", "the coin");
    if (!is_palette_colour(coins_[i].colour)) {
      std::string allowed;
      for (auto c : kPalette) allowed += (allowed.empty() ? "" : ", ") + std::string(c);
      fail(errc::unknown_colour, base + "/color", quoted(coins_[i].colour) + " is not a colour (" + allowed + ")");
    }
    coin_cells.emplace_back(coins_[i].cell, i);
  }
  std::sort(coin_cells.begin(), coin_cells.end());
  for (std::size_t k = 1; k < coin_cells.size(); ++k) {
    if (coin_cells[k].first == coin_cells[k - 1].first) {
      fail(errc::shared_coin_cell, "/coins/" + std::to_string(coin_cells[k].second) + "/at",
           cell_text(coin_cells[k].first) + " already holds coin " + std::to_string(coin_cells[k - 1].second));
    }
  }
  auto coin_on = [&](Cell c) -> std::optional<std::size_t> {
    auto it = std::lower_bound(coin_cells.begin(), coin_cells.end(), std::make_pair(c, std::size_t{0}));
    if (it != coin_cells.end() && it->first == c) return it->second;
    return std::nullopt;
  };

  // Agents.
  if (agents_.empty()) fail(errc::no_agents, "/agents", "a scenario needs at least one agent");
  std::vector<std::pair<std::string_view, std::size_t>> names;
  std::vector<std::pair<Cell, std::size_t>> starts;
  std::vector<std::pair<Cell, std::size_t>> goals;
  names.reserve(agents_.size());
  starts.reserve(agents_.size());
  std::array<std::optional<Components>, 2> components;
  auto component_of = [&](MotionModel m) -> const Components& {
    auto& slot = components[static_cast<std::size_t>(m.kind())];
    if (!slot) slot = connected_components(grid_, m);
    return *slot;
  };

  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const AgentSpec& a = agents_[i];
    if (a.name.empty()) fail(errc::bad_name, agent_ptr(i, "name"), "the agent name is empty");
    names.emplace_back(a.name, i);
    if (a.sensing_range < 0 || a.sensing_range > AgentSpec::kMaxSensingRange) {
      fail(errc::out_of_range, agent_ptr(i, "sensing_range"),
           std::to_string(a.sensing_range) + " is outside 0.." + std::to_string(AgentSpec::kMaxSensingRange));
    }
    check_cell(a.start, agent_ptr(i, "start"), "the start");
    starts.emplace_back(a.start, i);
    if (auto c = coin_on(a.start)) {
      fail(errc::start_on_coin, agent_ptr(i, "start"),
           cell_text(a.start) + " holds coin " + std::to_string(*c) + "; an agent may not start on a coin");
    }
    const Components& comp = component_of(a.motion);
    if (const auto* goal = std::get_if<GoalTask>(&a.task)) {
      check_cell(goal->goal, agent_ptr(i, "goal"), "the goal");
      goals.emplace_back(goal->goal, i);
      if (!comp.connected(a.start, goal->goal)) {
        fail(errc::unreachable, agent_ptr(i, "goal"),
             cell_text(goal->goal) + " cannot be reached from the start " + cell_text(a.start) + " (" +
                 std::string(a.motion.name()) + ")");
      }
    } else {
      const auto& colour = std::get<CoinTask>(a.task).colour;
      if (!is_palette_colour(colour)) {
        fail(errc::unknown_colour, agent_ptr(i, "coins"), quoted(colour) + " is not a coin colour");
      }
      bool any = false;
      for (std::size_t c = 0; c < coins_.size(); ++c) {
        if (coins_[c].colour != colour) continue;
        any = true;
        if (!comp.connected(a.start, coins_[c].cell)) {
          fail(errc::unreachable, agent_ptr(i, "coins"),
               "coin " + std::to_string(c) + " at " + cell_text(coins_[c].cell) + " cannot be reached from " +
                   cell_text(a.start));
        }
      }
      if (!any) fail(errc::no_coin_of_colour, agent_ptr(i, "coins"), "there is no " + colour + " coin to collect");
    }
  }

  auto first_duplicate = [](auto& v) -> std::optional<std::pair<std::size_t, std::size_t>> {
    std::sort(v.begin(), v.end());
    for (std::size_t k = 1; k < v.size(); ++k) {
      if (v[k].first == v[k - 1].first) return std::make_pair(v[k - 1].second, v[k].second);
    }
    return std::nullopt;
  };
  if (auto d = first_duplicate(names)) {
    fail(errc::bad_name, agent_ptr(d->second, "name"),
         quoted(agents_[d->second].name) + " is already the name of agent " + std::to_string(d->first));
  }
  if (auto d = first_duplicate(starts)) {
    fail(errc::shared_start, agent_ptr(d->second, "start"),
         cell_text(agents_[d->second].start) + " is already the start of agent " + quoted(agents_[d->first].name));
  }
  if (episode_.on_done == OnDone::stay) {
    if (auto d = first_duplicate(goals)) {
      fail(errc::shared_goal, agent_ptr(d->second, "goal"),
           "the goal is also the goal of agent " + quoted(agents_[d->first].name) +
               "; with on_done \"stay\" the second could never arrive");
    }
  }
}

}  // namespace pshield
