#pragma once
// A scenario drawn as terminal text: the map, agents (A, B, ...), their goals
// (a, b, ...) and coins (1-6 by palette colour), with a legend. The caller
// decides whether to use ANSI colour and prints the string.

#include <string>

#include "pshield/models/scenario.hpp"

namespace pshield {

struct TextViewOptions {
  bool colour = false;
  std::size_t max_legend_agents = 26;
};

[[nodiscard]] std::string render_text(const Scenario& scenario, const TextViewOptions& options = {});

}  // namespace pshield
