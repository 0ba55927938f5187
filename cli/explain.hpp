#pragma once
// A certificate in plain words, for `pshield explain CERT` and for what
// `pshield certify` prints: the verdict, what was proved and under which
// assumptions (motion, sensing ranges, the shield rule, the parked model,
// the action set), by which method and why, with which evidence (states and
// transitions, configurations, performance episodes), the time and memory,
// and for a violation the counterexample step by step with the clause that
// broke.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pshield::cli {

struct ExplainOptions {
  // Agent names by index, when the caller has the scenario; otherwise
  // they are taken from the certificate where it names them.
  std::vector<std::string> agent_names;
  // Steps of a counterexample printed in full; the rest are counted.
  std::size_t max_steps_shown = 50;
};

// The description; the certificate must have passed check_certificate_shape
// (pshield/verify/certificate.hpp).
[[nodiscard]] std::string explain_certificate(const nlohmann::json& cert, const ExplainOptions& options = {});

}  // namespace pshield::cli
