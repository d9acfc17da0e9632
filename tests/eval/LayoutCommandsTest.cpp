// --layout measured through the CLI: the layouts timed once and cached in LCPR_CACHE_DIR, read back
// on the next run, the same descriptors as the CPU's own layout within float rounding, and one-line
// errors for a corrupt cache or an unknown layout.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "data/NpyArray.hpp"
#include "eval/EvalTestData.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

using test::shellQuote;

struct LayoutFixture : test::SynthModelFixture {
  std::filesystem::path cache_dir = dir / "cache";
  LayoutFixture() : SynthModelFixture(43) {}
  /// lcpr describe of the test role with `layout` into NAME.npy, LCPR_CACHE_DIR set.
  test::CommandResult describe(const std::string& layout, const std::string& name) const {
    return test::run("LCPR_CACHE_DIR=" + shellQuote(cache_dir.string()) + " " +
                     shellQuote(test::lcprBinary().string()) + " describe" + model() + split() +
                     " --role test --layout " + layout + " --out " +
                     shellQuote((dir / (name + ".npy")).string()));
  }
  std::vector<float> descriptors(const std::string& name) const {
    return readNpy(dir / (name + ".npy")).toFloat32();
  }
};

TEST(LayoutCommands, MeasuredOnceThenReadFromTheCacheWithTheSameDescriptors) {
  LayoutFixture f;
  auto r = f.describe("cpu", "cpu");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(std::filesystem::exists(f.cache_dir));  // the CPU's layout measures nothing

  r = f.describe("measured", "first");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::cout << r.output;
  EXPECT_NE(r.output.find("lcpr: inference layout measured on this CPU: "), std::string::npos) << r.output;
  const auto cache = f.cache_dir / "inference-layouts.json";
  EXPECT_NE(r.output.find("cached in " + cache.string()), std::string::npos) << r.output;
  ASSERT_TRUE(std::filesystem::is_regular_file(cache));

  r = f.describe("measured", "second");  // read from the cache: nothing measured, nothing said
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("measured on this CPU"), std::string::npos) << r.output;

  const std::vector<float> cpu = f.descriptors("cpu"), first = f.descriptors("first"),
                           second = f.descriptors("second");
  ASSERT_EQ(cpu.size(), first.size());
  ASSERT_FALSE(cpu.empty());
  EXPECT_EQ(first, second);  // the same layout both times: the same bits
  double diff = 0.0;
  for (std::size_t i = 0; i < cpu.size(); ++i) diff = std::max(diff, double(std::abs(cpu[i] - first[i])));
  std::cout << "max |measured - cpu layout| = " << diff << "\n";
  EXPECT_LT(diff, 1e-4);
}

TEST(LayoutCommands, CalibrateTimesEachPrecisionInTheLayoutMeasuredForIt) {
  LayoutFixture f;
  const auto calibrate = [&](const std::string& layout) {
    return test::run("LCPR_CACHE_DIR=" + shellQuote(f.cache_dir.string()) + " " +
                     shellQuote(test::lcprBinary().string()) + " calibrate" + f.model() + f.split() +
                     " --role all --frames 2 --held-out 2 --layout " + layout + " --out " +
                     shellQuote((f.dir / (layout + ".json")).string()));
  };
  auto r = calibrate("cpu");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(std::filesystem::exists(f.cache_dir));
  EXPECT_EQ(r.output.find("layouts measured"), std::string::npos) << r.output;

  r = calibrate("measured");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::cout << r.output;
  const auto timed = test::readJson(f.dir / "measured.json")["timing"]["ms_per_frame"];
  // One measurement a precision timed (fp32, int8, and bf16 where this CPU runs it), one frame a
  // forward as the calibration describes them, each reported and cached under its precision.
  const auto cache = test::readJson(f.cache_dir / "inference-layouts.json")["entries"];
  EXPECT_EQ(cache.size(), timed.size()) << cache.dump(1);
  for (const auto& [precision, ms] : timed.items()) {
    EXPECT_NE(r.output.find(" " + precision + " = "), std::string::npos) << precision << "\n" << r.output;
    bool cached = false;
    for (const auto& [key, entry] : cache.items())
      cached = cached || (key.find(" " + precision + " | ") != std::string::npos &&
                          key.find("| batch 1 |") != std::string::npos);
    EXPECT_TRUE(cached) << precision << "\n" << cache.dump(1);
  }
  EXPECT_NE(r.output.find("(layouts measured: fp32 = "), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), static_cast<long>(timed.size()) + 1)
      << r.output;  // a line a measurement, and the calibration's own
}

TEST(LayoutCommands, ACorruptCacheOrAnUnknownLayoutIsOneLine) {
  LayoutFixture f;
  std::filesystem::create_directories(f.cache_dir);
  const auto cache = f.cache_dir / "inference-layouts.json";
  test::writeText(cache, "{\"format\": \"lcpr-layout-cache\", \"version\": 7, \"entries\": {}}");
  for (const auto& [layout, expect] :
       {std::pair<std::string, std::string>{"measured", cache.string() + ": layout cache version 7"},
        std::pair<std::string, std::string>{"fast", "--layout"}}) {
    const auto r = f.describe(layout, "x");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(f.dir / "x.npy"));
}

}  // namespace
}  // namespace lcpr
