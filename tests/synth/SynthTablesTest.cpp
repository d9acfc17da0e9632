// The generated dataroot has the real nuScenes schema: the 13 tables with the fields, key order
// and types of the real tables (../shared/data/nuscenes-keyframe), 32-hex tokens that all
// resolve, counts that match the settings, and sensor files of the right size at the right paths.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <set>

#include "core/CameraOrder.hpp"
#include "data/FileBytes.hpp"
#include "data/JpegCodec.hpp"
#include "support/TestEnv.hpp"
#include "synth/SynthTestSupport.hpp"

namespace lcpr::synth {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::Tables;

class SynthTables : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new lcpr::test::TempDir();
    settings_ = test::smallSettings(dir_->path() / "root");
    summary_ = SynthGenerator::run(settings_);
    tables_ = new Tables(settings_.out / settings_.version);
  }
  static void TearDownTestSuite() {
    delete tables_;
    delete dir_;
  }
  static lcpr::test::TempDir* dir_;
  static SynthSettings settings_;
  static SynthSummary summary_;
  static Tables* tables_;
};
lcpr::test::TempDir* SynthTables::dir_ = nullptr;
SynthSettings SynthTables::settings_;
SynthSummary SynthTables::summary_;
Tables* SynthTables::tables_ = nullptr;

// Same keys in the same order, and the same JSON types (recursively for the first element of
// non-empty arrays).
void expectSameShape(const json& ours, const json& real, const std::string& where) {
  ASSERT_EQ(ours.type(), real.type()) << where;
  if (real.is_object()) {
    std::vector<std::string> ko, kr;
    for (auto it = ours.begin(); it != ours.end(); ++it) ko.push_back(it.key());
    for (auto it = real.begin(); it != real.end(); ++it) kr.push_back(it.key());
    ASSERT_EQ(ko, kr) << where;
    for (const std::string& k : kr) expectSameShape(ours[k], real[k], where + "." + k);
  } else if (real.is_array() && !real.empty() && !ours.empty()) {
    expectSameShape(ours[0], real[0], where + "[0]");
  }
}

TEST_F(SynthTables, FieldsKeyOrderAndTypesMatchTheRealTables) {
  const fs::path real_dir = lcpr::test::sharedDir() / "data/nuscenes-keyframe/v1.0-mini";
  for (const std::string& name : test::tableNames()) {
    SCOPED_TRACE(name);
    const json real = test::readJson(real_dir / (name + ".json"));
    const json& ours = tables_->table.at(name);
    ASSERT_TRUE(ours.is_array());
    if (real.empty()) {
      EXPECT_TRUE(ours.empty()) << "no annotations are generated";
      continue;
    }
    ASSERT_FALSE(ours.empty());
    if (name == "calibrated_sensor" || name == "sample_data") {
      // Compare a camera row with a real camera row and the LiDAR row with the real LiDAR row.
      for (const bool lidar : {false, true}) {
        auto pick = [&](const json& table) -> const json& {
          for (const json& r : table) {
            const bool l =
                name == "calibrated_sensor" ? r["camera_intrinsic"].empty() : r["fileformat"] == "pcd";
            if (l == lidar) return r;
          }
          throw std::runtime_error(name + ": no such row");
        };
        expectSameShape(pick(ours), pick(real), name + (lidar ? " (lidar)" : " (camera)"));
      }
    } else {
      expectSameShape(ours[0], real[0], name);
    }
  }
  // The released layout: json.dump(indent=0), one value per line, a final newline.
  const std::string text = lcpr::test::readText(settings_.out / settings_.version / "sample.json");
  EXPECT_EQ(text.substr(0, 13), "[\n{\n\"token\": ");
  EXPECT_EQ(text.substr(text.size() - 4), "}\n]\n");
  EXPECT_EQ(lcpr::test::readText(settings_.out / settings_.version / "attribute.json"), "[]\n");
}

TEST_F(SynthTables, TokensAreUnique32HexAndEveryLinkResolves) {
  const Tables& t = *tables_;
  const std::regex hex("^[0-9a-f]{32}$");
  std::set<std::string> all;
  std::size_t rows = 0;
  for (const std::string& name : test::tableNames())
    for (const json& r : t.table.at(name)) {
      const std::string tok = r["token"];
      EXPECT_TRUE(std::regex_match(tok, hex)) << name << " " << tok;
      if (name != "ego_pose") {  // ego_pose tokens equal their sample_data tokens, as in nuScenes
        all.insert(tok);
        ++rows;
      }
    }
  EXPECT_EQ(all.size(), rows) << "tokens repeat across rows";
  for (const json& s : t.table.at("scene")) {
    EXPECT_TRUE(t.has("log", s["log_token"]));
    EXPECT_TRUE(t.has("sample", s["first_sample_token"]));
    EXPECT_TRUE(t.has("sample", s["last_sample_token"]));
  }
  for (const json& s : t.table.at("sample")) {
    EXPECT_TRUE(t.has("scene", s["scene_token"]));
    for (const char* k : {"prev", "next"})
      if (s[k] != "") {
        EXPECT_TRUE(t.has("sample", s[k]));
      }
  }
  for (const json& d : t.table.at("sample_data")) {
    EXPECT_TRUE(t.has("sample", d["sample_token"]));
    EXPECT_EQ(d["ego_pose_token"], d["token"]);
    EXPECT_TRUE(t.has("ego_pose", d["ego_pose_token"]));
    EXPECT_EQ(t.row("ego_pose", d["ego_pose_token"])["timestamp"], d["timestamp"]);
    EXPECT_TRUE(t.has("calibrated_sensor", d["calibrated_sensor_token"]));
    for (const char* k : {"prev", "next"})
      if (d[k] != "") {
        ASSERT_TRUE(t.has("sample_data", d[k]));
        EXPECT_EQ(t.channelOf(t.row("sample_data", d[k])), t.channelOf(d))
            << "prev/next stays on one channel";
      }
  }
  for (const json& c : t.table.at("calibrated_sensor")) EXPECT_TRUE(t.has("sensor", c["sensor_token"]));
  std::set<std::string> mapped;
  for (const json& m : t.table.at("map")) {
    EXPECT_EQ(m["category"], "semantic_prior");
    EXPECT_TRUE(fs::is_regular_file(settings_.out / m["filename"].get<std::string>())) << m["filename"];
    for (const json& l : m["log_tokens"]) {
      EXPECT_TRUE(t.has("log", l));
      EXPECT_TRUE(mapped.insert(l.get<std::string>()).second) << "a log on two maps";
    }
  }
  EXPECT_EQ(mapped.size(), t.table.at("log").size()) << "every log is on a map";
  EXPECT_EQ(t.table.at("ego_pose").size(), t.table.at("sample_data").size());
}

TEST_F(SynthTables, CountsMatchTheSettingsAndEverySampleHasSixImagesASweepAndAPose) {
  const Tables& t = *tables_;
  const int L = static_cast<int>(settings_.locations.size());
  EXPECT_EQ(t.table.at("log").size(), static_cast<std::size_t>(L * settings_.logs));
  EXPECT_EQ(t.table.at("scene").size(), static_cast<std::size_t>(L * settings_.logs * settings_.scenes));
  EXPECT_EQ(t.table.at("sample").size(), static_cast<std::size_t>(settings_.samples()));
  EXPECT_EQ(t.table.at("sample_data").size(), static_cast<std::size_t>(7 * settings_.samples()));
  EXPECT_EQ(t.table.at("sensor").size(), 7u);
  EXPECT_EQ(summary_.samples, settings_.samples());
  // Scenes: walking first_sample_token along next gives nbr_samples samples, ending at the last.
  for (const json& s : t.table.at("scene")) {
    int n = 0;
    std::string tok = s["first_sample_token"], last;
    while (!tok.empty()) {
      const json& smp = t.row("sample", tok);
      EXPECT_EQ(smp["scene_token"], s["token"]);
      last = tok;
      tok = smp["next"];
      ++n;
      ASSERT_LE(n, settings_.frames);
    }
    EXPECT_EQ(n, settings_.frames);
    EXPECT_EQ(s["nbr_samples"], settings_.frames);
    EXPECT_EQ(last, s["last_sample_token"]);
  }
  // Per sample: the six cameras once each and LIDAR_TOP once, the sample's timestamp being the LiDAR's.
  std::map<std::string, std::map<std::string, const json*>> by_sample;
  for (const json& d : t.table.at("sample_data")) {
    EXPECT_TRUE(d["is_key_frame"].get<bool>());
    const std::string ch = t.channelOf(d);
    EXPECT_EQ(by_sample[d["sample_token"]].count(ch), 0u) << "two rows of " << ch;
    by_sample[d["sample_token"]][ch] = &d;
  }
  ASSERT_EQ(by_sample.size(), t.table.at("sample").size());
  for (const auto& [token, rows] : by_sample) {
    EXPECT_EQ(rows.size(), 7u);
    for (std::string_view ch : kCameraChannels) EXPECT_EQ(rows.count(std::string(ch)), 1u) << ch;
    ASSERT_EQ(rows.count("LIDAR_TOP"), 1u);
    EXPECT_EQ((*rows.at("LIDAR_TOP"))["timestamp"], t.row("sample", token)["timestamp"]);
  }
}

TEST_F(SynthTables, SensorFilesExistWithTheRightSizesAndNames) {
  const Tables& t = *tables_;
  std::map<std::string, std::string> logfile_of_sample;
  for (const json& s : t.table.at("sample")) {
    const json& scene = t.row("scene", s["scene_token"]);
    logfile_of_sample[s["token"]] = t.row("log", scene["log_token"])["logfile"];
  }
  for (const json& d : t.table.at("sample_data")) {
    const std::string ch = t.channelOf(d), file = d["filename"];
    const bool lidar = ch == "LIDAR_TOP";
    const std::string expected = "samples/" + ch + "/" + logfile_of_sample[d["sample_token"]] + "__" + ch +
                                 "__" + std::to_string(d["timestamp"].get<std::int64_t>()) +
                                 (lidar ? ".pcd.bin" : ".jpg");
    EXPECT_EQ(file, expected);
    const fs::path path = settings_.out / file;
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    if (lidar) {
      EXPECT_EQ(d["fileformat"], "pcd");
      EXPECT_EQ(d["width"], 0);
      EXPECT_EQ(fs::file_size(path), 34688u * 20u) << "32 beams x 1084 firings, float32 x 5";
    } else {
      EXPECT_EQ(d["fileformat"], "jpg");
      const auto bytes = readFileBytes(path);
      const auto [w, h] = JpegCodec::readSize(bytes.data(), bytes.size(), path.string());
      EXPECT_EQ(w, settings_.width);
      EXPECT_EQ(h, settings_.height);
      EXPECT_EQ(d["width"], w);
      EXPECT_EQ(d["height"], h);
    }
  }
}

TEST_F(SynthTables, LogsSpanMoreThan105DaysWithNightDrivesAtNamedLocations) {
  const Tables& t = *tables_;
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> span;  // location -> first, last sample time
  std::map<std::string, const json*> log_by_token;
  for (const json& l : t.table.at("log")) {
    const std::regex logfile("^s[0-9]{3}-[0-9]{4}-[0-9]{2}-[0-9]{2}-[0-9]{2}-[0-9]{2}-[0-9]{2}\\+0000$");
    EXPECT_TRUE(std::regex_match(l["logfile"].get<std::string>(), logfile)) << l["logfile"];
    EXPECT_EQ(l["logfile"].get<std::string>().substr(5, 10), l["date_captured"]);
    EXPECT_EQ(l["vehicle"], l["logfile"].get<std::string>().substr(0, 4));
  }
  int night = 0;
  for (const json& s : t.table.at("sample")) {
    const json& scene = t.row("scene", s["scene_token"]);
    const std::string loc = t.row("log", scene["log_token"])["location"];
    const std::int64_t ts = s["timestamp"];
    auto it = span.find(loc);
    if (it == span.end())
      span[loc] = {ts, ts};
    else
      it->second = {std::min(it->second.first, ts), std::max(it->second.second, ts)};
  }
  for (const json& s : t.table.at("scene"))
    if (s["description"].get<std::string>().rfind("Night", 0) == 0) ++night;
  ASSERT_EQ(span.size(), 2u);
  for (const std::string& name : settings_.locations) {
    ASSERT_TRUE(span.count(name)) << name;
    const double days = (span[name].second - span[name].first) / 86400e6;
    EXPECT_GT(days, 105.0) << name;
  }
  EXPECT_GT(night, 0) << "night drives exist";
  EXPECT_LT(night, static_cast<int>(t.table.at("scene").size()));
}

TEST_F(SynthTables, CalibrationIsNuScenesLike) {
  const Tables& t = *tables_;
  constexpr double kDeg = 180.0 / 3.141592653589793;
  const double nominal[6] = {0.0, -55.0, -110.0, 180.0, 110.0, 55.0};
  for (const json& c : t.table.at("calibrated_sensor")) {
    const std::string ch = t.row("sensor", c["sensor_token"])["channel"];
    const Pose p = test::poseOf(c);
    const auto m = p.matrix();
    if (ch == "LIDAR_TOP") {
      // The real LIDAR_TOP is turned -90 degrees about z (x to the right, y forward).
      EXPECT_NEAR(p.yaw() * kDeg, -90.0, 1.0);
      EXPECT_NEAR(p.translation[2], 1.84, 0.05);
      EXPECT_TRUE(c["camera_intrinsic"].empty());
      continue;
    }
    const int cam = cameraIndex(ch);
    ASSERT_GE(cam, 0) << ch;
    // Optical axis = camera z in the ego frame: the third column.
    const double yaw = std::atan2(m[5], m[2]) * kDeg;
    const double diff = std::remainder(yaw - nominal[cam], 360.0);
    EXPECT_NEAR(diff, 0.0, 1.0) << ch;
    const json& k = c["camera_intrinsic"];
    ASSERT_EQ(k.size(), 3u);
    EXPECT_EQ(k[2], json({0.0, 0.0, 1.0}));
    const double fov = 2.0 * std::atan(0.5 * settings_.width / k[0][0].get<double>()) * kDeg;
    EXPECT_NEAR(fov, ch == "CAM_BACK" ? 110.0 : 70.0, 2.0) << ch;
    EXPECT_NEAR(k[0][2].get<double>(), 0.5 * (settings_.width - 1), 0.02 * settings_.width);
  }
}

}  // namespace
}  // namespace lcpr::synth

namespace lcpr::synth {
namespace {

// Mean level of the rows [y0, y1) and columns [x0, x1) of an image.
double meanLevel(const ImageU8& img, int y0, int y1, int x0, int x1) {
  double sum = 0.0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < 3; ++c) sum += img.pixel(y, x)[c];
  return sum / (3.0 * (y1 - y0) * (x1 - x0));
}

TEST_F(SynthTables, NightImagesAreDarkAndLitByTheHeadlightsAhead) {
  const Tables& t = *tables_;
  double day = 0.0, night = 0.0, night_ahead = 0.0, night_sky = 0.0;
  int n_day = 0, n_night = 0, n_front = 0;
  for (const json& d : t.table.at("sample_data")) {
    if (d["fileformat"] != "jpg") continue;
    const json& scene = t.row("scene", t.row("sample", d["sample_token"])["scene_token"]);
    const bool is_night = scene["description"].get<std::string>().rfind("Night", 0) == 0;
    const ImageU8 img = JpegCodec::decodeFile(settings_.out / d["filename"].get<std::string>());
    const double mean = meanLevel(img, 0, img.height, 0, img.width);
    (is_night ? night : day) += mean;
    ++(is_night ? n_night : n_day);
    if (is_night && t.channelOf(d) == "CAM_FRONT") {
      // The road just ahead (bottom centre) against the rest of the lower half.
      const int w = img.width, h = img.height;
      night_ahead += meanLevel(img, 3 * h / 4, h, 3 * w / 8, 5 * w / 8);
      night_sky += meanLevel(img, 0, h / 4, 0, w);
      ++n_front;
    }
  }
  ASSERT_GT(n_day, 0);
  ASSERT_GT(n_night, 0);
  day /= n_day;
  night /= n_night;
  night_ahead /= n_front;
  night_sky /= n_front;
  std::printf("mean image level: day %.1f, night %.1f; night CAM_FRONT road ahead %.1f, sky %.1f\n", day,
              night, night_ahead, night_sky);
  EXPECT_LT(night, 0.4 * day) << "night images are dark";
  EXPECT_GT(night_ahead, 2.0 * night_sky) << "the low beams light the road ahead";
}

}  // namespace
}  // namespace lcpr::synth
