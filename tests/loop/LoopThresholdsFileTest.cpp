// The frozen loop thresholds file: written and read back equal, and every field of hostile files
// (wrong types, numbers out of range, huge numbers where counts belong) a one-line lcpr::Error.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "loop/LoopThresholds.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

LoopThresholds someThresholds() {
  LoopThresholds t;
  t.threshold = 0.42;
  t.verify = true;
  t.weights_digest = "fnv1a64:0123456789abcdef";
  t.variant = "lcpr";
  t.chosen_on = "scene-0005, scene-0006";
  t.precision = 1.0;
  t.recall = 0.5;
  t.true_loops = 12;
  t.false_loops = 0;
  return t;
}

TEST(LoopThresholdsFile, ReadsBackWhatItWrote) {
  test::TempDir dir;
  const auto path = dir / "thresholds.json";
  const LoopThresholds t = someThresholds();
  t.write(path);
  const LoopThresholds back = LoopThresholds::read(path);
  EXPECT_DOUBLE_EQ(back.threshold, t.threshold);
  EXPECT_EQ(back.verify, t.verify);
  EXPECT_EQ(back.weights_digest, t.weights_digest);
  EXPECT_EQ(back.chosen_on, t.chosen_on);
  EXPECT_DOUBLE_EQ(back.recall, t.recall);
  EXPECT_EQ(back.true_loops, t.true_loops);
  EXPECT_EQ(back.false_loops, t.false_loops);
  EXPECT_DOUBLE_EQ(back.registration.max_correspondence_m, t.registration.max_correspondence_m);
}

TEST(LoopThresholdsFile, HostileFieldsAreOneLineErrors) {
  test::TempDir dir;
  const auto good = dir / "good.json";
  someThresholds().write(good);
  const nlohmann::json base = nlohmann::json::parse(test::readText(good));
  struct Case {
    std::string pointer;
    nlohmann::json value;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"/format", 32, "not a loop-thresholds file"},
      {"/version", "1", "version other than 1"},
      {"/threshold", "0.4", "field 'threshold' must be a number"},
      {"/threshold", -1.0, "outside"},
      {"/verify", 1, "verify"},
      {"/registration/max_iterations", 1e98, "registration: field 'max_iterations' must be an integer"},
      {"/registration/max_iterations", 5000, "field 'max_iterations' is 5000, outside [1, 1000]"},
      {"/registration", 3, "field 'registration' must be an object"},
      {"/chosen/on", 5, "on"},
      {"/chosen/true_loops", 8.9e97, "'true_loops'"},
      {"/chosen/false_loops", -3, "'false_loops'"},
      {"/chosen/recall", "half", "chosen: field 'recall' must be a number"},
  };
  for (const Case& c : cases) {
    nlohmann::json doc = base;
    doc[nlohmann::json::json_pointer(c.pointer)] = c.value;
    const auto path = dir / "hostile.json";
    test::writeText(path, doc.dump());
    test::expectError([&] { LoopThresholds::read(path); }, {path.string(), c.expect});
  }
}

}  // namespace
}  // namespace lcpr
