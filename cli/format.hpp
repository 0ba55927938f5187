#pragma once
// Numbers for people: thousands grouped ("12,345,678"), fixed decimals.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace pshield::cli {

inline std::string grouped(std::uint64_t v) {
  std::string digits = std::to_string(v);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

// Fixed decimals, thousands grouped: "-1,047.6".
inline std::string fixed(double v, int decimals = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  const std::string s = buf;
  const std::size_t sign = s[0] == '-' ? 1 : 0;
  std::size_t end = s.find('.');
  if (end == std::string::npos) end = s.size();
  // Built by appending (an insert here trips GCC 12's -Wstringop-overflow at -O3).
  std::string out = s.substr(0, sign);
  for (std::size_t k = sign; k < end; ++k) {
    if (k > sign && (end - k) % 3 == 0) out += ',';
    out += s[k];
  }
  out += s.substr(end);
  return out;
}

// Seconds with three significant digits ("0.0123 s", "4.56 s", "123 s").
inline std::string seconds(double s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g s", s);
  return buf;
}

}  // namespace pshield::cli
