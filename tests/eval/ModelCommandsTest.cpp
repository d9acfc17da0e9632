// The commands that run the network besides eval: lcpr describe (the real keyframe with parity
// weights equals the reference; a splits role to .npy), lcpr index / query with --checkpoint,
// lcpr loops over a synthetic drive with revisits, lcpr bench runtime.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "checkpoint/ReferenceCheckpoint.hpp"
#include "checkpoint/StateDict.hpp"
#include "data/NpyArray.hpp"
#include "eval/EvalTestData.hpp"
#include "retrieval/PlaceDatabase.hpp"
#include "support/JsonFile.hpp"
#include "support/ParityFixtures.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

using nlohmann::json;
using test::shellQuote;

double maxDiff(const json& descriptor, const torch::Tensor& expected) {
  double d = 0.0;
  for (int i = 0; i < 256; ++i)
    d = std::max(d, std::abs(descriptor[i].get<double>() - expected[0][i].item<double>()));
  return d;
}

TEST(DescribeCli, RealKeyframeWithParityWeightsEqualsTheReference) {
  const auto expected = test::loadParitySample();
  test::TempDir dir;
  {
    LcprNet net{ModelConfig{}};
    test::makeParityWeights(*net, expected.weight_seed);
    ReferenceCheckpoint ck;
    ck.net = StateDict::of(*net);
    ck.write(dir / "parity.pth");
  }
  const auto root = test::sharedDir() / "data/nuscenes-keyframe";
  const auto r =
      test::runLcpr("describe --checkpoint " + shellQuote((dir / "parity.pth").string()) + " --dataroot " +
                    shellQuote(root.string()) + " --sample ca9a282c9e77460f8360f564131a8af5 --out " +
                    shellQuote((dir / "d.json").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json d = test::readJson(dir / "d.json");
  ASSERT_EQ(d["descriptor"].size(), 256u);
  EXPECT_EQ(d["model"]["variant"], "lcpr");
  const double diff = maxDiff(d["descriptor"], expected.descriptor);
  std::cout << "lcpr describe, real keyframe: max |diff| to real_sample.json = " << diff << "\n";
  EXPECT_LT(diff, 1e-4);

  // The same frame from its seven files.
  const json sample = json::parse(test::readText(test::sharedDir() / "parity/real_sample.json"));
  const auto files = test::sharedDir() / "data/mmdetection3d/demo/data/nuscenes";
  std::string args = "describe --checkpoint " + shellQuote((dir / "parity.pth").string()) + " --out " +
                     shellQuote((dir / "f.json").string());
  for (const auto& entry : std::filesystem::directory_iterator(files)) {
    const std::string name = entry.path().filename().string();
    if (name.find("__LIDAR_TOP__") != std::string::npos)
      args += " --lidar " + shellQuote(entry.path().string());
    for (std::string_view cam : kCameraChannels) {
      if (name.find("__" + std::string(cam) + "__") != std::string::npos)
        args += " --camera " + std::string(cam) + "=" + shellQuote(entry.path().string());
    }
  }
  const auto rf = test::runLcpr(args);
  ASSERT_EQ(rf.exit_code, 0) << rf.output;
  EXPECT_LT(maxDiff(test::readJson(dir / "f.json")["descriptor"], expected.descriptor), 1e-4);

  const auto bad = test::runLcpr("describe --checkpoint " + shellQuote((dir / "parity.pth").string()) +
                                 " --lidar x.pcd.bin --camera CAM_FRONT=a.jpg --out " +
                                 shellQuote((dir / "x.json").string()));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("CAM_FRONT_RIGHT=FILE is missing"), std::string::npos) << bad.output;
  const auto unknown = test::runLcpr(
      "describe --checkpoint " + shellQuote((dir / "parity.pth").string()) + " --dataroot " +
      shellQuote(root.string()) + " --sample no-such-token --out " + shellQuote((dir / "x.json").string()));
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.output.find("no sample with token no-such-token"), std::string::npos) << unknown.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.json"));
}

TEST(ModelCommands, BadInputsAreOneLineErrors) {
  test::TempDir dir;
  const std::string ck = shellQuote((dir / "missing.pth").string());
  const std::string root = shellQuote((test::sharedDir() / "data/nuscenes-keyframe").string());
  const std::string out = " --out " + shellQuote((dir / "o.json").string());
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"describe --checkpoint " + ck + " --dataroot " + root + " --sample ca9a282c9e77460f8360f564131a8af5" +
           out,
       "missing.pth"},
      {"describe --checkpoint " + ck + " --sample ca9a282c9e77460f8360f564131a8af5" + out,
       "--sample needs --dataroot"},
      {"describe --checkpoint " + ck + out, "give --dataroot and --sample"},
      {"describe --checkpoint " + ck + " --lidar a.bin --camera CAM_SIDE=b.jpg" + out, "CAM_SIDE=b.jpg"},
      {"describe --checkpoint " + ck + " --dataroot " + root + " --splits s.json --sample x" + out,
       "--splits"},
      {"index --checkpoint " + ck + out, "--checkpoint needs --dataroot and --splits"},
      {"index --out " + shellQuote((dir / "db").string()), "give --descriptors"},
      {"query --db " + shellQuote((dir / "none.lcprdb").string()) + " --checkpoint " + ck, "none.lcprdb"},
      {"loops --checkpoint " + ck + " --dataroot " + root, "give --scene"},
      {"bench runtime --checkpoint " + ck, "missing.pth"},
  };
  for (const Case& c : cases) {
    const auto r = test::runLcpr(c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
}

/// The world and checkpoint of these tests.
struct SynthFixture : test::SynthModelFixture {
  SynthFixture() : SynthModelFixture(31) {}
};

TEST(ModelCommands, DescribeIndexAndQueryASplitWithTheModel) {
  SynthFixture f;
  // describe --splits: N x 256 float32 and the files lcpr index reads.
  const auto npy = f.dir / "db.npy";
  auto r = test::runLcpr("describe" + f.model() + f.split() + " --role database --out " +
                         shellQuote(npy.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const NpyArray a = readNpy(npy);
  ASSERT_EQ(a.shape.size(), 2u);
  EXPECT_EQ(a.shape[1], 256u);
  const json tokens = test::readJson(f.dir / "db.tokens.json");
  EXPECT_EQ(tokens.size(), a.shape[0]);
  EXPECT_EQ(readNpy(f.dir / "db.positions.npy").shape, (std::vector<std::uint64_t>{a.shape[0], 2}));
  r = test::runLcpr("index --descriptors " + shellQuote(npy.string()) + " --tokens " +
                    shellQuote((f.dir / "db.tokens.json").string()) + " --positions " +
                    shellQuote((f.dir / "db.positions.npy").string()) + " --out " +
                    shellQuote((f.dir / "files.db").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // index --checkpoint: the same descriptors, and the model recorded in the database.
  r = test::runLcpr("index" + f.model() + f.split() + " --out " + shellQuote((f.dir / "model.db").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const PlaceDatabase db = PlaceDatabase::load(f.dir / "model.db");
  ASSERT_EQ(db.size(), a.shape[0]);
  const std::vector<float> values = a.toFloat32();
  double diff = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i)
    diff = std::max(diff, double(std::abs(values[i] - db.descriptors()[i])));
  EXPECT_LT(diff, 1e-6);
  EXPECT_EQ(db.modelSettings()["variant"], "lcpr");
  EXPECT_EQ(db.modelSettings()["image_size"], test::kTestImageSize);
  EXPECT_EQ(db.record(0).token, tokens[0]);

  // query --checkpoint: the test role; its Recall@N equals lcpr eval's baseline.
  r = test::runLcpr("query --db " + shellQuote((f.dir / "model.db").string()) + f.model() + f.split() +
                    " --out " + shellQuote((f.dir / "q.json").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json q = test::readJson(f.dir / "q.json");
  r = test::runLcpr("eval" + f.model() + f.split() + " --experiments none --out " +
                    shellQuote((f.dir / "eval").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json e = test::readJson(f.dir / "eval/results.json")["models"][0]["experiments"][0]["metrics"];
  for (const char* n : {"1", "5", "10", "20"}) {
    EXPECT_NEAR(q["metrics"]["recall_at_n_percent"][n].get<double>(),
                e["recall_at_n_percent"][n].get<double>(), 1e-9)
        << n;
  }
  EXPECT_EQ(q["queries"].size(), e["queries"]);

  // A database of another image size is refused for these queries.
  r = test::runLcpr("query --db " + shellQuote((f.dir / "model.db").string()) + " --checkpoint " +
                    shellQuote(f.checkpoint.string()) + " --image-size 32x64 --range-size 8x96 --quiet" +
                    f.split());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("image_size"), std::string::npos) << r.output;
}

TEST(ModelCommands, LoopsOverASyntheticDriveWithRevisits) {
  SynthFixture f;
  // Log 1 drives a stretch there and back (scenes 1, 2); log 2's second scene drives it again.
  const auto out = f.dir / "loops.json";
  const auto r =
      test::runLcpr("loops" + f.model() + " --dataroot " + shellQuote(f.data.dataroot.string()) +
                    " --scene scene-0001,scene-0002 --scene scene-0004 --exclude-recent 10 --all --out " +
                    shellQuote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("precision"), std::string::npos);
  const json res = test::readJson(out);
  const json& frames = res["frames"];
  EXPECT_EQ(frames.size(), 9u);
  std::size_t revisits = 0, tp = 0, fp = 0, fn = 0;
  std::int64_t last = 0;
  for (const json& fr : frames) {
    EXPECT_GE(fr["timestamp_us"].get<std::int64_t>(), last);
    last = fr["timestamp_us"];
    revisits += fr["revisit_possible"].get<bool>();
    if (!fr.contains("candidate")) continue;
    const json& c = fr["candidate"];
    EXPECT_GE(c["seconds_earlier"].get<double>(), 10.0);
    EXPECT_EQ(c["true"].get<bool>(), c["metres_apart"].get<double>() <= 9.0);
    const bool accepted = c["accepted"], truth = c["true"];
    tp += accepted && truth;
    fp += accepted && !truth;
    fn += fr["revisit_possible"].get<bool>() && !(accepted && truth);
  }
  const json& s = res["summary"];
  EXPECT_GT(revisits, 0u);
  EXPECT_EQ(s["frames_with_revisit"], revisits);
  EXPECT_EQ(s["tp"], tp);
  EXPECT_EQ(s["fp"], fp);
  EXPECT_EQ(s["fn"], fn);
  if (tp + fp > 0) {
    EXPECT_NEAR(s["precision"].get<double>(), double(tp) / double(tp + fp), 1e-12);
  }
  EXPECT_NEAR(s["recall"].get<double>(), tp + fn ? double(tp) / double(tp + fn) : 0.0, 1e-12);

  const auto bad = test::runLcpr("loops" + f.model() + " --dataroot " + shellQuote(f.data.dataroot.string()) +
                                 " --scene scene-9999");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("scene-9999"), std::string::npos) << bad.output;
}

TEST(ModelCommands, BenchRuntimeFollowsTheProtocol) {
  test::TempDir dir;
  // No dataroot: one synthetic frame is generated (1600 x 900 cameras), then cycled through.
  const auto r = test::runLcpr(
      "bench runtime --frames 1 --warmup 2 --queries 3 --database-size 500 --image-size 64x192 "
      "--range-size 8x288 --threads 1 --quiet --out " +
      shellQuote((dir / "rt.json").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("descriptor"), std::string::npos) << r.output;
  const json res = test::readJson(dir / "rt.json");
  EXPECT_EQ(res["warmup"], 2);
  EXPECT_EQ(res["timed"], 3);
  EXPECT_EQ(res["database_size"], 500);
  EXPECT_GT(res["descriptor_ms_mean"].get<double>(), 0.0);
  EXPECT_GT(res["retrieval_ms_mean"].get<double>(), 0.0);
  EXPECT_GT(res["prepare_ms_mean"].get<double>(), 0.0);
}

}  // namespace
}  // namespace lcpr
