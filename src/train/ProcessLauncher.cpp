#include "train/ProcessLauncher.hpp"

#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ostream>
#include <thread>

#include "core/Error.hpp"

namespace lcpr {
namespace {

volatile sig_atomic_t g_signal = 0;

void onSignal(int sig) {
  g_signal = sig;
}

int statusCode(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

pid_t spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(std::string("lcpr train --nproc: cannot start a rank: ") + std::strerror(errno));
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(1);  // the launcher died before prctl
    ::execv("/proc/self/exe", argv.data());
    ::_exit(127);
  }
  return pid;
}

}  // namespace

int ProcessLauncher::freePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw Error(std::string("cannot open a socket: ") + std::strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    throw Error(std::string("cannot find a free port: ") + std::strerror(errno));
  }
  ::close(fd);
  return ntohs(addr.sin_port);
}

int ProcessLauncher::run(const std::vector<std::string>& args, int nproc, int port,
                         std::ostream& diagnostics) {
  if (nproc < 1) throw Error("--nproc must be >= 1");
  if (port == 0) port = freePort();
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  ::sigemptyset(&sa.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);
  struct sigaction old_hup {};
  ::sigaction(SIGHUP, &sa, &old_hup);

  std::vector<pid_t> ranks;
  std::vector<bool> alive;
  auto stopAll = [&](int sig) {
    for (std::size_t r = 0; r < ranks.size(); ++r)
      if (alive[r]) ::kill(ranks[r], sig);
  };
  try {
    for (int r = 0; r < nproc && g_signal == 0; ++r) {  // a signal stops the spawning at once
      std::vector<std::string> a = args;
      a.insert(a.end(), {"--rank", std::to_string(r), "--world-size", std::to_string(nproc), "--master-addr",
                         "127.0.0.1", "--master-port", std::to_string(port)});
      ranks.push_back(spawn(a));
      alive.push_back(true);
    }
  } catch (...) {
    stopAll(SIGTERM);
    for (pid_t p : ranks) ::waitpid(p, nullptr, 0);
    throw;
  }
  int result = 0;
  std::size_t running = ranks.size();
  auto deadline = std::chrono::steady_clock::time_point::max();
  while (running > 0) {
    if (g_signal != 0) {
      stopAll(g_signal);
      g_signal = 0;
      // The ranks stop after their current step and write the checkpoint; one that does not
      // (stuck in a collective with a rank that died) is killed.
      if (deadline == std::chrono::steady_clock::time_point::max())
        deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        stopAll(SIGKILL);
        deadline = std::chrono::steady_clock::time_point::max();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    for (std::size_t r = 0; r < ranks.size(); ++r) {
      if (ranks[r] != pid || !alive[r]) continue;
      alive[r] = false;
      --running;
      const int code = statusCode(status);
      if (code != 0 && result == 0) {
        result = code;
        diagnostics << "lcpr train: rank " << r << " failed (exit status " << code
                    << "); stopping the others\n";
        stopAll(SIGTERM);
        deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      }
    }
  }
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
  ::sigaction(SIGHUP, &old_hup, nullptr);
  return result;
}

}  // namespace lcpr
