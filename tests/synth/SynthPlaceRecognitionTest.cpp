// The generated world has real place-recognition structure, read back from the written files
// only (tables and .pcd.bin sweeps): the reference split protocol (docs/PROTOCOL.md "Data
// organisation") yields database, training, validation and test sets; later drives revisit
// earlier ones within 9 m; and a simple hand-made LiDAR descriptor (a scan-context-like polar
// grid of maximum heights, compared over all column shifts so that it is yaw-invariant) finds
// the place of a later drive among an earlier drive's frames far better than chance.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "data/PcdBin.hpp"
#include "support/TestEnv.hpp"
#include "synth/Rigid.hpp"
#include "synth/SynthTestSupport.hpp"

namespace lcpr::synth {
namespace {

using nlohmann::json;

constexpr int kRings = 20, kSectors = 60;
constexpr double kMaxRange = 40.0;
using ScanContext = std::array<float, kRings * kSectors>;

// Scan context (Kim and Kim, IROS 2018), simplified: the maximum height (ego frame, above the
// ground) of the points in each polar bin of 2 m x 6 degrees around the vehicle.
ScanContext describe(const PointCloud& cloud, const Pose& lidar_to_ego) {
  ScanContext sc{};
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float* p = cloud.point(i);
    if (p[0] == 0.0f && p[1] == 0.0f && p[2] == 0.0f) continue;
    const Vec3 e = apply(lidar_to_ego, Vec3{p[0], p[1], p[2]});
    if (std::abs(e.x - 1.0) < 2.5 && std::abs(e.y) < 2.5) continue;  // the ego car
    const double r = std::hypot(e.x, e.y);
    if (r >= kMaxRange) continue;
    const int ring = static_cast<int>(r / (kMaxRange / kRings));
    const double a = std::atan2(e.y, e.x) + 3.141592653589793;
    const int sector = std::min(kSectors - 1, static_cast<int>(a / (2.0 * 3.141592653589793) * kSectors));
    float& bin = sc[ring * kSectors + sector];
    bin = std::max(bin, static_cast<float>(std::max(0.0, e.z) + 0.1));
  }
  return sc;
}

// The scan-context distance: the best over all column (sector) shifts of the mean cosine
// distance between corresponding non-empty columns.
double distance(const ScanContext& a, const ScanContext& b) {
  double best = 1e9;
  for (int shift = 0; shift < kSectors; ++shift) {
    double sum = 0.0;
    int cols = 0;
    for (int s = 0; s < kSectors; ++s) {
      const int t = (s + shift) % kSectors;
      double dot = 0.0, na = 0.0, nb = 0.0;
      for (int r = 0; r < kRings; ++r) {
        const double x = a[r * kSectors + s], y = b[r * kSectors + t];
        dot += x * y;
        na += x * x;
        nb += y * y;
      }
      if (na == 0.0 || nb == 0.0) continue;
      sum += 1.0 - dot / std::sqrt(na * nb);
      ++cols;
    }
    if (cols > 0) best = std::min(best, sum / cols);
  }
  return best;
}

struct Sample {
  std::int64_t timestamp;
  double x, y;
  std::string log;
  ScanContext sc;
};

class SynthPlaceRecognition : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new lcpr::test::TempDir();
    SynthSettings s = test::smallSettings(dir_->path() / "root");
    s.logs = 3;
    s.scenes = 8;
    s.frames = 8;
    s.width = 32;
    s.height = 18;
    s.city_size = 600.0;
    SynthGenerator::run(s);
    const test::Tables t(s.out / s.version);
    locations_ = s.locations;
    // Samples of each location, scene by scene in table order, each scene along `next`.
    std::map<std::string, const json*> lidar_of;
    for (const json& d : t.table.at("sample_data"))
      if (t.channelOf(d) == "LIDAR_TOP") lidar_of[d["sample_token"]] = &d;
    for (const json& scene : t.table.at("scene")) {
      const json& log = t.row("log", scene["log_token"]);
      for (std::string tok = scene["first_sample_token"]; !tok.empty(); tok = t.row("sample", tok)["next"]) {
        const json& d = *lidar_of.at(tok);
        const Pose ego = test::poseOf(t.row("ego_pose", d["ego_pose_token"]));
        const Pose lidar = test::poseOf(t.row("calibrated_sensor", d["calibrated_sensor_token"]));
        const PointCloud cloud = PcdBin::read(s.out / d["filename"].get<std::string>());
        samples_[log["location"]].push_back({t.row("sample", tok)["timestamp"], ego.translation[0],
                                             ego.translation[1], log["token"], describe(cloud, lidar)});
      }
    }
  }
  static void TearDownTestSuite() { delete dir_; }

  static lcpr::test::TempDir* dir_;
  static std::vector<std::string> locations_;
  static std::map<std::string, std::vector<Sample>> samples_;
};
lcpr::test::TempDir* SynthPlaceRecognition::dir_ = nullptr;
std::vector<std::string> SynthPlaceRecognition::locations_;
std::map<std::string, std::vector<Sample>> SynthPlaceRecognition::samples_;

double dist(const Sample& a, const Sample& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

void checkSplitProtocol(const std::vector<std::string>& locations_,
                        const std::map<std::string, std::vector<Sample>>& samples_) {
  for (std::size_t li = 0; li < locations_.size(); ++li) {
    const std::vector<Sample>& all = samples_.at(locations_[li]);
    // Database: keep a sample more than 1 m from every sample kept so far.
    std::vector<int> db, queries;
    for (int i = 0; i < static_cast<int>(all.size()); ++i) {
      const bool near = std::any_of(db.begin(), db.end(), [&](int j) { return dist(all[i], all[j]) <= 1.0; });
      (near ? queries : db).push_back(i);
    }
    std::int64_t t_min = all[0].timestamp;
    for (const Sample& s : all) t_min = std::min(t_min, s.timestamp);
    std::vector<int> train, later;
    for (int q : queries) {
      if (!std::any_of(db.begin(), db.end(), [&](int j) { return dist(all[q], all[j]) < 9.0; })) continue;
      ((all[q].timestamp - t_min) / 86400e6 < 105.0 ? train : later).push_back(q);
    }
    std::mt19937 rng(1);
    std::shuffle(later.begin(), later.end(), rng);
    const std::size_t val = li == 0 ? later.size() / 4 : 0;  // test-only locations have no validation set
    std::printf("%s: %zu samples, database %zu, train %zu, validation %zu, test %zu\n",
                locations_[li].c_str(), all.size(), db.size(), li == 0 ? train.size() : 0, val,
                later.size() - val + (li == 0 ? 0 : train.size()));
    EXPECT_GT(db.size(), 0u);
    EXPECT_GT(later.size() - val, 0u) << "test queries";
    if (li == 0) {
      EXPECT_GT(train.size(), 0u) << "training queries (day < 105)";
      EXPECT_GT(val, 0u) << "validation queries";
    }
  }
}

void checkRevisitsAndRetrieval(const std::vector<std::string>& locations_,
                               const std::map<std::string, std::vector<Sample>>& samples_) {
  for (const std::string& name : locations_) {
    const std::vector<Sample>& all = samples_.at(name);
    const std::string first_log = all.front().log;
    std::vector<const Sample*> db, queries;
    for (const Sample& s : all) (s.log == first_log ? db : queries).push_back(&s);
    ASSERT_FALSE(db.empty());
    ASSERT_FALSE(queries.empty());
    int with_positive = 0, correct = 0;
    double chance = 0.0;
    for (const Sample* q : queries) {
      int positives = 0;
      for (const Sample* d : db) positives += dist(*q, *d) < 9.0;
      if (positives == 0) continue;
      ++with_positive;
      chance += static_cast<double>(positives) / db.size();
      const Sample* best = nullptr;
      double best_d = 1e300;
      for (const Sample* d : db) {
        const double sd = distance(q->sc, d->sc);
        if (sd < best_d) {
          best_d = sd;
          best = d;
        }
      }
      correct += dist(*q, *best) < 9.0;
    }
    const double revisit = static_cast<double>(with_positive) / queries.size();
    const double recall = static_cast<double>(correct) / with_positive;
    chance /= with_positive;
    std::printf(
        "%s: %zu queries from later drives, %.1f%% with a frame of the first drive within 9 m; scan-context "
        "recall@1 %.1f%% against chance %.1f%% (database %zu frames)\n",
        name.c_str(), queries.size(), 100.0 * revisit, 100.0 * recall, 100.0 * chance, db.size());
    EXPECT_GE(revisit, 0.8);
    EXPECT_GE(recall, 0.6);
    EXPECT_GE(recall, 4.0 * chance);
  }
}

// One test, as the dataset takes seconds to generate (every test runs in its own process).
TEST_F(SynthPlaceRecognition, SplitProtocolRevisitsAndScanContextRetrieval) {
  checkSplitProtocol(locations_, samples_);
  checkRevisitsAndRetrieval(locations_, samples_);
}

}  // namespace
}  // namespace lcpr::synth
