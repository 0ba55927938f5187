#pragma once
// The channel for internal invariants, apart from bad input: a broken
// PSHIELD_ASSERT is a bug in pshield (or a library caller breaking a
// documented precondition), never a user's mistake. It throws InternalError,
// which names the source line; the command line reports it as
// pshield.internal.E001 with exit code 4 (docs/errors.md). The checks are
// cheap and stay on in every build type.

#include <stdexcept>
#include <string>
#include <string_view>

namespace pshield {

class InternalError : public std::logic_error {
 public:
  InternalError(std::string_view condition, std::string_view file, int line, std::string_view message);
};

[[noreturn]] void assertion_failed(const char* condition, const char* file, int line, std::string_view message);

}  // namespace pshield

#define PSHIELD_ASSERT(condition, message) \
  ((condition) ? static_cast<void>(0) : ::pshield::assertion_failed(#condition, __FILE__, __LINE__, (message)))
