#include "data/NuScenesVersionReader.hpp"

#include <algorithm>
#include <cmath>

#include "core/Error.hpp"
#include "data/JsonTableReader.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;

int slotOfChannel(const std::string& channel) {
  if (channel == kLidarChannel) return 0;
  const int cam = cameraIndex(channel);
  return cam < 0 ? -1 : 1 + cam;
}

std::string slotChannel(std::size_t slot) {
  return std::string(slot == 0 ? kLidarChannel : kCameraChannels[slot - 1]);
}

// A rotation as stored: a unit quaternion w, x, y, z.
Pose readPose(const JsonRow& row) {
  Pose p;
  p.translation = row.numbers<3>("translation");
  p.rotation = row.numbers<4>("rotation");
  const double norm = std::sqrt(p.rotation[0] * p.rotation[0] + p.rotation[1] * p.rotation[1] +
                                p.rotation[2] * p.rotation[2] + p.rotation[3] * p.rotation[3]);
  if (std::abs(norm - 1.0) > 1e-3)
    row.fail("field 'rotation' is not a unit quaternion (norm " + std::to_string(norm) + ")");
  return p;
}

template <typename Map>
void insertUnique(Map& map, const std::string& token, typename Map::mapped_type value, const JsonRow& row) {
  if (!map.emplace(token, std::move(value)).second) row.fail("token appears twice in the table");
}

// sample_data.filename, e.g. "samples/CAM_FRONT/n015-...jpg": a table from a stranger must not
// make lcpr open files outside the dataroot (an absolute path, "..", or a device like /dev/zero,
// which would be read forever).
const std::string& relativeFilename(const JsonRow& row) {
  const std::string& name = row.string("filename");
  const fs::path p(name);
  bool inside = !name.empty() && p.is_relative() && name.find('\0') == std::string::npos;
  for (const fs::path& part : p) inside = inside && part != "..";
  if (!inside) row.fail("field 'filename' must be a relative path inside the dataroot, not '" + name + "'");
  return name;
}

// Image width / height of a sample_data row: 0 (LiDAR) up to what a JPEG can hold.
int imageSide(const JsonRow& row, const char* key) {
  if (!row.has(key)) return 0;
  const std::int64_t v = row.integer(key);
  if (v < 0 || v > 65535)
    row.fail("field '" + std::string(key) + "' is " + std::to_string(v) + ", not 0..65535");
  return static_cast<int>(v);
}

void checkFile(const SampleRecord& rec, const SensorRecord& s) {
  std::error_code ec;
  if (!fs::is_regular_file(s.path, ec))
    throw Error::at(s.path, "sensor file of sample " + rec.token + " (" + s.channel + ") is missing");
}

void checkFiles(const SampleRecord& rec) {
  checkFile(rec, rec.lidar);
  for (const SensorRecord& cam : rec.cameras) checkFile(rec, cam);
}

}  // namespace

NuScenesVersionReader::NuScenesVersionReader(const NuScenesOptions& options, std::string version)
    : options_(options), version_(std::move(version)), folder_(options.dataroot / version_) {}

fs::path NuScenesVersionReader::table(const char* name) const {
  return folder_ / (std::string(name) + ".json");
}

std::string NuScenesVersionReader::display(const char* name) const {
  return table(name).string();
}

std::string NuScenesVersionReader::rowWhere(const char* name, std::size_t row,
                                            const std::string& token) const {
  return display(name) + ": row " + std::to_string(row) + " (token " + token + ")";
}

void NuScenesVersionReader::forEach(const char* name, const JsonTableReader::RowCallback& on_row) const {
  JsonTableReader::forEachRow(table(name), on_row);
}

void NuScenesVersionReader::readInto(NuScenesDataset& out) {
  out_ = &out;
  base_ = out.samples.size();
  std::error_code ec;
  if (!fs::is_directory(folder_, ec)) throw Error::at(folder_.string(), "table folder is missing");
  readSensors();
  readCalibratedSensors();
  readLogs();
  readScenes();
  readSamples();
  walkScenes();
  readSampleData();
  readEgoPoses();
  assemble(out);
}

void NuScenesVersionReader::readSensors() {
  forEach("sensor", [&](const JsonRow& row) {
    insertUnique(sensors_, row.string("token"), {row.string("channel"), row.string("modality")}, row);
  });
}

void NuScenesVersionReader::readCalibratedSensors() {
  forEach("calibrated_sensor", [&](const JsonRow& row) {
    CalibRow c;
    c.sensor.token = row.string("token");
    c.sensor.sensor_token = row.string("sensor_token");
    const auto s = sensors_.find(c.sensor.sensor_token);
    if (s == sensors_.end())
      row.fail("sensor_token '" + c.sensor.sensor_token + "' is not in " + display("sensor"));
    c.channel = s->second.first;
    c.slot = slotOfChannel(c.channel);
    c.sensor.sensor_to_ego = readPose(row);
    const bool camera = c.slot >= 1;
    const std::vector<double> k = row.matrix("camera_intrinsic", 3, 3, !camera);
    c.sensor.has_intrinsic = !k.empty();
    std::copy(k.begin(), k.end(), c.sensor.intrinsic.begin());
    const std::string token = c.sensor.token;
    insertUnique(calibs_, token, std::move(c), row);
  });
}

void NuScenesVersionReader::readLogs() {
  forEach("log", [&](const JsonRow& row) {
    insertUnique(logs_, row.string("token"), {row.string("logfile"), row.string("location")}, row);
  });
}

void NuScenesVersionReader::readScenes() {
  forEach("scene", [&](const JsonRow& row) {
    SceneRow s;
    s.token = row.string("token");
    s.name = row.string("name");
    s.log_token = row.string("log_token");
    s.first = row.string("first_sample_token");
    s.last = row.string("last_sample_token");
    s.nbr_samples = row.integer("nbr_samples");
    if (row.has("description")) s.description = row.string("description");
    s.row = row.index();
    const auto log = logs_.find(s.log_token);
    if (log == logs_.end()) row.fail("log_token '" + s.log_token + "' is not in " + display("log"));
    s.logfile = log->second.first;
    s.location = log->second.second;
    const auto& want = options_.locations;
    s.wanted = want.empty() || std::find(want.begin(), want.end(), s.location) != want.end();
    insertUnique(scene_index_, s.token, static_cast<std::uint32_t>(scenes_.size()), row);
    scenes_.push_back(std::move(s));
  });
}

void NuScenesVersionReader::readSamples() {
  forEach("sample", [&](const JsonRow& row) {
    SampleRow s;
    s.token = row.string("token");
    s.timestamp = row.integer("timestamp");
    s.next = row.string("next");
    s.scene_token = row.string("scene_token");
    s.row = row.index();
    if (!scene_index_.count(s.scene_token))
      row.fail("scene_token '" + s.scene_token + "' is not in " + display("scene"));
    insertUnique(sample_index_, s.token, static_cast<std::uint32_t>(samples_.size()), row);
    samples_.push_back(std::move(s));
  });
}

void NuScenesVersionReader::walkScenes() {
  for (std::size_t i = 0; i < scenes_.size(); ++i) walkScene(i);
  for (const SceneRow& scene : scenes_) {
    if (!scene.wanted) continue;
    for (std::uint32_t s : scene.chain) {
      samples_[s].kept = static_cast<std::int32_t>(kept_.size());
      kept_.push_back(s);
    }
  }
  // Records are filled in place, table by table: no second copy of the key frames.
  out_->samples.resize(base_ + kept_.size());
  has_pose_.assign(kept_.size(), 0);
}

// scene.first_sample_token along `next` (reference tools/gen_info.py get_location_sample_tokens).
void NuScenesVersionReader::walkScene(std::size_t scene_index) {
  SceneRow& scene = scenes_[scene_index];
  const std::string where = rowWhere("scene", scene.row, scene.token);
  auto it = sample_index_.find(scene.first);
  if (it == sample_index_.end())
    throw Error(where + ": first_sample_token '" + scene.first + "' is not in " + display("sample"));
  std::int64_t count = 0;
  std::uint32_t last = it->second;
  for (;;) {
    SampleRow& s = samples_[it->second];
    const std::string swhere = rowWhere("sample", s.row, s.token);
    if (s.scene == static_cast<std::int32_t>(scene_index))
      throw Error(where + ": the next chain of " + scene.name + " loops back to sample " + s.token +
                  " after " + std::to_string(count) + " samples");
    if (s.scene >= 0)
      throw Error(swhere + ": on the next chains of both " + scenes_[static_cast<std::size_t>(s.scene)].name +
                  " and " + scene.name);
    if (s.scene_token != scene.token)
      throw Error(swhere + ": reached along the next chain of " + scene.name + " (scene " + scene.token +
                  ") but its scene_token is " + s.scene_token);
    s.scene = static_cast<std::int32_t>(scene_index);
    ++count;
    last = it->second;
    if (scene.wanted) scene.chain.push_back(it->second);
    if (s.next.empty()) break;
    it = sample_index_.find(s.next);
    if (it == sample_index_.end())
      throw Error(swhere + ": next '" + s.next + "' is not in " + display("sample") + " (the chain of " +
                  scene.name + " breaks)");
  }
  if (samples_[last].token != scene.last)
    throw Error(where + ": the next chain of " + scene.name + " ends at sample " + samples_[last].token +
                ", not at last_sample_token " + scene.last);
  if (count != scene.nbr_samples)
    throw Error(where + ": nbr_samples is " + std::to_string(scene.nbr_samples) + " but the next chain of " +
                scene.name + " has " + std::to_string(count) + " samples");
}

void NuScenesVersionReader::readSampleData() {
  forEach("sample_data", [&](const JsonRow& row) {
    const std::string& sample_token = row.string("sample_token");
    const auto sample = sample_index_.find(sample_token);
    if (sample == sample_index_.end())
      row.fail("sample_token '" + sample_token + "' is not in " + display("sample"));
    const std::string& cs_token = row.string("calibrated_sensor_token");
    const auto cs = calibs_.find(cs_token);
    if (cs == calibs_.end())
      row.fail("calibrated_sensor_token '" + cs_token + "' is not in " + display("calibrated_sensor"));
    if (!row.boolean("is_key_frame") || cs->second.slot < 0) return;
    const std::int32_t kept = samples_[sample->second].kept;
    if (kept < 0) return;
    SensorRecord& f = sensor(static_cast<std::size_t>(kept), static_cast<std::size_t>(cs->second.slot));
    if (!f.sample_data_token.empty())
      row.fail("sample " + sample_token + " already has a " + cs->second.channel +
               " key frame (sample_data " + f.sample_data_token + ")");
    f.channel = cs->second.channel;
    f.sample_data_token = row.string("token");
    f.path = (options_.dataroot / relativeFilename(row)).string();
    f.timestamp = row.integer("timestamp");
    f.width = imageSide(row, "width");
    f.height = imageSide(row, "height");
    f.calibration = cs->second.sensor;
    auto head = ego_refs_head_.try_emplace(row.string("ego_pose_token"), -1).first;
    ego_refs_.push_back(
        {static_cast<std::uint32_t>(kept), static_cast<std::uint32_t>(cs->second.slot), head->second});
    head->second = static_cast<std::int64_t>(ego_refs_.size() - 1);
  });

  for (std::size_t k = 0; k < kept_.size(); ++k) {
    for (std::size_t slot = 0; slot < kSlots; ++slot) {
      if (!sensor(k, slot).sample_data_token.empty()) continue;
      const SampleRow& s = samples_[kept_[k]];
      throw Error(display("sample_data") + ": sample " + s.token + " (" +
                  scenes_[static_cast<std::size_t>(s.scene)].name + ") has no " + slotChannel(slot) +
                  " key frame");
    }
  }
}

void NuScenesVersionReader::readEgoPoses() {
  forEach("ego_pose", [&](const JsonRow& row) {
    const auto head = ego_refs_head_.find(row.string("token"));
    if (head == ego_refs_head_.end()) return;
    const Pose pose = readPose(row);
    for (std::int64_t r = head->second; r >= 0; r = ego_refs_[static_cast<std::size_t>(r)].next) {
      const EgoRef& ref = ego_refs_[static_cast<std::size_t>(r)];
      const auto bit = static_cast<std::uint8_t>(1u << ref.slot);
      if (has_pose_[ref.kept] & bit) row.fail("token appears twice in the table");
      has_pose_[ref.kept] |= bit;
      sensor(ref.kept, ref.slot).ego_pose = pose;
    }
  });

  // Every key frame kept has exactly one ego_pose_token; report the first that found no row.
  for (const auto& [token, head] : ego_refs_head_) {
    for (std::int64_t r = head; r >= 0; r = ego_refs_[static_cast<std::size_t>(r)].next) {
      const EgoRef& ref = ego_refs_[static_cast<std::size_t>(r)];
      if (has_pose_[ref.kept] & (1u << ref.slot)) continue;
      throw Error(display("sample_data") + ": sample_data " + sensor(ref.kept, ref.slot).sample_data_token +
                  " (sample " + samples_[kept_[ref.kept]].token + ", " + slotChannel(ref.slot) +
                  "): ego_pose_token '" + token + "' is not in " + display("ego_pose"));
    }
  }
}

SensorRecord& NuScenesVersionReader::sensor(std::size_t kept, std::size_t slot) {
  SampleRecord& rec = out_->samples[base_ + kept];
  return slot == 0 ? rec.lidar : rec.cameras[slot - 1];
}

void NuScenesVersionReader::assemble(NuScenesDataset& out) {
  std::unordered_map<std::string, std::int64_t>().swap(ego_refs_head_);
  std::vector<EgoRef>().swap(ego_refs_);
  for (const SceneRow& scene : scenes_) {
    if (!scene.wanted) continue;
    out.scenes.push_back({scene.token, scene.name, scene.log_token, scene.logfile, scene.location, version_,
                          base_ + static_cast<std::size_t>(samples_[scene.chain.front()].kept),
                          scene.chain.size(), scene.description});
    for (std::uint32_t s : scene.chain) {
      const SampleRow& row = samples_[s];
      SampleRecord& rec = out.samples[base_ + static_cast<std::size_t>(row.kept)];
      rec.token = row.token;
      rec.scene_token = scene.token;
      rec.scene_name = scene.name;
      rec.location = scene.location;
      rec.version = version_;
      rec.timestamp = row.timestamp;
      rec.ego_pose = rec.lidar.ego_pose;
      rec.x = rec.ego_pose.translation[0];
      rec.y = rec.ego_pose.translation[1];
      rec.yaw = rec.ego_pose.yaw();
      if (options_.require_files) checkFiles(rec);
    }
  }
}

}  // namespace lcpr
