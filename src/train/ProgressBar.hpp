#pragma once
// Torch-free. Our own because Debian packages no C++ progress-bar library (docs/PLATFORM.md).
#include <chrono>
#include <cstddef>
#include <ostream>
#include <string>

namespace lcpr {

/// A progress display for one phase of known length (an epoch's steps, a descriptor cache).
/// On a terminal: one line redrawn in place (at most 10 times a second):
///   epoch 3/20 [##########..........] 120/240 loss 0.4123 1.02 s/step ETA 2:03
/// Otherwise (a log file, a pipe): a plain line every `plain_interval_s` seconds and at the end,
/// so logs stay readable.
class ProgressBar {
 public:
  /// `tty`: redraw in place; `label` starts the line, `unit` names one item ("step", "frame");
  /// `start`: items already done when the phase begins (a resumed epoch), left out of the rate.
  ProgressBar(std::ostream& out, bool tty, std::string label, std::size_t total, std::string unit,
              std::size_t start = 0, double plain_interval_s = 10.0);

  /// `done` items finished; `detail` (e.g. "loss 0.4123") is shown after the count.
  void update(std::size_t done, const std::string& detail = "");
  /// Draws the final state and ends the line.
  void finish(const std::string& detail = "");

  /// True when stdout is a terminal.
  static bool stdoutIsTty();
  /// "1:02:03" or "2:03" for a duration in seconds.
  static std::string clock(double seconds);

 private:
  std::string line(std::size_t done, const std::string& detail, double elapsed) const;

  std::ostream& out_;
  bool tty_;
  std::string label_, unit_;
  std::size_t total_;
  double plain_interval_s_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::size_t first_done_ = 0;  ///< items done when the phase began
  bool drawn_ = false;
  std::size_t last_width_ = 0;
  std::size_t last_done_ = 0;   ///< the count of the last line drawn
  std::string last_detail_;     ///< its detail text
};

}  // namespace lcpr
