// Online use: PlaceRecognizer on the real keyframe (the reference's descriptor, then finding the
// place again), and loop-closure detection over a drive with revisits.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/Error.hpp"
#include "data/NuScenesDataset.hpp"
#include "eval/LoopClosureDetector.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/ParityFixtures.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

TEST(PlaceRecognizer, DescribesTheRealKeyframeAsTheReferenceAndFindsItAgain) {
  const auto expected = test::loadParitySample();
  LcprNet net{ModelConfig{}};
  test::makeParityWeights(*net, expected.weight_seed);
  PlaceRecognizer recognizer(net, DescriptorPipelineSettings{}, PlaceDatabase(256));
  NuScenesOptions opts;
  opts.dataroot = test::sharedDir() / "data/nuscenes-keyframe";
  const SampleRecord rec = NuScenesDataset::load(opts).samples.at(0);
  const Frame frame = recognizer.pipeline().preparer().loader().load(rec);

  RecognizedPlace first = recognizer.recognize(frame, 5);
  EXPECT_TRUE(first.places.empty());  // an empty database
  ASSERT_EQ(first.descriptor.size(), 256u);
  const torch::Tensor got = torch::from_blob(first.descriptor.data(), {1, 256}, torch::kFloat32);
  EXPECT_LT((got - expected.descriptor).abs().max().item<double>(), 1e-4);

  // Two other places, then the keyframe itself.
  std::vector<float> far1(256, 0.0f), far2(256, 0.0f);
  far1[0] = 1.0f;
  far2[1] = 1.0f;
  recognizer.insert(far1, {"elsewhere-1", {100.0, 0.0}, 1});
  recognizer.insert(far2, {"elsewhere-2", {200.0, 0.0}, 2});
  recognizer.insert(first.descriptor, {rec.token, {rec.x, rec.y}, rec.timestamp});
  const RecognizedPlace again = recognizer.recognize(frame, 2);
  ASSERT_EQ(again.places.size(), 2u);
  EXPECT_EQ(again.places[0].record.token, rec.token);
  EXPECT_LT(again.places[0].distance, 1e-6);
  EXPECT_DOUBLE_EQ(again.places[0].record.xy.x, rec.x);
  EXPECT_GT(again.describe_ms, 0.0);
  test::expectError([&] { recognizer.query(std::vector<float>(10, 0.0f)); }, {"10 values"});
}

/// Descriptors that vary smoothly with the position (a place code) plus noise: revisits are near.
std::vector<float> placeCode(double x, double y, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<float> d(256);
  double norm = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double f = 0.02 + 0.004 * static_cast<double>(i % 32);
    const double v =
        (i < 128 ? std::cos(f * x + static_cast<double>(i)) : std::sin(f * y + static_cast<double>(i))) +
        noise(rng);
    d[i] = static_cast<float>(v);
    norm += v * v;
  }
  for (float& v : d) v = static_cast<float>(v / std::sqrt(norm));
  return d;
}

TEST(LoopClosureDetector, FindsRevisitsOutsideTheExcludedWindowAndCountsThem) {
  LcprNet net{ModelConfig{}};
  DescriptorPipelineSettings ps;
  ps.frames.loader.cameras.height = 64;
  ps.frames.loader.cameras.width = 192;
  ps.frames.range.height = 8;
  ps.frames.range.width = 288;
  PlaceRecognizer recognizer(net, ps, PlaceDatabase(256));
  LoopClosureSettings ls;
  ls.exclude_recent_s = 30.0;
  LoopClosureDetector detector(recognizer, ls);
  // Two laps of a 100 m square at 5 m/s, one frame a second; the second lap 2 m to the side.
  std::mt19937 rng(3);
  std::vector<PlaceXY> path;
  for (int lap = 0; lap < 2; ++lap) {
    for (int i = 0; i < 80; ++i) {
      const double s = 5.0 * i, side = lap * 2.0;
      PlaceXY p = s < 100   ? PlaceXY{s, side}
                  : s < 200 ? PlaceXY{100 - side, s - 100}
                  : s < 300 ? PlaceXY{300 - s, 100 - side}
                            : PlaceXY{side, 400 - s};
      path.push_back(p);
    }
  }
  for (std::size_t i = 0; i < path.size(); ++i) {
    const PlaceRecord rec{"f" + std::to_string(i), path[i], static_cast<std::int64_t>(i) * 1000000};
    const LoopCandidate& c = detector.step(placeCode(path[i].x, path[i].y, rng), rec);
    EXPECT_EQ(c.has_candidate, i >= 30) << i;  // frames 30 s old become searchable
  }
  const LoopClosureSummary s = detector.summary();
  EXPECT_TRUE(s.threshold_from_max_f1);
  std::size_t tp = 0, fp = 0, fn = 0, revisits = 0;
  for (const LoopCandidate& c : detector.candidates()) {
    if (!c.has_candidate) continue;
    EXPECT_GE(c.record.timestamp_us - c.match.record.timestamp_us, 30000000) << c.record.token;
    // Ground truth by brute force over the frames at least 30 s older.
    double nearest = 1e9;
    for (std::size_t j = 0; j < c.frame; ++j) {
      if (c.record.timestamp_us - static_cast<std::int64_t>(j) * 1000000 >= 30000000)
        nearest = std::min(nearest, std::hypot(path[j].x - c.record.xy.x, path[j].y - c.record.xy.y));
    }
    EXPECT_NEAR(c.nearest_place_m, nearest, 1e-9);
    EXPECT_EQ(c.revisit, nearest <= 9.0);
    EXPECT_EQ(c.true_match, c.match_distance_m <= 9.0);
    revisits += c.revisit;
    tp += c.accepted && c.true_match;
    fp += c.accepted && !c.true_match;
    fn += c.revisit && !(c.accepted && c.true_match);
  }
  EXPECT_EQ(s.tp, tp);
  EXPECT_EQ(s.fp, fp);
  EXPECT_EQ(s.fn, fn);
  EXPECT_EQ(s.frames_with_revisit, revisits);
  EXPECT_GT(revisits, 60u);  // the second lap (its corners come back within 30 s of nothing)
  EXPECT_GT(s.recall, 0.9);  // the place code finds them
  EXPECT_GT(s.precision, 0.9);
  EXPECT_NEAR(s.f1, 2 * s.precision * s.recall / (s.precision + s.recall), 1e-12);
  test::expectError([&] { detector.step(placeCode(0, 0, rng), {"late", {0, 0}, 5}); }, {"time order"});
}

}  // namespace
}  // namespace lcpr
