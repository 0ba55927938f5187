#pragma once
// A one-line progress display on stderr: shown only on a terminal and not
// with --quiet or --json; rewritten in place at most ten times a second.
// With a known total it draws a bar with the count, the rate and the time
// left; without one, the count and the rate.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>

#include "format.hpp"

namespace pshield::cli {

class ProgressLine {
 public:
  explicit ProgressLine(bool quiet) : enabled_(!quiet && isatty(STDERR_FILENO) != 0) {}
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  ~ProgressLine() { finish(); }

  [[nodiscard]] bool enabled() const noexcept { return enabled_; }

  // Free text, with the time elapsed.
  void update(const std::string& text) {
    if (!due()) return;
    std::cerr << "\r\x1b[2K" << text << "  [" << duration(std::round(elapsed())) << "]" << std::flush;
  }

  // `done` of `total` (0: unknown) `unit`s: a bar, the rate and the time left.
  void update(const std::string& label, std::uint64_t done, std::uint64_t total, const std::string& unit) {
    if (!due()) return;
    const double s = elapsed();
    const double rate = s > 0 ? static_cast<double>(done) / s : 0;
    std::string line = label + " ";
    if (total > 0) {
      constexpr int kWidth = 24;
      const auto filled =
          static_cast<int>(kWidth * static_cast<double>(std::min(done, total)) / static_cast<double>(total));
      line += "[" + std::string(static_cast<std::size_t>(filled), '#') +
              std::string(static_cast<std::size_t>(kWidth - filled), '.') + "] ";
      line += grouped(done) + "/" + grouped(total) + " " + unit;
    } else {
      line += grouped(done) + " " + unit;
    }
    line += ", " + number(rate) + " " + unit + "/s";
    if (total > 0 && rate > 0 && done < total) {
      line += ", " + duration(std::round(static_cast<double>(total - done) / rate)) + " left";
    }
    std::cerr << "\r\x1b[2K" << line << "  [" << duration(std::round(s)) << "]" << std::flush;
  }

  void finish() {
    if (enabled_ && shown_) std::cerr << "\r\x1b[2K" << std::flush;
    shown_ = false;
  }

 private:
  bool due() {
    if (!enabled_) return false;
    const auto now = std::chrono::steady_clock::now();
    if (shown_ && now - last_ < std::chrono::milliseconds(100)) return false;
    last_ = now;
    shown_ = true;
    return true;
  }
  [[nodiscard]] double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace pshield::cli
