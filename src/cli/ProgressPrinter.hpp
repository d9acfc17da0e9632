#pragma once
// Progress lines for long commands: at most one every `interval` seconds per stage, plus the
// first and the last, so that a user (or a CI log) always sees the run moving.
#include <chrono>
#include <cstddef>
#include <iostream>
#include <string>

#include "eval/XmlText.hpp"

namespace lcpr::cli {

class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet = false, double interval_s = 2.0, std::ostream& out = std::cerr)
      : quiet_(quiet), interval_(interval_s), out_(out) {}

  /// `stage` names what is counted ("database", "queries"); `unit` the things counted.
  void update(const std::string& stage, std::size_t done, std::size_t total, std::size_t failed,
              double seconds, const std::string& unit = "frames") {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    const bool changed = stage != stage_;
    if (!changed && done != total && std::chrono::duration<double>(now - last_).count() < interval_) return;
    stage_ = stage;
    last_ = now;
    const double rate = seconds > 0.0 ? static_cast<double>(done) / seconds : 0.0;
    out_ << "  " << stage << ": " << done << "/" << total << " " << unit;
    if (total > 0) out_ << " (" << (100 * done / total) << " %)";
    if (rate > 0.0) {
      out_ << ", " << fixed(rate, rate < 10 ? 2 : 1) << " " << unit << "/s";
      if (done < total) out_ << ", about " << fixed(static_cast<double>(total - done) / rate, 0) << " s left";
    }
    if (failed > 0) out_ << ", " << failed << " unreadable";
    out_ << std::endl;
  }

 private:
  bool quiet_;
  double interval_;
  std::ostream& out_;
  std::string stage_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace lcpr::cli
