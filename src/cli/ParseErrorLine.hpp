#pragma once
// Torch-free: what `lcpr` prints for a command line it cannot parse.
#include <optional>
#include <string>

namespace CLI {
class App;
class ParseError;
}  // namespace CLI

namespace lcpr::cli {

/// The one line (ending in '\n') that main() prints for the parse error `e` of `app` over the
/// arguments argv[0..argc), "lcpr: error: <command>: <problem> (lcpr <command> --help lists the
/// options)", or for an unknown command the list of commands; bounded in length whatever the
/// arguments hold (cli/OneLine.hpp). std::nullopt where CLI11's own handling applies: --help and
/// --version (exit code 0) and a failed rank of `train --nproc` passing its status on.
std::optional<std::string> parseErrorLine(CLI::App& app, const CLI::ParseError& e, int argc,
                                          const char* const* argv);

}  // namespace lcpr::cli
