// lcpr calibrate and --precision int8|auto --calibration on a synthetic world: the calibration
// file, int8 descriptors within cosine 0.995 of float32 for every frame, auto's choice by the
// file's timings, and one-line errors for a missing, foreign or corrupt calibration.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "data/NpyArray.hpp"
#include "eval/EvalTestData.hpp"
#include "model/Precision.hpp"
#include "support/JsonFile.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

using nlohmann::json;
using test::shellQuote;

struct Int8Fixture : test::SynthModelFixture {
  std::filesystem::path calibration = dir / "calibration.json";
  Int8Fixture() : SynthModelFixture(41) {}
  /// describe --splits of the test role at `precision` (with the calibration) into NAME.npy.
  std::vector<float> describeTest(const std::string& precision, const std::string& name) const {
    const auto npy = dir / (name + ".npy");
    const auto r = test::runLcpr("describe" + model() + split() + " --role test --precision " + precision +
                                 " --calibration " + shellQuote(calibration.string()) + " --out " +
                                 shellQuote(npy.string()));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return readNpy(npy).toFloat32();
  }
};

TEST(Int8Commands, CalibrateThenDescribeInInt8WithinCosine0995OfFp32) {
  Int8Fixture f;
  auto r = test::runLcpr("calibrate" + f.model() + f.split() + " --role all --frames 6 --held-out 4 --out " +
                         shellQuote(f.calibration.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::cout << r.output;
  const json c = test::readJson(f.calibration);
  EXPECT_EQ(c["format"], "lcpr-int8-calibration");
  EXPECT_EQ(c["variant"], "lcpr");
  EXPECT_EQ(c["image_size"], test::kTestImageSize);
  EXPECT_EQ(c["frames"], 6);
  // The held-out frames calibrate nothing.
  std::set<std::string> calibrating;
  for (const auto& t : c["frame_tokens"]) calibrating.insert(t.get<std::string>());
  EXPECT_EQ(calibrating.size(), 6u);
  ASSERT_EQ(c["held_out_tokens"].size(), 4u);
  for (const auto& t : c["held_out_tokens"]) EXPECT_EQ(calibrating.count(t.get<std::string>()), 0u) << t;
  EXPECT_EQ(c["ranges"].size(), 14u * 4 + 6);  // per block input, conv1, conv2, output; 6 downsamples
  for (const auto& [name, range] : c["ranges"].items()) {
    ASSERT_EQ(range.size(), 2u) << name;
    EXPECT_LE(range[0].get<double>(), range[1].get<double>()) << name;
  }
  // The default is the span the values took; --ranges least-squares refines each within it
  // (the least expected squared error).
  EXPECT_EQ(c["range_method"], "min-max");
  EXPECT_NE(r.output.find("activation ranges (min-max) from 6 frames"), std::string::npos) << r.output;
  const auto refined_file = f.dir / "least-squares.json";
  r = test::runLcpr("calibrate" + f.model() + f.split() +
                    " --role all --frames 6 --held-out 4 --ranges least-squares --out " +
                    shellQuote(refined_file.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("activation ranges (least-squares) from 6 frames"), std::string::npos) << r.output;
  const json ls = test::readJson(refined_file);
  EXPECT_EQ(ls["range_method"], "least-squares");
  EXPECT_EQ(ls["frame_tokens"], c["frame_tokens"]);
  EXPECT_GE(ls["accuracy"]["min_cosine"].get<double>(), 0.995);
  int narrower = 0;
  for (const auto& [name, span] : c["ranges"].items()) {
    const double lo = std::min(span[0].get<double>(), 0.0), hi = std::max(span[1].get<double>(), 0.0);
    const json& refined = ls["ranges"][name];
    EXPECT_GE(refined[0].get<double>(), lo - 1e-9 * (hi - lo)) << name;
    EXPECT_LE(refined[1].get<double>(), hi + 1e-9 * (hi - lo)) << name;
    narrower += refined[1].get<double>() - refined[0].get<double>() < (hi - lo) * (1 - 1e-6) ? 1 : 0;
  }
  EXPECT_GT(narrower, 0);
  EXPECT_EQ(c["accuracy"]["frames"], 4);
  EXPECT_GE(c["accuracy"]["min_cosine"].get<double>(), 0.995);
  EXPECT_GT(c["timing"]["ms_per_frame"]["fp32"].get<double>(), 0.0);
  EXPECT_GT(c["timing"]["ms_per_frame"]["int8"].get<double>(), 0.0);
  EXPECT_EQ(c["timing"]["ms_per_frame"].contains("bf16"), cpuHasAvx512Bf16());

  // Every test frame: int8 within cosine 0.995 of float32, and not float32 itself.
  const std::vector<float> d32 = f.describeTest("fp32", "fp32"), d8 = f.describeTest("int8", "int8");
  ASSERT_EQ(d32.size(), d8.size());
  ASSERT_FALSE(d32.empty());
  double min_cosine = 1.0, max_diff = 0.0;
  for (std::size_t row = 0; row < d32.size() / 256; ++row) {
    double dot = 0.0;
    for (std::size_t k = 0; k < 256; ++k) {
      dot += double(d32[row * 256 + k]) * d8[row * 256 + k];
      max_diff = std::max(max_diff, double(std::abs(d32[row * 256 + k] - d8[row * 256 + k])));
    }
    min_cosine = std::min(min_cosine, dot);  // unit rows
  }
  std::cout << "int8 against fp32 on " << d32.size() / 256 << " test frames: min cosine " << min_cosine
            << ", max |diff| " << max_diff << "\n";
  EXPECT_GE(min_cosine, 0.995);
  EXPECT_GT(max_diff, 1e-6);

  // auto: the fastest of the modes that run here and meet their bar, by the file's timings
  // (measured on this CPU just now).
  const json ms = c["timing"]["ms_per_frame"];
  std::string fastest = "fp32";
  for (const auto& [name, v] : ms.items())
    if (v.get<double>() < ms[fastest].get<double>()) fastest = name;
  const auto one = f.dir / "one.json";
  const std::string first_test = test::readJson(f.dir / "fp32.tokens.json")[0];
  r = test::runLcpr("describe" + f.model() + " --dataroot " + shellQuote(f.data.dataroot.string()) +
                    " --sample " + first_test + " --precision auto --calibration " +
                    shellQuote(f.calibration.string()) + " --out " + shellQuote(one.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json settings = test::readJson(one)["model"];
  EXPECT_EQ(settings["precision"], fastest) << ms.dump();
  EXPECT_NE(settings["precision_choice"].get<std::string>().find("fastest on this CPU model"),
            std::string::npos);
  EXPECT_EQ(std::filesystem::path(settings["calibration"].get<std::string>()).filename(), "calibration.json");
}

TEST(Int8Commands, MissingForeignOrCorruptCalibrationsAreOneLineErrors) {
  Int8Fixture f;
  auto r = test::runLcpr("calibrate" + f.model() + f.split() + " --frames 2 --held-out 1 --out " +
                         shellQuote(f.calibration.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json good = test::readJson(f.calibration);
  const auto other = f.dir / "other.pth";
  test::writeRandomCheckpoint(other, Variant::Lcpr, 42);
  const auto lcpr_l = f.dir / "lcpr-l.pth";
  test::writeRandomCheckpoint(lcpr_l, Variant::LcprL, 41);
  const auto write = [&](const std::string& name, const std::string& text) {
    const auto p = f.dir / name;
    test::writeText(p, text);
    return p;
  };
  json min_above_max = good;
  min_above_max["ranges"]["layer2_i.0.conv1"] = {2.0, 1.0};
  json one_missing = good;
  one_missing["ranges"].erase("layer4_l.1.output");
  json unknown = good;
  unknown["ranges"]["layer7_i.0.conv1"] = {0.0, 1.0};
  json method = good;
  method["range_method"] = "percentile";
  json wrong_format = good;
  wrong_format["format"] = "something-else";
  json numeric_format = good;
  numeric_format["format"] = 32;
  json numeric_version = good;
  numeric_version["version"] = "1";
  json huge_frames = good;  // a float far outside int: converting it would be undefined
  huge_frames["frames"] = 8.88889e97;
  json many_frames = good;
  many_frames["frames"] = 100001;
  struct Case {
    std::string checkpoint, precision, calibration, expect;
  };
  const std::string ck = f.checkpoint.string();
  const std::vector<Case> cases = {
      {ck, "int8", "", "needs --calibration"},
      {other.string(), "int8", f.calibration.string(), "other weights"},
      {other.string(), "auto", f.calibration.string(), "other weights"},
      {lcpr_l.string(), "int8", f.calibration.string(), "calibrates an lcpr network"},
      {ck, "int8", (f.dir / "absent.json").string(), "absent.json"},
      {ck, "int8", write("text.json", "not json").string(), "not JSON"},
      {ck, "int8", write("deep.json", std::string(100, '[') + std::string(100, ']')).string(),
       "nested deeper"},
      {ck, "int8", write("minmax.json", min_above_max.dump()).string(), "layer2_i.0.conv1\" has min > max"},
      {ck, "int8", write("missing.json", one_missing.dump()).string(), "layer4_l.1.output"},
      {ck, "int8", write("unknown.json", unknown.dump()).string(), "layer7_i.0.conv1"},
      {ck, "int8", write("method.json", method.dump()).string(), "range_method \"percentile\""},
      {ck, "int8", write("format.json", wrong_format.dump()).string(), "not an int8 calibration"},
      {ck, "int8", write("format32.json", numeric_format.dump()).string(), "not an int8 calibration"},
      {ck, "int8", write("version.json", numeric_version.dump()).string(),
       "field 'version' must be an integer"},
      {ck, "int8", write("frames.json", huge_frames.dump()).string(), "field 'frames' must be an integer"},
      {ck, "int8", write("many.json", many_frames.dump()).string(),
       "field 'frames' is 100001, outside [0, 100000]"},
      {ck, "int8", write("big.json", std::string(2 << 20, ' ')).string(), "larger than any int8 calibration"},
  };
  for (const Case& c : cases) {
    const std::string args = "describe --checkpoint " + shellQuote(c.checkpoint) + " --image-size " +
                             test::kTestImageSize + " --range-size " + test::kTestRangeSize + f.split() +
                             " --quiet --precision " + c.precision +
                             (c.calibration.empty() ? "" : " --calibration " + shellQuote(c.calibration)) +
                             " --out " + shellQuote((f.dir / "d.npy").string());
    r = test::runLcpr(args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(f.dir / "d.npy"));
}

}  // namespace
}  // namespace lcpr
