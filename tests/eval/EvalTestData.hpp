#pragma once
// Data for the evaluation tests: a tiny synthetic dataset (generated in the test with the synth
// library: day and night drives over the same streets), its splits, and checkpoints of randomly
// initialised networks written with our CheckpointWriter.
#include <torch/torch.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "checkpoint/ReferenceCheckpoint.hpp"
#include "checkpoint/StateDict.hpp"
#include "data/NuScenesDataset.hpp"
#include "data/SplitsFile.hpp"
#include "model/LcprNet.hpp"
#include "support/TestEnv.hpp"
#include "synth/SynthGenerator.hpp"

namespace lcpr::test {

/// The reduced resolution of the tests: 64 x 192 camera images, 8 x 288 range image.
inline const char* kTestImageSize = "64x192";
inline const char* kTestRangeSize = "8x288";

/// One location, 3 logs (the third at night) x 2 scenes (one stretch, there and back) x `frames`
/// keyframes, 192 x 108 camera images; splits with every non-database sample a test query.
struct SynthEvalData {
  std::filesystem::path dataroot, splits;
  std::string location = "synth-city-a";

  static SynthEvalData make(const std::filesystem::path& dir, int frames = 3) {
    SynthEvalData d;
    d.dataroot = dir / "synth";
    d.splits = dir / "splits.json";
    synth::SynthSettings s;
    s.out = d.dataroot;
    s.locations = {d.location};
    s.logs = 3;
    s.scenes = 2;
    s.frames = frames;
    s.width = 192;
    s.height = 108;
    s.city_size = 400.0;
    s.threads = 2;
    synth::SynthGenerator::run(s);
    NuScenesOptions opts;
    opts.dataroot = d.dataroot;
    SplitSettings split;
    split.location_trains = false;
    SplitsFile::make(NuScenesDataset::load(opts), d.location, split).write(d.splits);
    return d;
  }

  /// The samples of `role`, in the splits file's order (their files and positions).
  std::vector<SampleRecord> samplesOf(SplitRole role) const {
    NuScenesOptions opts;
    opts.dataroot = dataroot;
    const NuScenesDataset dataset = NuScenesDataset::load(opts);
    const auto by_token = dataset.indexByToken();
    std::vector<SampleRecord> out;
    for (const auto& s : SplitsFile::read(splits).samples)
      if (s.role == role) out.push_back(dataset.samples.at(by_token.at(s.token)));
    return out;
  }

  /// The samples of the first drive there and back (scene-0001, scene-0002), in time order.
  std::vector<SampleRecord> driveThereAndBack() const {
    NuScenesOptions opts;
    opts.dataroot = dataroot;
    std::vector<SampleRecord> drive;
    for (const SampleRecord& s : NuScenesDataset::load(opts).samples)
      if (s.scene_name == "scene-0001" || s.scene_name == "scene-0002") drive.push_back(s);
    std::stable_sort(drive.begin(), drive.end(),
                     [](const SampleRecord& a, const SampleRecord& b) { return a.timestamp < b.timestamp; });
    return drive;
  }

  /// One line a sample of `drive`: "<token> <timestamp us> <lidar> <six cameras>".
  static std::string timedFrameList(const std::vector<SampleRecord>& drive) {
    std::string lines;
    for (const SampleRecord& s : drive) {
      lines += s.token + " " + std::to_string(s.timestamp) + " " + s.lidar.path;
      for (const SensorRecord& c : s.cameras) lines += " " + c.path;
      lines += "\n";
    }
    return lines;
  }

  /// The LiDAR's mounting of a sample as seven numbers "tx ty tz qw qx qy qz" joined by `sep`.
  static std::string mountText(const SampleRecord& s, char sep) {
    const Pose& m = s.lidar.calibration.sensor_to_ego;
    std::string out;
    for (double v : {m.translation[0], m.translation[1], m.translation[2], m.rotation[0], m.rotation[1],
                     m.rotation[2], m.rotation[3]}) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", v);
      out += (out.empty() ? "" : std::string(1, sep)) + buf;
    }
    return out;
  }

  /// One line a sample of `role`: "<token> <x> <y> <lidar> <six cameras>" (paths in camera order).
  std::string frameList(SplitRole role) const {
    std::string lines;
    for (const SampleRecord& r : samplesOf(role)) {
      lines += r.token + " " + std::to_string(r.x) + " " + std::to_string(r.y) + " " + r.lidar.path;
      for (const SensorRecord& c : r.cameras) lines += " " + c.path;
      lines += "\n";
    }
    return lines;
  }
};

/// A randomly initialised network (the reference's initialisation, seeded) in a checkpoint of the
/// reference layout.
inline void writeRandomCheckpoint(const std::filesystem::path& path, Variant variant, std::uint64_t seed,
                                  bool circular = false) {
  torch::manual_seed(seed);
  ModelConfig config;
  config.variant = variant;
  config.circular_padding = circular;
  LcprNet net(config);
  ReferenceCheckpoint ck;
  ck.epoch = 1;
  ck.net = StateDict::of(*net);
  ck.write(path);
}

/// A synthetic world (SynthEvalData) in a temporary folder with a random LCPR checkpoint of
/// `seed`, and the command-line options that run the CLI on them at the tests' resolution.
struct SynthModelFixture {
  TempDir dir;
  SynthEvalData data = SynthEvalData::make(dir.path());
  std::filesystem::path checkpoint = dir / "lcpr.pth";
  explicit SynthModelFixture(std::uint64_t seed) { writeRandomCheckpoint(checkpoint, Variant::Lcpr, seed); }
  /// --checkpoint, the sizes, one thread, --quiet.
  std::string model() const {
    return " --checkpoint " + shellQuote(checkpoint.string()) + " --image-size " + kTestImageSize +
           " --range-size " + kTestRangeSize + " --threads 1 --quiet";
  }
  /// --dataroot and --splits of the world.
  std::string split() const {
    return " --dataroot " + shellQuote(data.dataroot.string()) + " --splits " +
           shellQuote(data.splits.string());
  }
};

}  // namespace lcpr::test
