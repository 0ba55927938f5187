// Fuzz target: a policy (pshield-policy/1, what `pshield train` writes), read
// as `pshield run SCENARIO --policy` reads it, against the scenario of the
// bad-input corpus (tests/data/good/two_agents_see_each_other.json). The
// reader is the CLI's (cli/policy.cpp), compiled into the target. See
// fuzz_support.hpp for what counts as a finding.

#include "fuzz_support.hpp"
#include "policy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<pshield::Scenario> scenarios =
      pshield::fuzz::load_scenarios({"tests/data/good/two_agents_see_each_other.json"});
  const std::string_view text = pshield::fuzz::as_text(data, size);
  pshield::fuzz::self_test_trap(text);
  for (const pshield::Scenario& sc : scenarios) {
    pshield::fuzz::reads_cleanly([&] { (void)pshield::cli::parse_policy(text, "fuzz.policy.json", sc); });
  }
  return 0;
}
