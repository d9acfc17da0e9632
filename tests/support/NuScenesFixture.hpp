#pragma once
// A small nuScenes v1.0 dataroot written by a test: the real one-sample dataroot
// (../shared/data/nuscenes-keyframe, scene-0061) plus generated scenes with `next` chains,
// non-key-frame sweeps (whose ego poses are 1 km off, so that using one by mistake shows),
// RADAR_FRONT key frames (a channel lcpr does not use) and any number of versions. The tables
// are nlohmann::ordered_json values a test may edit (drop a field, dangle a token) before
// writing them. Every sensor file the tables name exists: generated ones are symlinks to the
// real keyframe's files.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/CameraOrder.hpp"
#include "core/TokenHash.hpp"
#include "support/TestEnv.hpp"

namespace lcpr::test {

using OrderedJson = nlohmann::ordered_json;

/// A deterministic 32-hex-digit token made from a name.
inline std::string fixtureToken(const std::string& name) {
  static const char* hex = "0123456789abcdef";
  std::string t(32, '0');
  const std::uint64_t a = splitMix64(fnv1a64(name)), b = splitMix64(a ^ 0x5bd1e995ULL);
  for (int i = 0; i < 16; ++i) {
    t[i] = hex[(a >> (60 - 4 * i)) & 15];
    t[16 + i] = hex[(b >> (60 - 4 * i)) & 15];
  }
  return t;
}

/// One generated keyframe: LIDAR_TOP ego position and heading, and its time.
struct FixturePose {
  double x = 0.0, y = 0.0, yaw = 0.0;  ///< metres, radians
  std::int64_t timestamp = 0;          ///< microseconds
};

struct FixtureScene {
  std::string name;      ///< e.g. "scene-9001"; tokens derive from it
  std::string location;  ///< its log's location
  std::vector<FixturePose> samples;
};

/// The real keyframe (sensor files and tables of ../shared/data/nuscenes-keyframe).
struct RealKeyframe {
  static constexpr const char* kSampleToken = "ca9a282c9e77460f8360f564131a8af5";
  static constexpr const char* kLocation = "singapore-onenorth";
  static std::filesystem::path dataroot() { return sharedDir() / "data/nuscenes-keyframe"; }
  static const OrderedJson& table(const std::string& name) {
    static std::map<std::string, OrderedJson> cache;  // tests of one executable run one at a time
    auto it = cache.find(name);
    if (it != cache.end()) return it->second;
    std::ifstream f(dataroot() / "v1.0-mini" / (name + ".json"));
    if (!f) throw std::runtime_error("cannot read the real keyframe table " + name);
    return cache[name] = OrderedJson::parse(f);
  }
  /// The real sample_data row of a channel.
  static OrderedJson sampleData(const std::string& channel) {
    for (const auto& row : table("sample_data"))
      if (row["filename"].get<std::string>().find("/" + channel + "/") != std::string::npos) return row;
    throw std::runtime_error("no real sample_data for " + channel);
  }
};

/// The JSON tables of one version folder.
struct FixtureTables {
  std::map<std::string, OrderedJson> tables;  ///< table name ("sample") -> array of rows

  OrderedJson& operator[](const std::string& name) { return tables[name]; }
  /// The row of `table` whose token is `token`.
  OrderedJson& row(const std::string& table, const std::string& token) {
    for (auto& r : tables.at(table))
      if (r["token"] == token) return r;
    throw std::runtime_error("fixture: no row " + token + " in " + table);
  }
  /// Writes every table as <dir>/<name>.json in the released layout (json.dump indent=0).
  void write(const std::filesystem::path& dir) const {
    std::filesystem::create_directories(dir);
    for (const auto& [name, rows] : tables) writeText(dir / (name + ".json"), rows.dump(0));
  }
};

class NuScenesFixture {
 public:
  static constexpr int kSweepsPerGap = 2;  ///< lidar and camera sweeps between two key frames

  explicit NuScenesFixture(std::filesystem::path dataroot) : dataroot_(std::move(dataroot)) {}
  const std::filesystem::path& dataroot() const { return dataroot_; }

  /// Channels of the generated sensors, slot order: LIDAR_TOP, the six cameras, RADAR_FRONT.
  static std::vector<std::string> channels() {
    std::vector<std::string> c{std::string(kLidarChannel)};
    for (auto cam : kCameraChannels) c.emplace_back(cam);
    c.emplace_back("RADAR_FRONT");
    return c;
  }
  /// Token of the generated sample `i` of scene `scene` (and of its sample_data / ego_pose rows).
  static std::string sampleToken(const std::string& scene, std::size_t i) {
    return fixtureToken(scene + "/sample/" + std::to_string(i));
  }
  static std::string sampleDataToken(const std::string& scene, std::size_t i, const std::string& channel) {
    return fixtureToken(scene + "/sd/" + std::to_string(i) + "/" + channel);
  }
  static std::string sceneToken(const std::string& scene) { return fixtureToken(scene + "/scene"); }
  /// Capture time offset of a channel's key frame from the sample time, microseconds.
  static std::int64_t channelOffset(std::size_t slot) {
    return slot == 0 ? 0 : static_cast<std::int64_t>(slot) * 8000;
  }
  /// Relative file name of a generated key frame.
  static std::string keyFrameFile(const std::string& scene, std::size_t i, const std::string& channel) {
    return "samples/" + channel + "/" + scene + "-" + std::to_string(i) + "__" + channel +
           (channel == "LIDAR_TOP"     ? ".pcd.bin"
            : channel == "RADAR_FRONT" ? ".pcd"
                                       : ".jpg");
  }

  /// The tables of a version with `scenes` generated, after the real scene-0061 when `with_real`.
  FixtureTables tables(const std::vector<FixtureScene>& scenes, bool with_real) {
    FixtureTables t;
    for (const char* name :
         {"sensor", "calibrated_sensor", "log", "scene", "sample", "sample_data", "ego_pose"})
      t[name] = with_real ? RealKeyframe::table(name) : OrderedJson::array();
    if (with_real) linkRealFiles();
    addRadarSensor(t, with_real);
    for (const FixtureScene& s : scenes) addScene(t, s);
    return t;
  }

  void write(const std::string& version, const FixtureTables& t) const { t.write(dataroot_ / version); }

 private:
  static std::string realCalibToken(FixtureTables& t, const std::string& channel) {
    std::string sensor;
    for (const auto& r : t["sensor"])
      if (r["channel"] == channel) sensor = r["token"].get<std::string>();
    for (const auto& r : t["calibrated_sensor"])
      if (r["sensor_token"] == sensor) return r["token"].get<std::string>();
    throw std::runtime_error("fixture: no calibrated_sensor for " + channel);
  }

  // The seven real sensors and their calibrations, plus RADAR_FRONT (without the real tables: all generated).
  void addRadarSensor(FixtureTables& t, bool with_real) {
    if (!with_real) {
      const OrderedJson real_sensors = RealKeyframe::table("sensor");
      const OrderedJson real_calibs = RealKeyframe::table("calibrated_sensor");
      t["sensor"] = real_sensors;
      t["calibrated_sensor"] = real_calibs;
    }
    t["sensor"].push_back(
        {{"token", fixtureToken("sensor/RADAR_FRONT")}, {"channel", "RADAR_FRONT"}, {"modality", "radar"}});
    t["calibrated_sensor"].push_back({{"token", fixtureToken("cs/RADAR_FRONT")},
                                      {"sensor_token", fixtureToken("sensor/RADAR_FRONT")},
                                      {"translation", {3.412, 0.0, 0.5}},
                                      {"rotation", {0.9999984769132877, 0.0, 0.0, 0.0017453283658983088}},
                                      {"camera_intrinsic", OrderedJson::array()}});
  }

  void linkRealFiles() {
    for (const auto& row : RealKeyframe::table("sample_data")) {
      const std::string file = row["filename"].get<std::string>();
      link(file, file);
    }
  }

  // dataroot/<name> -> the real keyframe's file of the same channel.
  void link(const std::string& name, const std::string& real_name) {
    const auto target = RealKeyframe::dataroot() / real_name;
    const auto path = dataroot_ / name;
    std::filesystem::create_directories(path.parent_path());
    std::error_code ec;
    std::filesystem::remove(path, ec);
    std::filesystem::create_symlink(target, path);
  }

  static OrderedJson egoPose(const std::string& token, std::int64_t ts, double x, double y, double yaw) {
    return {{"token", token},
            {"timestamp", ts},
            {"rotation", {std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2)}},
            {"translation", {x, y, 0.0}}};
  }

  static OrderedJson sampleData(const std::string& token, const std::string& sample, const std::string& calib,
                                std::int64_t ts, bool key, const std::string& channel,
                                const std::string& file, const std::string& prev, const std::string& next) {
    const bool cam = channel.rfind("CAM_", 0) == 0;
    return {{"token", token},
            {"sample_token", sample},
            {"ego_pose_token", token},
            {"calibrated_sensor_token", calib},
            {"timestamp", ts},
            {"fileformat", cam ? "jpg" : "pcd"},
            {"is_key_frame", key},
            {"height", cam ? 900 : 0},
            {"width", cam ? 1600 : 0},
            {"filename", file},
            {"prev", prev},
            {"next", next}};
  }

  void addScene(FixtureTables& t, const FixtureScene& s) {
    const std::string log = fixtureToken(s.name + "/log"), scene = sceneToken(s.name);
    t["log"].push_back({{"token", log},
                        {"logfile", "fixture-" + s.name},
                        {"vehicle", "n000"},
                        {"date_captured", "2018-08-01"},
                        {"location", s.location}});
    const std::size_t n = s.samples.size();
    t["scene"].push_back({{"token", scene},
                          {"log_token", log},
                          {"nbr_samples", n},
                          {"first_sample_token", n ? sampleToken(s.name, 0) : ""},
                          {"last_sample_token", n ? sampleToken(s.name, n - 1) : ""},
                          {"name", s.name},
                          {"description", "generated by the lcpr test fixture"}});
    for (std::size_t i = 0; i < n; ++i)
      t["sample"].push_back({{"token", sampleToken(s.name, i)},
                             {"timestamp", s.samples[i].timestamp},
                             {"prev", i ? sampleToken(s.name, i - 1) : ""},
                             {"next", i + 1 < n ? sampleToken(s.name, i + 1) : ""},
                             {"scene_token", scene}});
    const auto chans = channels();
    for (std::size_t slot = 0; slot < chans.size(); ++slot) addChannel(t, s, chans[slot], slot);
  }

  // One channel's sample_data chain over a scene: key frames at the samples, sweeps between.
  void addChannel(FixtureTables& t, const FixtureScene& s, const std::string& channel, std::size_t slot) {
    const std::string calib =
        channel == "RADAR_FRONT" ? fixtureToken("cs/RADAR_FRONT") : realCalibToken(t, channel);
    const std::string real_file = channel == "RADAR_FRONT"
                                      ? std::string()
                                      : RealKeyframe::sampleData(channel)["filename"].get<std::string>();
    struct Row {
      std::string token;
      std::size_t sample;
      bool key;
      std::int64_t ts;
    };
    std::vector<Row> rows;
    for (std::size_t i = 0; i < s.samples.size(); ++i) {
      const std::int64_t ts = s.samples[i].timestamp + channelOffset(slot);
      rows.push_back({sampleDataToken(s.name, i, channel), i, true, ts});
      if (i + 1 < s.samples.size() && channel != "RADAR_FRONT")
        for (int k = 1; k <= kSweepsPerGap; ++k)
          rows.push_back(
              {fixtureToken(s.name + "/sweep/" + std::to_string(i) + "/" + channel + "/" + std::to_string(k)),
               i, false, ts + k * 100000});
    }
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const Row& row = rows[r];
      const FixturePose& p = s.samples[row.sample];
      std::string file =
          row.key ? keyFrameFile(s.name, row.sample, channel)
                  : "sweeps/" + channel + "/" + row.token + (channel == "LIDAR_TOP" ? ".pcd.bin" : ".jpg");
      if (row.key && !real_file.empty()) link(file, real_file);
      t["sample_data"].push_back(sampleData(row.token, sampleToken(s.name, row.sample), calib, row.ts,
                                            row.key, channel, file, r ? rows[r - 1].token : "",
                                            r + 1 < rows.size() ? rows[r + 1].token : ""));
      // Key frames: the sample's pose moved 1 mm per channel slot (so each camera's own pose is
      // recognisable); sweeps: 1 km off.
      const double off = row.key ? 0.001 * static_cast<double>(slot) : 1000.0;
      t["ego_pose"].push_back(egoPose(row.token, row.ts, p.x + off, p.y, p.yaw));
    }
  }

  std::filesystem::path dataroot_;
};

}  // namespace lcpr::test
