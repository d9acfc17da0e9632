// libFuzzer target: lcpr's whole command line (every command's options, validators and bounds)
// on arbitrary argument vectors: the input, split at NUL bytes, is the arguments after "lcpr".
// The commands themselves do not run: each subcommand gets a parse-complete callback, which CLI11
// calls once the subcommand's options are parsed, validated and checked against their
// requirements, and which stops the parse there (the command's own callback, which owns its
// options, stays in place). Parsing must either reach that point or throw a CLI11 parse error,
// and the line lcpr prints for that error must be one line of bounded length starting
// "lcpr: error: ". Any other exception, a crash or a sanitizer report is a finding.
#include <CLI/CLI.hpp>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "cli/Commands.hpp"
#include "cli/ParseErrorLine.hpp"

namespace {

/// Thrown by each subcommand's parse-complete callback: the command line parsed and validated.
struct Parsed {
  int unused = 0;
};

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "cli_options: %s\n", what.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;  // a command line, not a file
  std::vector<std::string> args = {"lcpr"};
  std::string current;
  for (std::size_t i = 0; i < size && args.size() < 64; ++i) {
    if (data[i] == 0) {
      args.push_back(current);
      current.clear();
    } else {
      current.push_back(static_cast<char>(data[i]));
    }
  }
  if (!current.empty() || size == 0) args.push_back(current);
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  const int argc = static_cast<int>(argv.size());

  CLI::App app{"lcpr"};
  lcpr::cli::addCommands(app);
  for (CLI::App* sub : app.get_subcommands({})) sub->parse_complete_callback([] { throw Parsed{}; });
  try {
    app.parse(argc, argv.data());
  } catch (const Parsed&) {
    return 0;
  } catch (const CLI::ParseError& e) {
    const std::optional<std::string> line = lcpr::cli::parseErrorLine(app, e, argc, argv.data());
    if (!line) return 0;  // --help, --version
    if (line->rfind("lcpr: error: ", 0) != 0) finding("no 'lcpr: error: ' prefix: " + *line);
    if (line->find('\n') != line->size() - 1) finding("not one line: " + *line);
    if (line->size() > 800) finding("a line of " + std::to_string(line->size()) + " characters");
  }
  return 0;
}
