// lcpr: LiDAR-camera place recognition (LCPR, Zhou et al., RA-L 2024) in C++.
#include <c10/util/Exception.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <new>
#include <optional>
#include <string>

#include "cli/Commands.hpp"
#include "cli/OneLine.hpp"
#include "cli/ParseErrorLine.hpp"
#include "cli/SignalHandling.hpp"
#include "core/AllocatorTuning.hpp"
#include "core/Error.hpp"
#include "core/StopRequest.hpp"
#include "model/AsanTensorCache.hpp"

int main(int argc, char** argv) {
  // glibc would return large tensors to the OS and fault them in again (docs/PLATFORM.md "Allocator").
  lcpr::tuneAllocatorForTensors();
  lcpr::useAsanTensorCache();  // the same for a sanitizer build, whose allocator ignores glibc's settings
  lcpr::cli::installSignalHandlers();

  CLI::App app{"lcpr: multimodal (LiDAR + six cameras) place recognition, a C++ LCPR"};
  lcpr::cli::addCommands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help / --version (exit code 0) print what was asked for; a failing rank of
    // `train --nproc` passes its exit status on. Every other parse error is one line and 1.
    const std::optional<std::string> line = lcpr::cli::parseErrorLine(app, e, argc, argv);
    if (!line) return app.exit(e);
    std::cerr << *line;
    return 1;
  } catch (const lcpr::Interrupted& e) {
    std::cerr << "lcpr: " << lcpr::signalName(e.signal()) << ": " << lcpr::cli::oneLine(e.what()) << "\n";
    return 128 + e.signal();
  } catch (const c10::Error& e) {
    // LibTorch's errors carry a C++ backtrace of 20 to 40 lines: the message alone, and an
    // allocation failure said as such.
    const std::string what = e.what_without_backtrace();
    if (what.find("can't allocate memory") != std::string::npos ||
        what.find("not enough memory") != std::string::npos)
      std::cerr << "lcpr: error: out of memory: " << lcpr::cli::oneLine(what, 300)
                << " (smaller sizes, batches or fewer threads may fit)\n";
    else
      std::cerr << "lcpr: error: " << lcpr::cli::oneLine(what) << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "lcpr: error: out of memory (smaller sizes, batches or fewer threads may fit)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "lcpr: error: " << lcpr::cli::oneLine(e.what()) << "\n";
    return 1;
  }
  return 0;
}
