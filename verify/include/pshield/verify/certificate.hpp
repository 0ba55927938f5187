#pragma once
// Safety certificates, format pshield-certificate/1 (docs/formats/certificate.md):
// what was checked (scenario digests, semantics and options, property,
// initial set, method), the verdict, the statistics, and the counterexample
// when the property fails. check_certificate re-derives all of it.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pshield/synth/shield.hpp"
#include "pshield/verify/compositional.hpp"
#include "pshield/verify/result.hpp"

namespace pshield {

inline constexpr std::string_view kCertificateFormat = "pshield-certificate/1";
inline constexpr std::string_view kSemanticsId = "pshield/1";

enum class Method : std::uint8_t { exhaustive, compositional };
[[nodiscard]] std::string_view to_string(Method m) noexcept;

struct CertifyOptions {
  enum class Choice : std::uint8_t { automatic, exhaustive, compositional };
  Choice method = Choice::automatic;
  ExhaustiveOptions exhaustive;
};

struct CertifyRun {
  Method method = Method::exhaustive;
  Verdict verdict = Verdict::certified;
  std::optional<ExhaustiveResult> exhaustive;
  std::optional<CompositionalResult> compositional;
  std::string fallback_reason;  // why auto left the compositional method
  double seconds = 0;
  std::uint64_t peak_memory_bytes = 0;
};

// Runs the chosen method: auto tries the compositional check and falls back
// to the exhaustive one when it is inconclusive and the joint space fits the
// budget.
[[nodiscard]] CertifyRun certify(const Shield& shield, const CertifyOptions& options);

[[nodiscard]] std::string sha256_hex(std::string_view data);
[[nodiscard]] std::string scenario_digest(const Scenario& scenario);
[[nodiscard]] std::string map_digest(const Grid& grid);

[[nodiscard]] nlohmann::ordered_json make_certificate(const Shield& shield, const CertifyOptions& options,
                                                      const CertifyRun& run);

struct CertificateCheck {
  bool ok = true;
  std::vector<std::string> problems;  // empty when ok
  // The certificate is for another scenario (its digest differs): the one
  // problem says so, and nothing else was checked.
  bool other_scenario = false;
};

// The shape of a pshield-certificate/1, without a scenario: every field by
// type and range (docs/formats/certificate.md), as far as describing it
// (`pshield explain`) and re-checking it need. Throws pshield::Error
// (pshield.cert.E001) naming the file and the JSON pointer of the first
// field of the wrong shape; the message says what was expected, never what
// was found. check_certificate runs it first, with `claims`: then the fields
// check-cert refutes (exit 1) rather than refuses, the claims, are not
// thrown for: a figure of stats that re-checking does not re-derive out of
// its type or range adds check-cert's problem to *claims; `tool` is left to
// check-cert's check 3; a violated verdict may lack its counterexample (the
// replay says so).
void check_certificate_shape(const nlohmann::json& certificate, const std::string& file,
                             std::vector<std::string>* claims = nullptr);

// The figure stats[key] when it is an integer in lo..hi (nullopt otherwise,
// or when stats is not an object or lacks it).
[[nodiscard]] std::optional<std::uint64_t> certificate_figure(const nlohmann::json& stats, const char* key,
                                                              std::uint64_t lo, std::uint64_t hi);

// Checks a certificate against a scenario: format, digests, options, the
// verdict and figures by re-running the check, and the counterexample by
// replaying it through the step function T with the shield. Throws
// pshield::Error for a certificate that is not well-formed.
struct CheckLimits {
  // The re-run uses the certificate's budget, but never more than this.
  std::uint64_t max_states = std::uint64_t{1} << 32;
};

[[nodiscard]] CertificateCheck check_certificate(const nlohmann::json& certificate, const Scenario& scenario,
                                                 const std::string& file, const CheckLimits& limits = {});

// Peak resident memory of this process so far, in bytes (0 when unknown).
[[nodiscard]] std::uint64_t peak_memory_bytes();

}  // namespace pshield
