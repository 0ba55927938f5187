#include "pshield/models/text_view.hpp"

#include <algorithm>
#include <array>

namespace pshield {

namespace {

constexpr std::array<const char*, 6> kAnsi{"\x1b[31m", "\x1b[32m", "\x1b[34m", "\x1b[35m", "\x1b[33m", "\x1b[36m"};
constexpr const char* kReset = "\x1b[0m";
constexpr const char* kBold = "\x1b[1m";
constexpr const char* kDim = "\x1b[2m";

std::size_t palette_index(std::string_view colour) {
  const auto p = coin_palette();
  return static_cast<std::size_t>(std::find(p.begin(), p.end(), colour) - p.begin());
}

const char* coin_ansi(std::string_view colour) {
  static constexpr std::array<const char*, 6> kCoin{"\x1b[31m", "\x1b[32m", "\x1b[34m",
                                                    "\x1b[35m", "\x1b[33m", "\x1b[90m"};
  return kCoin[palette_index(colour) % kCoin.size()];
}

char agent_glyph(std::size_t i) {
  return i < 26 ? static_cast<char>('A' + i) : '+';
}
char goal_glyph(std::size_t i) {
  return i < 26 ? static_cast<char>('a' + i) : '-';
}

struct Mark {
  enum Kind : std::uint8_t { none, agent, goal, coin } kind = none;
  std::size_t index = 0;
};

}  // namespace

std::string render_text(const Scenario& s, const TextViewOptions& options) {
  const Grid& g = s.grid();
  std::vector<Mark> marks(g.cell_count());
  for (std::size_t c = 0; c < s.coins().size(); ++c) marks[s.coins()[c].cell] = {Mark::coin, c};
  for (std::size_t i = 0; i < s.agents().size(); ++i) {
    if (const auto* goal = std::get_if<GoalTask>(&s.agents()[i].task)) {
      if (marks[goal->goal].kind == Mark::none) marks[goal->goal] = {Mark::goal, i};
    }
  }
  for (std::size_t i = 0; i < s.agents().size(); ++i) marks[s.agents()[i].start] = {Mark::agent, i};

  const bool colour = options.colour;
  std::string out;
  out += s.name() + ": " + std::to_string(g.width()) + " x " + std::to_string(g.height()) + ", " +
         std::to_string(s.agents().size()) + " agent" + (s.agents().size() == 1 ? "" : "s") + ", " +
         std::to_string(s.coins().size()) + " coin" + (s.coins().size() == 1 ? "" : "s") + "\n";
  out.reserve(out.size() + static_cast<std::size_t>((g.width() + 1) * g.height()) * (colour ? 8 : 1));
  for (std::int64_t y = 0; y < g.height(); ++y) {
    for (std::int64_t x = 0; x < g.width(); ++x) {
      const Cell c = g.index({x, y});
      const Mark m = marks[c];
      switch (m.kind) {
        case Mark::agent:
          if (colour) out += std::string(kBold) + kAnsi[m.index % kAnsi.size()];
          out += agent_glyph(m.index);
          if (colour) out += kReset;
          break;
        case Mark::goal:
          if (colour) out += kAnsi[m.index % kAnsi.size()];
          out += goal_glyph(m.index);
          if (colour) out += kReset;
          break;
        case Mark::coin: {
          const auto& col = s.coins()[m.index].colour;
          if (colour) {
            out += std::string(coin_ansi(col)) + "\u25cf" + kReset;
          } else {
            out += static_cast<char>('1' + palette_index(col));
          }
          break;
        }
        case Mark::none:
          if (!g.is_free(c)) {
            out += colour ? "\u2588" : "#";
          } else if (colour) {
            out += std::string(kDim) + "." + kReset;
          } else {
            out += '.';
          }
          break;
      }
    }
    out += '\n';
  }

  const std::size_t shown = std::min(s.agents().size(), options.max_legend_agents);
  for (std::size_t i = 0; i < shown; ++i) {
    const AgentSpec& a = s.agents()[i];
    std::string line = "  ";
    line += agent_glyph(i);
    line += ' ';
    line += a.name + "  " + to_string(g.coord(a.start));
    if (const auto* goal = std::get_if<GoalTask>(&a.task)) {
      line += " -> " + to_string(g.coord(goal->goal)) + " (goal " + goal_glyph(i) + ")";
    } else {
      const auto& col = std::get<CoinTask>(a.task).colour;
      line += " collects " + col + " coins (" + static_cast<char>('1' + palette_index(col)) + ")";
    }
    line += ", range " + std::to_string(a.sensing_range) + ", " + std::string(a.motion.name()) +
            (a.shielded ? "" : ", UNSHIELDED");
    if (colour) line = std::string(kAnsi[i % kAnsi.size()]) + line + kReset;
    out += line + "\n";
  }
  if (shown < s.agents().size()) out += "  ... and " + std::to_string(s.agents().size() - shown) + " more agents\n";
  return out;
}

}  // namespace pshield
