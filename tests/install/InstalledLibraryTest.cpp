// The installed library as a consumer sees it: `cmake --install` into a fresh prefix, the
// examples/ project configured with find_package(lcpr) against that prefix alone, built and run.
// Its descriptors (from files on the real keyframe; from memory on a synthetic world) and its
// saved place database's answers must equal what lcpr describe and lcpr query give, and its
// errors carry the CLI's message. The installed Python module imports from the prefix.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "data/NpyArray.hpp"
#include "eval/EvalTestData.hpp"
#include "lcpr/Version.hpp"
#include "retrieval/PlaceDatabase.hpp"
#include "support/TestEnv.hpp"

namespace lcpr::test {
namespace {

namespace fs = std::filesystem;

/// The one file named `name` under `root` (the library directory depends on the platform).
fs::path findUnder(const fs::path& root, const std::string& name) {
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.path().filename() == name) return e.path();
  return {};
}

const std::string kSizes = " --image-size 64x192 --range-size 8x288";

/// Installs the build tree into `prefix` and builds examples/ against it; returns the build folder.
fs::path installAndBuildExamples(const fs::path& prefix, const fs::path& build) {
  const CommandResult install =
      run("cmake --install" + shellArg(binaryDir()) + " --prefix" + shellArg(prefix) + " 2>&1");
  EXPECT_EQ(install.exit_code, 0) << install.output;
  // Only the installed prefix is searched: no package registry, no other prefix.
  const CommandResult configure =
      run("cmake -S" + shellArg(sourceDir() / "examples") + " -B" + shellArg(build) +
          " -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON -DCMAKE_PREFIX_PATH=" +
          shellQuote(prefix.string()) +
          " -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF 2>&1");
  EXPECT_EQ(configure.exit_code, 0) << configure.output;
  const CommandResult compile = run("cmake --build" + shellArg(build) + " 2>&1");
  EXPECT_EQ(compile.exit_code, 0) << compile.output;
  EXPECT_EQ(compile.output.find("warning"), std::string::npos) << compile.output;
  return build;
}

TEST(InstalledLibrary, ExamplesBuiltAgainstTheInstalledTreeAnswerAsTheCommandLine) {
  TempDir dir;
  const fs::path prefix = dir / "prefix";
  const fs::path ex = installAndBuildExamples(prefix, dir / "examples");

  // The installed tree: the public headers only (no internal ones), the library, its package.
  EXPECT_TRUE(fs::exists(prefix / "include/lcpr/lcpr.hpp"));
  EXPECT_TRUE(fs::exists(prefix / "include/lcpr/Version.hpp"));
  for (const auto& e : fs::directory_iterator(prefix / "include"))
    EXPECT_EQ(e.path().filename(), "lcpr") << "installed outside include/lcpr: " << e.path();
  for (const auto& e : fs::directory_iterator(prefix / "include/lcpr")) {
    EXPECT_EQ(e.path().extension(), ".hpp") << e.path();
    // Self-contained: the standard library and each other, nothing else (no torch, no internals).
    std::istringstream lines(readText(e.path()));
    std::string line;
    while (std::getline(lines, line)) {
      if (line.rfind("#include", 0) != 0) continue;
      const bool standard = line.find('<') != std::string::npos && line.find('/') == std::string::npos &&
                            line.find(".h") == std::string::npos;
      EXPECT_TRUE(standard || line.rfind("#include \"lcpr/", 0) == 0) << e.path() << ": " << line;
    }
  }
  EXPECT_FALSE(findUnder(prefix, "liblcpr.so").empty());
  EXPECT_FALSE(findUnder(prefix, "lcprConfig.cmake").empty());
  EXPECT_FALSE(findUnder(prefix, "lcprConfigVersion.cmake").empty());
  EXPECT_TRUE(fs::exists(prefix / "bin/lcpr"));
  // The consumer compiled against the installed headers, never the source tree's.
  const std::string commands = readText(ex / "compile_commands.json");
  EXPECT_NE(commands.find((prefix / "include").string()), std::string::npos) << commands;
  EXPECT_EQ(commands.find((sourceDir() / "src").string()), std::string::npos) << commands;
  EXPECT_EQ(commands.find((sourceDir() / "include").string()), std::string::npos) << commands;

  // describe_frame (from files) on the real keyframe = lcpr describe.
  const RealKeyframeFiles frame = RealKeyframeFiles::find();
  const fs::path& lidar = frame.lidar;
  const fs::path ck = dir / "lcpr.pth";
  writeRandomCheckpoint(ck, Variant::Lcpr, 41);
  const std::string cameras = frame.cameraArgs(), camera_args = frame.cameraOptions();
  const CommandResult cli =
      runLcpr("describe --checkpoint" + shellArg(ck) + " --lidar" + shellArg(lidar) + camera_args + kSizes +
              " --threads 1 --out" + shellArg(dir / "describe.json"));
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  const CommandResult mine =
      run((ex / "describe_frame").string() + shellArg(ck) + shellArg(lidar) + cameras + kSizes + " 2>&1");
  ASSERT_EQ(mine.exit_code, 0) << mine.output;
  const nlohmann::json got = nlohmann::json::parse(mine.output);
  const nlohmann::json want = nlohmann::json::parse(readText(dir / "describe.json"));
  EXPECT_EQ(got["variant"], "lcpr");
  EXPECT_EQ(got["library"], LCPR_VERSION_STRING);
  ASSERT_EQ(got["descriptor"].size(), 256u);
  for (std::size_t i = 0; i < 256; ++i)
    ASSERT_EQ(got["descriptor"][i].get<float>(), want["descriptor"][i].get<float>()) << "value " << i;

  // Its errors are lcpr's: a missing checkpoint, a missing camera file.
  const CommandResult missing = run((ex / "describe_frame").string() + shellArg(dir / "none.pth") +
                                    shellArg(lidar) + cameras + kSizes + " 2>&1");
  const CommandResult cli_missing =
      runLcpr("describe --checkpoint" + shellArg(dir / "none.pth") + " --lidar" + shellArg(lidar) +
              camera_args + kSizes + " --out" + shellArg(dir / "x.json"));
  EXPECT_EQ(missing.exit_code, 1);
  ASSERT_EQ(cli_missing.output.rfind("lcpr: error: ", 0), 0u) << cli_missing.output;
  EXPECT_EQ(missing.output, "describe_frame: error: " + cli_missing.output.substr(13)) << missing.output;

  // place_search (from memory) on a synthetic world's database frames = lcpr describe --splits
  // one frame a batch (as the library describes; a batch of several rounds differently), and its
  // saved database answers as lcpr query does.
  const SynthEvalData world = SynthEvalData::make(dir.path());
  std::vector<std::string> tokens;
  for (const SampleRecord& r : world.samplesOf(SplitRole::Database)) tokens.push_back(r.token);
  ASSERT_GE(tokens.size(), 3u);
  writeText(dir / "frames.txt", world.frameList(SplitRole::Database));
  const CommandResult search =
      run((ex / "place_search").string() + shellArg(ck) + shellArg(dir / "frames.txt") +
          shellArg(dir / "places.lcprdb") + kSizes + " 2>&1");
  ASSERT_EQ(search.exit_code, 0) << search.output;
  const CommandResult cli_d =
      runLcpr("describe --checkpoint" + shellArg(ck) + " --dataroot" + shellArg(world.dataroot) +
              " --splits" + shellArg(world.splits) + " --role database" + kSizes +
              " --batch-size 1 --threads 1 --quiet --out" + shellArg(dir / "database.npy"));
  ASSERT_EQ(cli_d.exit_code, 0) << cli_d.output;
  const std::vector<float> cli_rows = readNpy(dir / "database.npy").toFloat32();
  const PlaceDatabase saved = PlaceDatabase::load(dir / "places.lcprdb");
  ASSERT_EQ(saved.size(), tokens.size());
  ASSERT_EQ(cli_rows.size(), tokens.size() * 256);
  for (std::size_t i = 0; i < cli_rows.size(); ++i)
    ASSERT_EQ(saved.descriptors()[i], cli_rows[i]) << "row " << i / 256 << " value " << i % 256;
  for (std::size_t i = 0; i < tokens.size(); ++i) EXPECT_EQ(saved.record(i).token, tokens[i]);

  const CommandResult cli_q =
      runLcpr("query --db" + shellArg(dir / "places.lcprdb") + " --descriptors" +
              shellArg(dir / "database.npy") + " -k 3 --out" + shellArg(dir / "query.json"));
  ASSERT_EQ(cli_q.exit_code, 0) << cli_q.output;
  const nlohmann::json answers = nlohmann::json::parse(search.output);
  const nlohmann::json cli_answers = nlohmann::json::parse(readText(dir / "query.json"));
  ASSERT_EQ(answers["queries"].size(), tokens.size());
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const nlohmann::json& a = answers["queries"][i]["matches"];
    const nlohmann::json& b = cli_answers["queries"][i]["matches"];
    ASSERT_EQ(a.size(), b.size()) << "query " << i;
    EXPECT_EQ(a[0]["token"], tokens[i]) << "a frame's nearest place is itself";
    for (std::size_t j = 0; j < a.size(); ++j) {
      EXPECT_EQ(a[j]["token"], b[j]["token"]) << "query " << i << " match " << j;
      EXPECT_EQ(a[j]["distance"].get<float>(), b[j]["distance"].get<float>())
          << "query " << i << " match " << j;
    }
  }

  // The installed Python module imports from the prefix and describes as the library does.
  const fs::path module = findUnder(prefix, "dist-packages");
  ASSERT_FALSE(module.empty());
  std::vector<std::string> py_args = {module.string(), ck.string()};
  for (const std::string& f : frame.paths()) py_args.push_back(f);
  const CommandResult py = runPython(
      "import sys\nsys.path.insert(0, sys.argv[1])\nimport lcpr\nprint(lcpr.__file__)\n"
      "m = lcpr.Model(sys.argv[2], (64, 192), (8, 288))\n"
      "d = m.describe_files(sys.argv[3], sys.argv[4:10])\nprint(' '.join('%.9g' % v for v in d))\n",
      py_args);
  ASSERT_EQ(py.exit_code, 0) << py.output;
  EXPECT_EQ(py.output.rfind(module.string(), 0), 0u) << "imported from elsewhere: " << py.output;
  std::string values;
  for (std::size_t i = 0; i < 256; ++i) {
    char v[32];
    std::snprintf(v, sizeof v, "%.9g", static_cast<double>(want["descriptor"][i].get<float>()));
    values += (i ? " " : "") + std::string(v);
  }
  EXPECT_NE(py.output.find(values), std::string::npos) << py.output;

  // loop_closer (frames one by one into lcpr::LoopCloser) on a drive there and back = lcpr loops
  // --verify at the same threshold: the same loop closures and relative poses.
  const SynthEvalData drive_world = SynthEvalData::make(dir / "loops", 8);
  const std::vector<SampleRecord> drive = drive_world.driveThereAndBack();
  writeText(dir / "drive.txt", SynthEvalData::timedFrameList(drive));
  const std::string mount_text = " --mount " + SynthEvalData::mountText(drive.front(), ',');
  const CommandResult closer = run((ex / "loop_closer").string() + shellArg(ck) +
                                   shellArg(dir / "drive.txt") + " 10" + mount_text + kSizes + " 2>&1");
  ASSERT_EQ(closer.exit_code, 0) << closer.output;
  const CommandResult cli_loops = runLcpr(
      "loops --checkpoint" + shellArg(ck) + kSizes + " --threads 1 --quiet --batch-size 1 --dataroot" +
      shellArg(drive_world.dataroot) + " --scene scene-0001,scene-0002 --exclude-recent 10 --threshold 10 " +
      "--verify --edges" + shellArg(dir / "edges.json"));
  ASSERT_EQ(cli_loops.exit_code, 0) << cli_loops.output;
  const nlohmann::json closures = nlohmann::json::parse(closer.output)["closures"];
  const nlohmann::json edges = nlohmann::json::parse(readText(dir / "edges.json"))["edges"];
  std::printf("loop_closer: %zu closures, lcpr loops: %zu\n", closures.size(), edges.size());
  ASSERT_GT(edges.size(), 0u);
  ASSERT_EQ(closures.size(), edges.size()) << closer.output;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const nlohmann::json& c = closures[k];
    const nlohmann::json& e = edges[k];
    EXPECT_EQ(c["id"], e["from_token"]);
    EXPECT_EQ(c["matched_id"], e["to_token"]);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(c["translation"][i].get<double>(), e["translation"][i].get<double>(), 1e-3);
  }
}

}  // namespace
}  // namespace lcpr::test
