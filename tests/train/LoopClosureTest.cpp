// Loop closure a vehicle can use, end to end on the synthetic world: a network trained for one
// epoch inside the test; a threshold chosen at precision 1 on a training drive (verified by LiDAR
// registration) and frozen; applied unchanged to a held-out drive (forward and back along a
// street, another day), where it must keep precision 1 with a stated recall, emit loop edges and
// correct a drifted odometry by pose-graph optimisation. Switching verification off under a
// threshold that lets a wrong place through must show the false loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/JsonFile.hpp"
#include "support/TestEnv.hpp"
#include "train/TrainTestWorld.hpp"

namespace lcpr::test {
namespace {

using nlohmann::json;

/// The trained network and the threshold frozen on a training drive (the log of 2019-05-23,
/// within the 110 training days), shared by the tests of this file.
struct LoopWorld {
  TrainWorld w = learningWorld();
  TempDir dir;
  std::string model;
  CommandResult choose;

  LoopWorld() {
    const CommandResult r = runLcpr(trainArgs(w, dir / "run", "--epochs 1 --lr 3e-4 --seed 1 --no-validate"));
    if (r.exit_code != 0) ADD_FAILURE() << r.output;
    model = " --checkpoint " + shellQuote((dir / "run/last.pth.tar").string()) +
            " --image-size 32x64 --range-size 8x96 --threads 1 --quiet --dataroot " +
            shellQuote(w.dataroot.string()) + " --exclude-recent 10";
    choose = runLcpr("loops" + model + " --scene scene-0005,scene-0006 --verify --save-thresholds " +
                     path("thresholds.json"));
  }
  std::string path(const std::string& name) const { return shellQuote((dir / name).string()); }
};

const LoopWorld& loopWorld() {
  static const LoopWorld world;
  return world;
}

TEST(LoopClosure, AFrozenThresholdKeepsPrecisionOneOnAHeldOutDriveAndTheGraphUndoesTheDrift) {
  const LoopWorld& lw = loopWorld();
  ASSERT_EQ(lw.choose.exit_code, 0) << lw.choose.output;
  const json thresholds = readJson(lw.dir / "thresholds.json");
  EXPECT_EQ(thresholds["format"], "lcpr-loop-thresholds");
  EXPECT_TRUE(thresholds["verify"].get<bool>());
  EXPECT_EQ(thresholds["chosen"]["precision"].get<double>(), 1.0);

  // Applied to the held-out drive of 2019-08-11 (after the training days), with drift.
  const CommandResult r = runLcpr("loops" + lw.model + " --scene scene-0009,scene-0010 --thresholds " +
                                  lw.path("thresholds.json") + " --edges " + lw.path("edges.g2o") +
                                  " --drift --yaw-drift 0.1 --optimise --plot " + lw.path("drive.svg") +
                                  " --out " + lw.path("loops.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json res = readJson(lw.dir / "loops.json");
  const json& s = res["summary"];
  const json& d = res["drift"];
  std::printf(
      "held-out drive at the frozen threshold %.4f: %d true, %d false loops, precision %.3f, recall %.3f; "
      "ATE %.2f m drifted -> %.2f m optimised with %d loop edges; %.0f ms a verification\n",
      res["settings"]["threshold"].get<double>(), s["tp"].get<int>(), s["fp"].get<int>(),
      s["precision"].get<double>(), s["recall"].get<double>(), d["ate_drifted_m"].get<double>(),
      d["ate_optimised_m"].get<double>(), s["loop_edges"].get<int>(),
      res["timing"]["verify_ms_per_candidate"].get<double>());
  EXPECT_EQ(s["fp"], 0) << r.output;
  EXPECT_EQ(s["precision"].get<double>(), 1.0);
  EXPECT_GE(s["recall"].get<double>(), 0.25) << "the recall floor";
  EXPECT_EQ(s["loop_edges"], s["tp"]);
  EXPECT_GT(d["ate_drifted_m"].get<double>(), 1.0) << "the drift model drifts";
  EXPECT_LT(d["ate_optimised_m"].get<double>(), d["ate_drifted_m"].get<double>() / 3.0);
  std::ifstream g2o(lw.dir / "edges.g2o");
  int vertices = 0, edges = 0;
  for (std::string line; std::getline(g2o, line);) {
    vertices += line.rfind("VERTEX_SE3:QUAT ", 0) == 0;
    edges += line.rfind("EDGE_SE3:QUAT ", 0) == 0;
  }
  EXPECT_EQ(vertices, 32);
  EXPECT_EQ(edges, 31 + s["loop_edges"].get<int>());
  EXPECT_EQ(readText(lw.dir / "drive.svg").rfind("<svg", 0), 0u);
}

TEST(LoopClosure, WithoutVerificationALooseThresholdLetsAFalseLoopThrough) {
  const LoopWorld& lw = loopWorld();
  // A threshold that accepts every candidate: the nearest descriptor of some frames is another place.
  for (const bool verify : {false, true}) {
    const std::string out = verify ? "verified.json" : "unverified.json";
    const CommandResult r = runLcpr("loops" + lw.model + " --scene scene-0009,scene-0010 --threshold 10" +
                                    (verify ? " --verify" : "") + " --out " + lw.path(out));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const json s = readJson(lw.dir / out)["summary"];
    std::printf("threshold 10, verification %s: %d true, %d false loops\n", verify ? "on" : "off",
                s["tp"].get<int>(), s["fp"].get<int>());
    if (verify) {
      EXPECT_EQ(s["fp"], 0);
      EXPECT_GT(s["tp"].get<int>(), 0);
    } else {
      EXPECT_GT(s["fp"].get<int>(), 0) << "a false loop must get through without verification";
    }
  }
}

TEST(LoopClosure, BadOptionsAndThresholdFilesAreOneLine) {
  const LoopWorld& lw = loopWorld();
  ASSERT_EQ(lw.choose.exit_code, 0) << lw.choose.output;
  writeText(lw.dir / "notjson.json", "{");
  writeText(lw.dir / "other.json", "{\"format\": \"something\"}");
  json forged = readJson(lw.dir / "thresholds.json");
  forged["weights_digest"] = "0123456789abcdef";
  writeText(lw.dir / "forged.json", forged.dump());
  json nan = readJson(lw.dir / "thresholds.json");
  nan["threshold"] = -1;
  writeText(lw.dir / "negative.json", nan.dump());
  const std::string drive = " --scene scene-0009,scene-0010";
  for (const auto& [args, expected] :
       {std::pair{drive + " --edges " + lw.path("e.g2o"), "--verify"},
        std::pair{drive + " --optimise --verify", "--drift"},
        std::pair{drive + " --thresholds " + lw.path("notjson.json"), "not JSON"},
        std::pair{drive + " --thresholds " + lw.path("other.json"), "not a loop-thresholds file"},
        std::pair{drive + " --thresholds " + lw.path("forged.json"), "other weights"},
        std::pair{drive + " --thresholds " + lw.path("negative.json"), "'threshold'"},
        std::pair{drive + " --thresholds " + lw.path("missing.json"), "missing.json"},
        std::pair{drive + " --thresholds " + lw.path("thresholds.json") + " --threshold 1", "leave out"},
        std::pair{drive + " --verify --edges " + lw.path("e.pcd"), "unknown loop-edge format"},
        std::pair{drive + " --target-precision 1.5", "(0, 1]"}}) {
    const CommandResult r = runLcpr("loops" + lw.model + args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << "\n" << r.output;
  }
}

}  // namespace
}  // namespace lcpr::test
