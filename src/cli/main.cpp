// lcpr: LiDAR-camera place recognition (LCPR, Zhou et al., RA-L 2024) in C++.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "cli/Commands.hpp"
#include "core/Error.hpp"
#include "model/AsanTensorCache.hpp"

int main(int argc, char** argv) {
  // glibc returns every large tensor to the OS and maps it again: 2-3.5x slower (TOOLCHAIN.md).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  lcpr::useAsanTensorCache();  // the same for a sanitizer build, whose allocator ignores mallopt

  CLI::App app{"lcpr: multimodal (LiDAR + six cameras) place recognition, a C++ LCPR"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("lcpr ") + LCPR_VERSION);
  lcpr::cli::addVersionCommand(app);
  lcpr::cli::addPrepareCommand(app);
  lcpr::cli::addProjectCommand(app);
  lcpr::cli::addImagesCommand(app);
  lcpr::cli::addSynthCommand(app);
  lcpr::cli::addCheckpointInfoCommand(app);
  lcpr::cli::addIndexCommand(app);
  lcpr::cli::addQueryCommand(app);
  lcpr::cli::addTrainCommand(app);
  lcpr::cli::addEvalCommand(app);
  lcpr::cli::addDescribeCommand(app);
  lcpr::cli::addLoopsCommand(app);
  lcpr::cli::addBenchCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const lcpr::Error& e) {
    std::cerr << "lcpr: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "lcpr: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
