#include "cli/ParseErrorLine.hpp"

#include <CLI/CLI.hpp>

#include "cli/OneLine.hpp"

namespace lcpr::cli {

std::optional<std::string> parseErrorLine(CLI::App& app, const CLI::ParseError& e, int argc,
                                          const char* const* argv) {
  if (e.get_exit_code() == 0 || dynamic_cast<const CLI::RuntimeError*>(&e) != nullptr) return std::nullopt;
  const auto subcommands = app.get_subcommands();
  if (subcommands.empty() && argc > 1 && argv[1][0] != '-') {
    std::string known;
    for (const CLI::App* c : app.get_subcommands({})) known += (known.empty() ? "" : ", ") + c->get_name();
    return "lcpr: error: unknown command '" + oneLine(argv[1], 80) + "' (the commands: " + known + ")\n";
  }
  const std::string name = subcommands.empty() ? "" : subcommands.back()->get_name();
  return "lcpr: error: " + oneLine((name.empty() ? "" : name + ": ") + e.what()) + " (lcpr " +
         (name.empty() ? "" : name + " ") + "--help lists the options)\n";
}

}  // namespace lcpr::cli
