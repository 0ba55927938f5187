// Fuzz target: a certificate as `pshield explain CERT` reads it, without a
// scenario: the shape check (check_certificate_shape, the verify library's),
// then the plain-words description (cli/explain.cpp, compiled into the
// target), which must not fail on anything the shape check passed. See
// fuzz_support.hpp for what counts as a finding.

#include "command.hpp"
#include "explain.hpp"
#include "fuzz_support.hpp"
#include "pshield/verify/certificate.hpp"

// explain.cpp also registers the subcommand, which calls this (cli/main.cpp
// defines it); the target never registers a subcommand.
void pshield::cli::add_common_options(CLI::App& /*sub*/, Common& /*common*/) {}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = pshield::fuzz::as_text(data, size);
  pshield::fuzz::self_test_trap(text);
  pshield::fuzz::reads_cleanly([&] {
    const nlohmann::json cert = pshield::parse_json_text(text, "fuzz.cert");
    pshield::check_certificate_shape(cert, "fuzz.cert");
    (void)pshield::cli::explain_certificate(cert);
  });
  return 0;
}
