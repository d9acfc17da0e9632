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
