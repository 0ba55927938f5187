#pragma once
// The one formatter for every number pshield prints for people: counts as
// grouped integers with the noun in singular or plural ("1 episode",
// "12,345 states"), real numbers to a few significant digits without float
// noise ("0.95", "-1,047.6"), durations and sizes with units ("40.1 us",
// "3.82 ms", "12.3 MiB"). JSON output keeps full precision; tidy_numbers
// only drops the noise of arithmetic (0.0038172910000000004 -> 0.003817291).

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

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

inline std::string grouped(std::int64_t v) {
  if (v >= 0) return grouped(static_cast<std::uint64_t>(v));
  // -(v + 1) + 1 avoids overflow at INT64_MIN.
  return "-" + grouped(static_cast<std::uint64_t>(-(v + 1)) + 1);
}
inline std::string grouped(int v) {
  return grouped(static_cast<std::int64_t>(v));
}
inline std::string grouped(unsigned v) {
  return grouped(static_cast<std::uint64_t>(v));
}
inline std::string grouped(long long v) {
  return grouped(static_cast<std::int64_t>(v));
}
inline std::string grouped(unsigned long long v) {
  return grouped(static_cast<std::uint64_t>(v));
}

namespace detail {
// Groups the integer part of a printf'd number: "-1047.6" -> "-1,047.6".
inline std::string group_integer_part(const std::string& s) {
  const std::size_t sign = !s.empty() && s[0] == '-' ? 1 : 0;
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

inline std::string trim_zeros(std::string s) {
  if (s.find('.') == std::string::npos) return s;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

inline std::string non_finite(double v) {
  if (std::isnan(v)) return "n/a";
  return v > 0 ? "unbounded" : "-unbounded";
}
}  // namespace detail

// Fixed decimals, thousands grouped: "-1,047.6".
inline std::string fixed(double v, int decimals = 1) {
  if (!std::isfinite(v)) return detail::non_finite(v);
  char buf[400];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s == "-0" || (s.starts_with("-0.") && s.find_first_not_of("0.", 1) == std::string::npos)) s.erase(0, 1);
  return detail::group_integer_part(s);
}

// A real number to `digits` significant digits, thousands grouped, trailing
// zeros dropped, never in exponent form: 0.95, 40.6, -1,047.6 (digits 5),
// 1,234,568 (an integer part is never rounded away), 0.0000401. Integers
// print as integers (1, 200). NaN is "n/a" and infinity "unbounded".
inline std::string number(double v, int digits = 3) {
  if (!std::isfinite(v)) return detail::non_finite(v);
  if (v == 0) return "0";
  const int magnitude = static_cast<int>(std::floor(std::log10(std::fabs(v))));
  int decimals = digits - 1 - magnitude;
  if (decimals < 0) decimals = 0;
  if (decimals > 300) decimals = 300;
  return detail::trim_zeros(fixed(v, decimals));
}

// A count with its noun: "1 episode", "0 collisions", "12,345 states". The
// plural is the noun with an s unless given.
inline std::string count(std::uint64_t n, std::string_view singular, std::string_view plural = {}) {
  std::string word(n == 1 ? singular : plural.empty() ? std::string(singular) + "s" : std::string(plural));
  return grouped(n) + " " + word;
}

// Just the noun, singular or plural as n asks.
inline std::string noun(std::uint64_t n, std::string_view singular, std::string_view plural = {}) {
  if (n == 1) return std::string(singular);
  return plural.empty() ? std::string(singular) + "s" : std::string(plural);
}

// A duration to three significant digits in the unit that fits: "0 s",
// "812 ns", "40.1 us", "3.82 ms", "4.56 s", "123 s", "25 min 3 s",
// "2 h 05 min".
inline std::string duration(double s) {
  if (!std::isfinite(s)) return detail::non_finite(s);
  if (s < 0) return "-" + duration(-s);
  if (s == 0) return "0 s";
  if (s < 1e-6) return number(s * 1e9) + " ns";
  if (s < 1e-3) return number(s * 1e6) + " us";
  if (s < 1) return number(s * 1e3) + " ms";
  if (s < 1000) return number(s) + " s";
  const auto whole = static_cast<std::uint64_t>(std::llround(s));
  char buf[64];
  if (whole < 3600) {
    std::snprintf(buf, sizeof buf, "%llu min %llu s", static_cast<unsigned long long>(whole / 60),
                  static_cast<unsigned long long>(whole % 60));
  } else {
    std::snprintf(buf, sizeof buf, "%s h %02llu min", grouped(whole / 3600).c_str(),
                  static_cast<unsigned long long>(whole / 60 % 60));
  }
  return buf;
}

// The older name of duration, kept for the experiment tables.
inline std::string seconds(double s) {
  return duration(s);
}

// A size in bytes, binary units to three significant digits: "512 B",
// "1.5 KiB", "12.3 MiB", "1.25 GiB".
inline std::string bytes(std::uint64_t n) {
  if (n < 1024) return count(n, "byte");
  const char* units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double v = static_cast<double>(n) / 1024;
  std::size_t u = 0;
  while (v >= 1024 && u + 1 < std::size(units)) {
    v /= 1024;
    ++u;
  }
  return number(v) + " " + units[u];
}

// A share in [0, 1] as a percentage to three significant digits: "95%",
// "100%", "33.3%".
inline std::string percent(double share) {
  if (!std::isfinite(share)) return detail::non_finite(share);
  return number(share * 100) + "%";
}

// The double nearest to v written with 15 significant digits: the noise of
// arithmetic (sum / n, a clock difference) gone, every digit a double holds
// for sure kept. Integers and non-finite values are returned as they are.
inline double tidy(double v) {
  if (!std::isfinite(v) || v == std::trunc(v)) return v;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return std::strtod(buf, nullptr);
}

// tidy applied to every floating-point number of a JSON value, in place.
template <typename Json>
void tidy_numbers(Json& j) {
  if (j.is_number_float()) {
    j = tidy(j.template get<double>());
  } else if (j.is_structured()) {
    for (auto& v : j) tidy_numbers(v);
  }
}

}  // namespace pshield::cli
