// The layers' CMake dependencies are exactly what their sources include: for every library of
// src/ (and the Python module), the set of lcpr libraries it links (src/CMakeLists.txt,
// src/cli/CMakeLists.txt, python/CMakeLists.txt) equals the set of layers whose headers its .hpp
// and .cpp files include. A missing one compiles today only through another layer's dependency; an
// extra one is a link the code does not need. Public headers (include/lcpr/) belong to runtime,
// except the header-only ones that every layer may include.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "support/TestEnv.hpp"

namespace lcpr::test {
namespace {

namespace fs = std::filesystem;

using Layers = std::set<std::string>;

/// Public headers with no code behind them (any layer may include them without linking runtime).
const Layers kHeaderOnlyPublic = {"Error.hpp", "Sensors.hpp", "Version.hpp"};

std::string joined(const Layers& s) {
  std::string out;
  for (const std::string& l : s) out += (out.empty() ? "" : " ") + l;
  return out.empty() ? "(none)" : out;
}

/// The layers whose headers the files of `dir` include ("<layer>/..." and "lcpr/...").
Layers includedLayers(const fs::path& dir, const std::string& self) {
  static const std::regex include("^#include \"([a-z]+)/([A-Za-z0-9_]+\\.hpp)\"");
  Layers out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".cpp" && ext != ".hpp") continue;
    std::ifstream in(e.path());
    std::string line;
    std::smatch m;
    while (std::getline(in, line)) {
      if (!std::regex_search(line, m, include)) continue;
      std::string layer = m[1];
      if (layer == "lcpr") {
        if (kHeaderOnlyPublic.count(m[2])) continue;
        layer = "runtime";
      }
      if (layer != self) out.insert(layer);
    }
  }
  return out;
}

/// The lcpr_<layer> names in `text` after the first occurrence of `anchor`, up to the closing
/// parenthesis of that call.
Layers linkedLayers(const std::string& text, const std::string& anchor) {
  const std::size_t at = text.find(anchor);
  if (at == std::string::npos) {
    ADD_FAILURE() << "no '" << anchor << "' in the CMake files";
    return {};
  }
  const std::size_t end = text.find(')', at);
  const std::string call = text.substr(at + anchor.size(), end - at - anchor.size());
  static const std::regex lib("\\blcpr_([a-z]+)\\b");
  Layers out;
  for (auto it = std::sregex_iterator(call.begin(), call.end(), lib); it != std::sregex_iterator(); ++it)
    out.insert((*it)[1]);
  return out;
}

TEST(LayerDependencies, EveryLibraryLinksExactlyTheLayersItIncludes) {
  const fs::path src = sourceDir() / "src";
  const std::string layers_cmake = readText(src / "CMakeLists.txt");
  std::size_t checked = 0;
  for (const auto& e : fs::directory_iterator(src)) {
    if (!e.is_directory()) continue;
    const std::string layer = e.path().filename().string();
    const Layers linked = layer == "cli" ? linkedLayers(readText(src / "cli/CMakeLists.txt"),
                                                        "target_link_libraries(lcpr_cli PUBLIC")
                                         : linkedLayers(layers_cmake, "lcpr_add_layer(NAME " + layer + " ");
    const Layers included = includedLayers(e.path(), layer);
    EXPECT_EQ(joined(linked), joined(included)) << "src/" << layer << ": linked (left) vs included (right)";
    ++checked;
  }
  EXPECT_GE(checked, 11u) << "layers found under src/";
  const Layers python = linkedLayers(readText(sourceDir() / "python/CMakeLists.txt"),
                                     "target_link_libraries(lcpr_python PRIVATE");
  EXPECT_EQ(joined(python), joined(includedLayers(sourceDir() / "python", "python"))) << "python/";
}

}  // namespace
}  // namespace lcpr::test
