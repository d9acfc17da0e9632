// lcpr synth on the command line: it writes a dataset and prints a summary; bad flags and
// unsafe output folders are one-line errors with exit code 1.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/TestEnv.hpp"

namespace lcpr::test {
namespace {

namespace fs = std::filesystem;

const std::string kSmall =
    " --logs 1 --scenes 1 --frames 2 --image-size 18x32 --city-size 400 --locations town-x";

TEST(SynthCli, WritesADatasetAndPrintsASummary) {
  TempDir dir;
  const auto r =
      runLcpr("synth --out " + shellQuote((dir / "ds").string()) + kSmall + " --seed 5 --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("synth: wrote"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2 samples, 14 files"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("town-x"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_regular_file(dir / "ds/v1.0-trainval/sample_data.json"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "ds/samples/LIDAR_TOP"), fs::directory_iterator{}), 2);
  // A second run into the same folder is refused, unless --overwrite.
  const auto again = runLcpr("synth --out " + shellQuote((dir / "ds").string()) + kSmall);
  EXPECT_EQ(again.exit_code, 1) << again.output;
  EXPECT_NE(again.output.find("lcpr: error:"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  const auto over =
      runLcpr("synth --out " + shellQuote((dir / "ds").string()) + kSmall + " --overwrite --quiet");
  EXPECT_EQ(over.exit_code, 0) << over.output;
}

TEST(SynthCli, RefusesToOverwriteADatasetItDidNotWrite) {
  TempDir dir;
  fs::create_directories(dir / "real/v1.0-trainval");
  writeText(dir / "real/v1.0-trainval/scene.json", "[]\n");
  const auto r = runLcpr("synth --out " + shellQuote((dir / "real").string()) + kSmall + " --overwrite");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("not written by lcpr synth"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "real/v1.0-trainval/scene.json")) << "left alone";
}

TEST(SynthCli, BadFlagsAreOneLineErrors) {
  TempDir dir;
  const std::string out = " --out " + shellQuote((dir / "x").string());
  for (const auto& [args, words] :
       std::vector<std::pair<std::string, std::string>>{{out + " --image-size 900", "--image-size"},
                                                        {out + " --image-size 8x8", "--image-size"},
                                                        {out + " --frames 0", "--frames"},
                                                        {out + " --locations a,a", "twice"},
                                                        {out + " --city-size 10", "--city-size"},
                                                        {" --logs 2", "--out"}}) {
    const auto r = runLcpr("synth" + args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.output.find(words), std::string::npos) << args << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "x/v1.0-trainval")) << "nothing written on bad flags";
}

}  // namespace
}  // namespace lcpr::test
