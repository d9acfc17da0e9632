// The training config file: the reference's config.yaml keys where they mean the same, our own
// keys, and one clear error for a bad key or value.
#include <gtest/gtest.h>

#include <string>

#include "core/Error.hpp"
#include "train/TrainConfigFile.hpp"

namespace lcpr {
namespace {

/// The reference's config/config.yaml at its HEAD (keys and values; paths shortened): step_size 6
/// since 2023-12-22 (it was 1 before).
const char* kReferenceConfig = R"(
data:
  data_root_dir: /data/nuscenes
  database_path: ./data/bs_db.npy
  train_query_path: ./data/bs_train_query.npy
  test_query_path: ./data/bs_test_query.npy
  val_query_path: ./data/bs_val_query.npy
  info_path: ./data/nuscenes_infos.pkl
runner:
  resize: [256, 704]
  nNeg: 6
  nNegSample: 1000
  nonTrivPosDistThres: 9
  posDistThr: 18
  margin: 0.5
  lr: 0.00001
  step_size: 6
  gamma: 0.5
  num_epochs: 120
  num_workers_train: 4
  num_workers_test: 4
  resume_path: ~
  resume_scheduler: false
  ckpt_dir: ./ckpt
  log: true
)";

TEST(TrainConfigFile, ReadsTheReferenceConfig) {
  TrainSettings s;
  s.lr = 123.0;  // overwritten by the file
  const TrainConfigFile::Result r = TrainConfigFile::applyText(kReferenceConfig, "config.yaml", "/cfg", s);
  EXPECT_EQ(s.dataroot, "/data/nuscenes");
  EXPECT_EQ(s.resolution.image_height, 256);
  EXPECT_EQ(s.resolution.image_width, 704);
  EXPECT_EQ(s.mining.max_negatives, 6);
  EXPECT_EQ(s.mining.closest_negatives, 60);
  EXPECT_EQ(s.mining.negative_samples, 1000);
  EXPECT_EQ(s.positive_radius_m, 9.0);
  EXPECT_EQ(s.negative_radius_m, 18.0);
  EXPECT_EQ(s.mining.margin, 0.5);
  EXPECT_EQ(s.lr, 1e-5);
  EXPECT_EQ(s.lr_step_size, 6);
  EXPECT_EQ(s.lr_gamma, 0.5);
  EXPECT_EQ(s.epochs, 119);  // range(1, 120)
  EXPECT_EQ(s.loader_threads, 4);
  EXPECT_TRUE(s.init.empty());  // resume_path: ~ leaves it unset
  EXPECT_FALSE(s.init_scheduler);
  EXPECT_EQ(r.ignored.size(), 8u);  // the .npy/.pkl paths, num_workers_test, ckpt_dir, log
  // Where each setting was given, under our names.
  EXPECT_EQ(r.where.at("lr"), "config.yaml:16: key 'lr'");
  EXPECT_EQ(r.where.at("image_size"), "config.yaml:10: key 'resize'");
  EXPECT_EQ(r.where.at("epochs"), "config.yaml:19: key 'num_epochs'");
  EXPECT_EQ(r.where.count("margin"), 1u);
  EXPECT_EQ(r.where.count("seed"), 0u);
}

TEST(TrainConfigFile, DefaultsAreTheReferences) {
  const TrainSettings s;
  EXPECT_EQ(s.lr, 1e-5);
  EXPECT_EQ(s.lr_step_size, 6);
  EXPECT_EQ(s.lr_gamma, 0.5);
  EXPECT_EQ(s.epochs, 119);
  EXPECT_EQ(s.mining.margin, 0.5);
  EXPECT_EQ(s.mining.negative_samples, 1000);
  EXPECT_EQ(s.mining.closest_negatives, 60);
  EXPECT_EQ(s.mining.max_negatives, 6);
  EXPECT_EQ(s.positive_radius_m, 9.0);
  EXPECT_EQ(s.negative_radius_m, 18.0);
}

TEST(TrainConfigFile, OwnKeysAndRelativePaths) {
  TrainSettings s;
  TrainConfigFile::applyText(
      "dataroot: world\nsplits: world/splits.json\nimage_size: [64, 192]\n"
      "range_size: [8, 288]\nepochs: 3\nseed: 9\nthreads: 1\nmax_steps: 4\nfused_adam: false\n"
      "conv_attention: false\n",
      "c.yaml", "/base", s);
  EXPECT_EQ(s.dataroot, "/base/world");
  EXPECT_EQ(s.splits, "/base/world/splits.json");
  EXPECT_EQ(s.resolution.range_width, 288);
  EXPECT_EQ(s.epochs, 3);
  EXPECT_EQ(s.seed, 9u);
  EXPECT_EQ(s.max_steps, 4);
  EXPECT_FALSE(s.fused_adam);
  EXPECT_FALSE(s.conv_attention);
  EXPECT_FALSE(s.speedups().conv_attention) << "the settings win over the CPU's choice";
}

std::string errorOf(const std::string& text) {
  TrainSettings s;
  try {
    TrainConfigFile::applyText(text, "bad.yaml", "/b", s);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(TrainConfigFile, BadKeysAndValuesAreOneClearError) {
  EXPECT_EQ(errorOf("runner:\n  lr: 1e-5\n  nNegs: 6\n"),
            "bad.yaml:3: key 'nNegs': unknown key (README \"Training\" lists the keys)");
  EXPECT_EQ(errorOf("lr: fast\n"), "bad.yaml:1: key 'lr': expected a number");
  EXPECT_EQ(errorOf("resize: [256]\n"), "bad.yaml:1: key 'resize': expected [H, W]");
  EXPECT_EQ(errorOf("nNeg: [1, 2]\n"), "bad.yaml:1: key 'nNeg': expected an integer");
  EXPECT_NE(errorOf("lr: [\n").find("bad.yaml"), std::string::npos);  // not YAML
  EXPECT_NE(errorOf("- a\n- b\n").find("mapping"), std::string::npos);
  EXPECT_EQ(errorOf("runner:\n  lr: 1e-5\n  lr: 1e-3\n"),
            "bad.yaml:3: key 'lr': given twice in one mapping (first at line 2)");
  EXPECT_EQ(errorOf("runner:\n  lr: 1e-5\nrunner:\n  margin: 1\n"),
            "bad.yaml:3: key 'runner': given twice in one mapping (first at line 1)");
  EXPECT_EQ(errorOf("num_epochs: 10\ntrain:\n  epochs: 3\n"),
            "bad.yaml:3: key 'epochs': repeats bad.yaml:1: key 'num_epochs'");
  // A value the file accepts but the protocol does not: check() names it.
  TrainSettings s;
  TrainConfigFile::applyText("dataroot: d\nsplits: s\nout: o\nmargin: -1\n", "c.yaml", "/b", s);
  try {
    s.check();
    FAIL() << "a negative margin was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("margin"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lcpr
