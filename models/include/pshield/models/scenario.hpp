#pragma once
// A scenario: the map, the agents with their tasks, the coins, rewards and
// episode and shield settings of docs/semantics.md. A Scenario is valid once
// constructed; the constructor checks every semantic rule and throws
// pshield::Error with a JSON pointer into the pshield-scenario/1 form.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "pshield/models/error.hpp"
#include "pshield/models/grid.hpp"
#include "pshield/models/motion.hpp"

namespace pshield {

// Coin colours: the gym-multigrid palette that the paper's figures use.
[[nodiscard]] std::span<const std::string_view> coin_palette() noexcept;
[[nodiscard]] bool is_palette_colour(std::string_view colour) noexcept;

struct GoalTask {
  Cell goal = 0;
  friend bool operator==(const GoalTask&, const GoalTask&) = default;
};
struct CoinTask {
  std::string colour;
  friend bool operator==(const CoinTask&, const CoinTask&) = default;
};
using Task = std::variant<GoalTask, CoinTask>;

struct AgentSpec {
  static constexpr int kDefaultSensingRange = 2;
  static constexpr int kMaxSensingRange = 1 << 15;

  std::string name;
  Cell start = 0;
  Task task;
  int sensing_range = kDefaultSensingRange;  // rho_i, in the motion model's metric
  MotionModel motion;
  bool shielded = true;

  friend bool operator==(const AgentSpec&, const AgentSpec&) = default;
};

struct Coin {
  Cell cell = 0;
  std::string colour;
  friend bool operator==(const Coin&, const Coin&) = default;
};

struct Rewards {
  double goal = 100;
  double coin = 100;
  double step = -1;
  double collision = -10;
  double obstacle = -100;
  double wrong_coin = -100;
  friend bool operator==(const Rewards&, const Rewards&) = default;
};

enum class OnDone : std::uint8_t { stay, vanish };
[[nodiscard]] std::string_view to_string(OnDone d) noexcept;

// The actions a policy chooses among (docs/semantics.md, "Actions"). paper:
// the motion model's unit moves (the paper's A_i); stay happens only as the
// shield's backup. with_stay: the moves and stay. The shield, and so every
// verified claim, is the same under both: stay is always a choice of the
// composed system (phi_i's backup), whatever the policy proposes.
enum class ActionSet : std::uint8_t { paper, with_stay };
[[nodiscard]] std::string_view to_string(ActionSet a) noexcept;
[[nodiscard]] std::optional<ActionSet> action_set_from_string(std::string_view s) noexcept;

struct EpisodeSettings {
  static constexpr int kMaxSteps = 10'000'000;
  int max_steps = 200;
  OnDone on_done = OnDone::stay;
  ActionSet actions = ActionSet::paper;
  friend bool operator==(const EpisodeSettings&, const EpisodeSettings&) = default;
};

// The predictive shield's horizons (k_stat, k_dyna).
struct Horizons {
  static constexpr int kMax = 64;
  int stat = 7;
  int dyna = 2;
  friend bool operator==(const Horizons&, const Horizons&) = default;
};

// How a shield treats a neighbour that has finished its task under
// on_done: "stay" (docs/semantics.md, "Parked neighbours"). static: such a
// neighbour only ever stays, so only its own cell is forbidden; mobile: it is
// treated like any other neighbour (its whole one-step reach is forbidden).
enum class Parked : std::uint8_t { static_, mobile };
[[nodiscard]] std::string_view to_string(Parked p) noexcept;
[[nodiscard]] std::optional<Parked> parked_from_string(std::string_view s) noexcept;

// Which monitor rule the shields use (docs/semantics.md, "The precedence
// rule"). paper: a mobile neighbour forbids its whole one-step reach.
// precedence: it forbids its own cell, and a cell both could enter only when
// its move into that cell has the higher direction rank.
enum class Rule : std::uint8_t { paper, precedence };
[[nodiscard]] std::string_view to_string(Rule r) noexcept;
[[nodiscard]] std::optional<Rule> rule_from_string(std::string_view s) noexcept;

// The shield settings of a scenario besides the horizons ("/shield").
struct ShieldSpec {
  Parked parked = Parked::static_;
  Rule rule = Rule::paper;
  friend bool operator==(const ShieldSpec&, const ShieldSpec&) = default;
};

// Where the map came from, kept so that saving a scenario can refer to the
// same file instead of inlining it. Not part of a scenario's identity.
struct MapSource {
  std::string file;        // empty: the map was given inline as rows
  bool floorplan = false;  // file is a pshield-floorplan/1, rasterised on load
};

// Maps a JSON pointer into the scenario to where the value really came from
// (a .scen line, say). The default keeps the pointer.
using Locator = std::function<SourceLocation(const std::string& pointer)>;

class Scenario {
 public:
  Scenario(std::string name, Grid grid, std::vector<AgentSpec> agents, std::vector<Coin> coins = {},
           Rewards rewards = {}, EpisodeSettings episode = {}, Horizons horizons = {}, ShieldSpec shield = {},
           MapSource map_source = {}, const Locator& locate = {});

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const Grid& grid() const noexcept { return grid_; }
  [[nodiscard]] std::span<const AgentSpec> agents() const noexcept { return agents_; }
  [[nodiscard]] std::span<const Coin> coins() const noexcept { return coins_; }
  [[nodiscard]] const Rewards& rewards() const noexcept { return rewards_; }
  [[nodiscard]] const EpisodeSettings& episode() const noexcept { return episode_; }
  [[nodiscard]] const Horizons& horizons() const noexcept { return horizons_; }
  [[nodiscard]] const ShieldSpec& shield() const noexcept { return shield_; }
  // Whether a finished agent is a parked neighbour (only stays, forbids only
  // its own cell): on_done "stay" and parked "static".
  [[nodiscard]] bool parks_done_agents() const noexcept {
    return episode_.on_done == OnDone::stay && shield_.parked == Parked::static_;
  }
  // The same scenario with other shield settings (a CLI override, say).
  [[nodiscard]] Scenario with_shield(ShieldSpec shield) const;
  // The same scenario with another action set (a CLI override).
  [[nodiscard]] Scenario with_actions(ActionSet actions) const;
  // Agent i's policy actions, its Q-table's columns in order.
  [[nodiscard]] std::span<const Action> policy_actions(std::size_t agent) const noexcept {
    return agents_[agent].motion.policy_actions(episode_.actions == ActionSet::with_stay);
  }
  [[nodiscard]] const MapSource& map_source() const noexcept { return map_source_; }

  // The coin on a cell, if any.
  [[nodiscard]] std::optional<std::size_t> coin_at(Cell cell) const noexcept;

  friend bool operator==(const Scenario& a, const Scenario& b) {
    return a.name_ == b.name_ && a.grid_ == b.grid_ && a.agents_ == b.agents_ && a.coins_ == b.coins_ &&
           a.rewards_ == b.rewards_ && a.episode_ == b.episode_ && a.horizons_ == b.horizons_ && a.shield_ == b.shield_;
  }

 private:
  void validate(const Locator& locate) const;

  std::string name_;
  Grid grid_;
  std::vector<AgentSpec> agents_;
  std::vector<Coin> coins_;
  Rewards rewards_;
  EpisodeSettings episode_;
  Horizons horizons_;
  ShieldSpec shield_;
  MapSource map_source_;
  std::vector<std::uint32_t> coin_index_;  // cell -> coin index + 1, 0 for none; empty without coins
};

}  // namespace pshield
