#pragma once
// A one-line progress display on stderr: shown only on a terminal and not
// with --quiet; rewritten in place at most ten times a second.

#include <unistd.h>

#include <chrono>
#include <iostream>
#include <string>

namespace pshield::cli {

class ProgressLine {
 public:
  explicit ProgressLine(bool quiet) : enabled_(!quiet && isatty(STDERR_FILENO) != 0) {}
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  ~ProgressLine() { finish(); }

  void update(const std::string& text) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (shown_ && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    shown_ = true;
    const double s = std::chrono::duration<double>(now - start_).count();
    std::cerr << "\r\x1b[2K" << text << "  [" << static_cast<long>(s) << " s]" << std::flush;
  }

  void finish() {
    if (enabled_ && shown_) std::cerr << "\r\x1b[2K" << std::flush;
    shown_ = false;
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace pshield::cli
