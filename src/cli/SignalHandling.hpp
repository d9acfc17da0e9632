#pragma once
// How the lcpr executable reacts to signals.
// - SIGINT, SIGTERM, SIGHUP, first time: a stop request (core/StopRequest.hpp). Long commands
//   stop at their next safe point (training: after the current step, writing last.pth.tar;
//   evaluation: before its outputs replace the previous ones), print one line saying what was
//   kept, and exit with 128 + the signal (130, 143, 129).
// - The same signals a second time, or while nothing long runs: the temporary files of writes in
//   progress are removed, one line is printed and the process exits at once with 128 + signal.
//   Atomic writes leave the previous file whole either way.
// - SIGXFSZ (a file-size limit, ulimit -f) is ignored, so that a write beyond it fails with
//   EFBIG and is reported like a full disk instead of killing the process.
// - SIGPIPE is left as it is: `lcpr ... | head` ends quietly as Unix tools do.

namespace lcpr::cli {

/// Installs the handlers (once, first thing in main).
void installSignalHandlers();

/// While alive, the first stop signal only requests a stop (the command checks for it); outside
/// any such scope a signal ends the process at once. Nestable.
class StopPoint {
 public:
  StopPoint();
  ~StopPoint();
  StopPoint(const StopPoint&) = delete;
  StopPoint& operator=(const StopPoint&) = delete;
};

}  // namespace lcpr::cli
