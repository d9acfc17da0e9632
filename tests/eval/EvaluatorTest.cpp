// The evaluation protocol on a tiny synthetic dataset: each experiment's query block equals the
// descriptors of the queries degraded directly (the shared-frame interleaving is only a speed-up),
// identity and not-applicable experiments, day / night, metrics from the search.
#include <gtest/gtest.h>

#include "core/Error.hpp"
#include "eval/EvalTestData.hpp"
#include "eval/Evaluator.hpp"
#include "eval/SharedFrameCache.hpp"
#include "support/ErrorMatchers.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

EvalSettings smallSettings(const std::string& experiments) {
  EvalSettings s;
  s.pipeline.frames.loader.cameras.height = 64;
  s.pipeline.frames.loader.cameras.width = 192;
  s.pipeline.frames.range.height = 8;
  s.pipeline.frames.range.width = 288;
  s.pipeline.batch_size = 3;
  s.pipeline.loader_threads = 2;
  s.experiments = ExperimentSelection::parse(experiments);
  s.experiments.brightness_factors = {1.0, 0.5};
  s.experiments.yaw_degrees = {180};
  return s;
}

LcprNet randomNet(Variant v, std::uint64_t seed) {
  torch::manual_seed(seed);
  ModelConfig c;
  c.variant = v;
  return LcprNet(c);
}

/// Max |a - b| over the rows of block `e` of a model's matrix against a tensor of queries.
double blockDiff(const ModelResult& r, std::size_t row0, const torch::Tensor& expected) {
  const torch::Tensor got = torch::from_blob(const_cast<float*>(r.descriptors.data()) + row0 * 256,
                                             {expected.size(0), 256}, torch::kFloat32);
  return (got - expected).abs().max().item<double>();
}

TEST(Evaluator, EachExperimentEqualsDescribingTheDegradedQueriesDirectly) {
  test::TempDir dir;
  const auto data = test::SynthEvalData::make(dir.path());
  const EvalSamples samples = EvalSamples::load(data.dataroot, data.splits, SplitRole::Test);
  ASSERT_GT(samples.database.size(), 0u);
  ASSERT_GT(samples.queries.size(), 2u);
  EXPECT_GT(samples.nightQueries(), 0u);
  EXPECT_LT(samples.nightQueries(), samples.queries.size());

  const EvalSettings settings = smallSettings("camera-blackout,brightness,yaw,day-night");
  std::vector<EvalModel> models{{"LCPR", "", randomNet(Variant::Lcpr, 5), {}},
                                {"LCPR-L", "", randomNet(Variant::LcprL, 6), {}}};
  const EvalResults r = Evaluator(settings).run(samples, models);
  ASSERT_EQ(r.models.size(), 2u);
  const std::size_t nd = samples.database.size(), nq = samples.queries.size();
  const std::vector<Experiment>& ex = r.experiments;
  ASSERT_EQ(ex.size(), 1u + 6u + 2u + 1u);

  // Direct computation, one experiment at a time, with a plain pipeline.
  DescriptorPipeline direct(models[0].net, settings.pipeline);
  std::vector<const SampleRecord*> q;
  for (const SampleRecord& s : samples.queries) q.push_back(&s);
  const ModelResult& full = r.models[0];
  EXPECT_EQ(full.rows, nd + ex.size() * nq);
  EXPECT_EQ(full.frames_described, nd + nq * (ex.size() - 1));  // brightness 1 reuses the baseline
  for (std::size_t e = 0; e < ex.size(); ++e) {
    const DescriptorSet d = direct.describe(q, ex[e].transforms());
    EXPECT_LT(blockDiff(full, full.experiments[e].descriptor_row, d.descriptors), 1e-5) << ex[e].id;
    EXPECT_TRUE(full.experiments[e].applicable);
  }
  EXPECT_TRUE(full.experiments[7].reused_baseline);  // brightness-1
  // The metrics are those of a search with the block's descriptors.
  const Evaluator ev(settings);
  const float* db = full.descriptors.data();
  const PlaceMetrics m =
      ev.score(db, full.database_valid, samples.database_xy, db + full.experiments[1].descriptor_row * 256,
               full.query_valid, samples.query_xy, 256);
  EXPECT_EQ(m.recall.correct, full.experiments[1].metrics.recall.correct);
  EXPECT_EQ(m.max_f1_sweep, full.experiments[1].metrics.max_f1_sweep);

  // LCPR-L does not read the cameras: blackouts and brightness are not applicable, the yaw is.
  const ModelResult& lidar = r.models[1];
  for (std::size_t e = 1; e < ex.size(); ++e) {
    EXPECT_EQ(lidar.experiments[e].applicable, ex[e].kind == ExperimentKind::Yaw) << ex[e].id;
  }
  EXPECT_EQ(lidar.frames_described, nd + 2 * nq);

  // Day and night partition the queries.
  ASSERT_EQ(full.subsets.size(), 2u);
  EXPECT_EQ(full.subsets[0].queries + full.subsets[1].queries, nq);
  EXPECT_EQ(full.subsets[1].queries, samples.nightQueries());
}

TEST(Evaluator, UnreadableQueryFramesAreListedOnceAndLeftOut) {
  test::TempDir dir;
  const auto data = test::SynthEvalData::make(dir.path());
  EvalSamples samples = EvalSamples::load(data.dataroot, data.splits, SplitRole::Test);
  samples.queries[1].lidar.path = (dir.path() / "missing.pcd.bin").string();
  const EvalSettings settings = smallSettings("yaw");
  std::vector<EvalModel> models{{"LCPR", "", randomNet(Variant::Lcpr, 5), {}}};
  const EvalResults r = Evaluator(settings).run(samples, models);
  const ModelResult& m = r.models[0];
  ASSERT_EQ(m.failures.size(), 1u);
  EXPECT_EQ(m.failures[0].set, "queries");
  EXPECT_EQ(m.failures[0].index, 1u);
  EXPECT_EQ(m.failures[0].token, samples.queries[1].token);
  EXPECT_NE(m.failures[0].message.find("missing.pcd.bin"), std::string::npos) << m.failures[0].message;
  EXPECT_EQ(m.query_valid[1], 0);
  EXPECT_EQ(m.experiments[0].metrics.recall.num_queries, samples.queries.size() - 1);

  EvalSettings strict = settings;
  strict.pipeline.strict = true;
  test::expectError([&] { Evaluator(strict).run(samples, models); }, {"missing.pcd.bin"});
}

TEST(SharedFrameCache, LoadsEachFrameOnceAndForgetsItAfterItsUses) {
  test::TempDir dir;
  const auto data = test::SynthEvalData::make(dir.path());
  const EvalSamples samples = EvalSamples::load(data.dataroot, data.splits, SplitRole::Test);
  FrameLoaderSettings ls;
  ls.cameras.height = 64;
  ls.cameras.width = 192;
  const FrameLoader loader(ls);
  std::vector<const SampleRecord*> ptrs{&samples.queries[0], &samples.queries[1]};
  SharedFrameCache cache(loader, ptrs, 3);
  const Frame a = cache.take(0);
  EXPECT_EQ(cache.held(), 1u);
  const Frame b = cache.take(0);
  EXPECT_EQ(a.cameras[2].data, b.cameras[2].data);
  EXPECT_EQ(a.lidar.data, b.lidar.data);
  cache.take(1);
  EXPECT_EQ(cache.held(), 2u);
  cache.take(0);
  EXPECT_EQ(cache.held(), 1u);  // frame 0 used three times: dropped
  EXPECT_EQ(a.token, samples.queries[0].token);

  SampleRecord broken = samples.queries[0];
  broken.cameras[0].path = (dir.path() / "gone.jpg").string();
  SharedFrameCache failing(loader, {&broken}, 2);
  test::expectError([&] { failing.take(0); }, {"gone.jpg"});
  test::expectError([&] { failing.take(0); }, {"gone.jpg"});
  EXPECT_EQ(failing.held(), 0u);
}

}  // namespace
}  // namespace lcpr
