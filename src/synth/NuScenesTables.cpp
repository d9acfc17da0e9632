#include "synth/NuScenesTables.hpp"

#include <nlohmann/json.hpp>

#include "data/FileBytes.hpp"
#include "synth/SensorRig.hpp"
#include "synth/SynthNaming.hpp"

namespace lcpr::synth {
namespace {

using Row = nlohmann::ordered_json;

// A table as the released files have it: "[", the rows at indent 0 joined by ",\n", "]".
class TableText {
 public:
  void add(const Row& row) {
    text_ += text_.empty() ? "[\n" : ",\n";
    text_ += row.dump(0);
  }
  std::string finish() const { return text_.empty() ? "[]\n" : text_ + "\n]\n"; }

 private:
  std::string text_;
};

Row poseRow(const std::string& token, std::int64_t timestamp, const Pose& p) {
  Row r;
  r["token"] = token;
  r["timestamp"] = timestamp;
  r["rotation"] = {p.rotation[0], p.rotation[1], p.rotation[2], p.rotation[3]};
  r["translation"] = {p.translation[0], p.translation[1], p.translation[2]};
  return r;
}

struct Tables {
  TableText scene, log, sample, sample_data, ego_pose, calibrated_sensor, sensor, map;
};

void calibrationRows(const SynthPlan& plan, const SynthLog& log, Tables& t) {
  const SensorRig rig = SensorRig::make(plan.width, plan.height, log.vehicle_seed);
  for (int c = 0; c < SynthNaming::kChannels; ++c) {
    const bool lidar = c == SynthNaming::kLidar;
    const Pose& p = lidar ? rig.lidar_to_ego : rig.cameras[c].to_ego;
    Row r;
    r["token"] = SynthNaming::calibratedSensorToken(plan.seed, log.location, log.index, c);
    r["sensor_token"] = SynthNaming::sensorToken(c);
    r["translation"] = {p.translation[0], p.translation[1], p.translation[2]};
    r["rotation"] = {p.rotation[0], p.rotation[1], p.rotation[2], p.rotation[3]};
    if (lidar) {
      r["camera_intrinsic"] = Row::array();
    } else {
      Row k = Row::array();
      for (const auto& row : rig.cameras[c].intrinsic()) k.push_back({row[0], row[1], row[2]});
      r["camera_intrinsic"] = k;
    }
    t.calibrated_sensor.add(r);
  }
}

void sampleDataRows(const SynthPlan& plan, const SynthLog& log, int q, int f, Tables& t) {
  const SynthScene& scene = log.scenes[q];
  const SynthFrame& fr = scene.frames[f];
  const int n = static_cast<int>(scene.frames.size());
  const std::uint64_t seed = plan.seed;
  const int L = log.location, K = log.index;
  for (int c = 0; c < SynthNaming::kChannels; ++c) {
    const bool lidar = c == SynthNaming::kLidar;
    const std::int64_t ts = lidar ? fr.timestamp : fr.camera_timestamps[c];
    const std::string token = SynthNaming::sampleDataToken(seed, L, K, q, f, c);
    Row r;
    r["token"] = token;
    r["sample_token"] = SynthNaming::sampleToken(seed, L, K, q, f);
    r["ego_pose_token"] = token;
    r["calibrated_sensor_token"] = SynthNaming::calibratedSensorToken(seed, L, K, c);
    r["timestamp"] = ts;
    r["fileformat"] = lidar ? "pcd" : "jpg";
    r["is_key_frame"] = true;
    r["height"] = lidar ? 0 : plan.height;
    r["width"] = lidar ? 0 : plan.width;
    r["filename"] = SynthNaming::sampleFile(log.logfile, c, ts);
    r["prev"] = f > 0 ? SynthNaming::sampleDataToken(seed, L, K, q, f - 1, c) : "";
    r["next"] = f + 1 < n ? SynthNaming::sampleDataToken(seed, L, K, q, f + 1, c) : "";
    t.sample_data.add(r);
    t.ego_pose.add(poseRow(token, ts, lidar ? fr.ego : fr.camera_ego[c]));
  }
}

void logRows(const SynthPlan& plan, const SynthLocation& loc, const SynthLog& log, Tables& t) {
  const std::uint64_t seed = plan.seed;
  const int L = log.location, K = log.index;
  Row lr;
  lr["token"] = SynthNaming::logToken(seed, L, K);
  lr["logfile"] = log.logfile;
  lr["vehicle"] = log.vehicle;
  lr["date_captured"] = log.date;
  lr["location"] = loc.name;
  t.log.add(lr);
  calibrationRows(plan, log, t);
  for (int q = 0; q < static_cast<int>(log.scenes.size()); ++q) {
    const SynthScene& scene = log.scenes[q];
    const int n = static_cast<int>(scene.frames.size());
    Row sr;
    sr["token"] = SynthNaming::sceneToken(seed, L, K, q);
    sr["log_token"] = SynthNaming::logToken(seed, L, K);
    sr["nbr_samples"] = n;
    sr["first_sample_token"] = SynthNaming::sampleToken(seed, L, K, q, 0);
    sr["last_sample_token"] = SynthNaming::sampleToken(seed, L, K, q, n - 1);
    sr["name"] = scene.name;
    sr["description"] = scene.description;
    t.scene.add(sr);
    for (int f = 0; f < n; ++f) {
      Row r;
      r["token"] = SynthNaming::sampleToken(seed, L, K, q, f);
      r["timestamp"] = scene.frames[f].timestamp;
      r["prev"] = f > 0 ? SynthNaming::sampleToken(seed, L, K, q, f - 1) : "";
      r["next"] = f + 1 < n ? SynthNaming::sampleToken(seed, L, K, q, f + 1) : "";
      r["scene_token"] = SynthNaming::sceneToken(seed, L, K, q);
      t.sample.add(r);
      sampleDataRows(plan, log, q, f, t);
    }
  }
}

}  // namespace

void NuScenesTables::write(const SynthPlan& plan, const std::filesystem::path& dataroot,
                           const std::string& version) {
  Tables t;
  for (int c = 0; c < SynthNaming::kChannels; ++c) {
    Row r;
    r["token"] = SynthNaming::sensorToken(c);
    r["channel"] = std::string(SynthNaming::channel(c));
    r["modality"] = c == SynthNaming::kLidar ? "lidar" : "camera";
    t.sensor.add(r);
  }
  for (int li = 0; li < static_cast<int>(plan.locations.size()); ++li) {
    const SynthLocation& loc = plan.locations[li];
    Row log_tokens = Row::array();
    for (const SynthLog& log : loc.logs) {
      logRows(plan, loc, log, t);
      log_tokens.push_back(SynthNaming::logToken(plan.seed, li, log.index));
    }
    Row m;
    m["category"] = "semantic_prior";
    m["token"] = SynthNaming::mapToken(plan.seed, li);
    m["filename"] = SynthNaming::mapFile(plan.seed, li);
    m["log_tokens"] = log_tokens;
    t.map.add(m);
  }
  const std::filesystem::path dir = dataroot / version;
  const TableText empty;
  const std::pair<const char*, const TableText*> files[] = {{"attribute.json", &empty},
                                                            {"calibrated_sensor.json", &t.calibrated_sensor},
                                                            {"category.json", &empty},
                                                            {"ego_pose.json", &t.ego_pose},
                                                            {"instance.json", &empty},
                                                            {"log.json", &t.log},
                                                            {"map.json", &t.map},
                                                            {"sample.json", &t.sample},
                                                            {"sample_annotation.json", &empty},
                                                            {"sample_data.json", &t.sample_data},
                                                            {"scene.json", &t.scene},
                                                            {"sensor.json", &t.sensor},
                                                            {"visibility.json", &empty}};
  for (const auto& [name, table] : files) writeFileAtomic(dir / name, table->finish());
}

}  // namespace lcpr::synth
