#include "train/ProgressBar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace lcpr {

ProgressBar::ProgressBar(std::ostream& out, bool tty, std::string label, std::size_t total, std::string unit,
                         std::size_t start, double plain_interval_s)
    : out_(out),
      tty_(tty),
      label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      plain_interval_s_(plain_interval_s),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_),
      first_done_(start) {}

bool ProgressBar::stdoutIsTty() {
  return ::isatty(STDOUT_FILENO) == 1;
}

std::string ProgressBar::clock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = static_cast<long>(std::lround(seconds));
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

std::string ProgressBar::line(std::size_t done, const std::string& detail, double elapsed) const {
  std::ostringstream s;
  s << label_ << " ";
  if (tty_) {
    constexpr int kWidth = 20;
    const int filled = total_ ? static_cast<int>(kWidth * std::min(done, total_) / total_) : kWidth;
    s << "[" << std::string(filled, '#') << std::string(kWidth - filled, '.') << "] ";
  }
  s << done << "/" << total_;
  if (!detail.empty()) s << " " << detail;
  const std::size_t fresh = done > first_done_ ? done - first_done_ : 0;
  if (fresh > 0) {
    const double per = elapsed / static_cast<double>(fresh);
    char buf[32];
    std::snprintf(buf, sizeof buf, per < 10 ? "%.2f" : "%.1f", per);
    s << " " << buf << " s/" << unit_;
    s << (done >= total_ ? " took " + clock(elapsed)
                         : " ETA " + clock(per * static_cast<double>(total_ - done)));
  }
  return s.str();
}

void ProgressBar::update(std::size_t done, const std::string& detail) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  if (drawn_ && since < (tty_ ? 0.1 : plain_interval_s_) && done < total_) return;
  const std::string text = line(done, detail, std::chrono::duration<double>(now - start_).count());
  if (tty_) {
    out_ << "\r" << text;
    if (text.size() < last_width_) out_ << std::string(last_width_ - text.size(), ' ');
    last_width_ = text.size();
  } else {
    out_ << text << "\n";
  }
  out_.flush();
  last_draw_ = now;
  last_done_ = done;
  last_detail_ = detail;
  drawn_ = true;
}

void ProgressBar::finish(const std::string& detail) {
  // Always show the final state, but in a log (no terminal) not twice when update() drew it.
  const bool shown = drawn_ && !tty_ && last_done_ == total_ && last_detail_ == detail;
  drawn_ = false;
  if (!shown) update(total_, detail);
  if (tty_) out_ << "\n";
  out_.flush();
}

}  // namespace lcpr
