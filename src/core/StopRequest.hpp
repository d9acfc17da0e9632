#pragma once
// A process-wide request to stop long work, set by the CLI's signal handler (SIGINT, SIGTERM,
// SIGHUP) and checked by long loops at points where stopping keeps every output whole: the
// trainer after an optimiser step (it writes last.pth.tar first), the evaluator between frames.
#include <stdexcept>
#include <string>

namespace lcpr {

/// Records `signal` as the reason to stop. Async-signal-safe.
void requestStop(int signal) noexcept;
/// The signal that asked to stop, or 0.
int stopSignal() noexcept;
/// Clears a request (tests; a process that handled one and goes on).
void clearStopRequest() noexcept;

/// Thrown where long work stops on request. Not an lcpr::Error, so that no handler of bad input
/// (skip an unreadable frame, say) mistakes it for one. what(): the work stopped and what was
/// kept, e.g. "training stopped at epoch 2, step 10 of 37; last.pth.tar holds it (--resume goes on)".
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& what_was_kept)
      : std::runtime_error(what_was_kept), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// Throws Interrupted(stopSignal(), what_was_kept) if a stop was requested.
void throwIfStopRequested(const std::string& what_was_kept);

/// "SIGTERM", "SIGINT", ... ("signal N" for others).
std::string signalName(int signal);

}  // namespace lcpr
