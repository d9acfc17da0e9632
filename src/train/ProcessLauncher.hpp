#pragma once
// Torch-free.
#include <ostream>
#include <string>
#include <vector>

namespace lcpr {

/// `lcpr train --nproc N` on one machine: runs this executable N times as ranks 0 .. N-1 of one
/// world (each with --rank r --world-size N --master-addr 127.0.0.1 --master-port P appended to
/// `args`), like torchrun's standalone mode.
class ProcessLauncher {
 public:
  /// Starts the ranks and waits for all of them. If one fails, the others are stopped (SIGTERM,
  /// then SIGKILL after 10 s); SIGINT / SIGTERM / SIGHUP to the launcher stop the spawning and are
  /// passed on to the ranks; a rank
  /// dies with the launcher (PR_SET_PDEATHSIG). `port` 0 picks a free port. Returns 0 when every
  /// rank succeeded, else the first failing rank's exit status (128 + signal when killed).
  /// `diagnostics` receives one line for the rank that failed first. Throws lcpr::Error if a
  /// process cannot be started.
  static int run(const std::vector<std::string>& args, int nproc, int port, std::ostream& diagnostics);

  /// A TCP port on 127.0.0.1 that was free a moment ago (bind to port 0).
  static int freePort();
};

}  // namespace lcpr
