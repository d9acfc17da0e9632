#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/CameraOrder.hpp"
#include "data/CalibratedSensor.hpp"
#include "data/JsonTableReader.hpp"
#include "data/NuScenesDataset.hpp"
#include "data/NuScenesOptions.hpp"
#include "data/SampleRecord.hpp"

namespace lcpr {

/// Reads the tables of one version folder (e.g. v1.0-trainval) for NuScenesDataset::load, in an
/// order that keeps memory bounded: the small tables first (sensor, calibrated_sensor, log, scene,
/// sample), the `next` chains, then sample_data streamed keeping only the wanted key frames, then
/// ego_pose streamed keeping only the poses those key frames reference.
class NuScenesVersionReader {
 public:
  /// Sensor slots of a sample: 0 = LIDAR_TOP, 1 + i = kCameraChannels[i].
  static constexpr std::size_t kSlots = 1 + kNumCameras;

  NuScenesVersionReader(const NuScenesOptions& options, std::string version);

  /// Reads the version and appends its kept scenes and samples to `out`.
  void readInto(NuScenesDataset& out);

 private:
  struct SceneRow {
    std::string token, name, log_token, first, last;
    std::int64_t nbr_samples = 0;
    std::size_t row = 0;
    std::string logfile, location;
    std::string description;  ///< the scene's free-text description ("" if the row has none)
    bool wanted = false;
    std::vector<std::uint32_t> chain;  ///< its samples along `next` (wanted scenes only)
  };
  struct SampleRow {
    std::string token, next, scene_token;
    std::int64_t timestamp = 0;
    std::size_t row = 0;
    std::int32_t scene = -1;  ///< the scene whose chain reached it
    std::int32_t kept = -1;   ///< index among the kept samples of this version
  };
  struct CalibRow {
    CalibratedSensor sensor;
    int slot = -1;  ///< sensor slot of its channel, -1 for channels not used (radars)
    std::string channel;
  };
  struct EgoRef {
    std::uint32_t kept;
    std::uint32_t slot;
    std::int64_t next;  ///< next reference to the same ego_pose token, -1 at the end
  };

  std::filesystem::path table(const char* name) const;
  std::string display(const char* name) const;
  std::string rowWhere(const char* table, std::size_t row, const std::string& token) const;

  void forEach(const char* name, const JsonTableReader::RowCallback& on_row) const;
  void readSensors();
  void readCalibratedSensors();
  void readLogs();
  void readScenes();
  void readSamples();
  void walkScenes();
  void walkScene(std::size_t scene_index);
  void readSampleData();
  void readEgoPoses();
  void assemble(NuScenesDataset& out);
  SensorRecord& sensor(std::size_t kept, std::size_t slot);

  const NuScenesOptions& options_;
  std::string version_;
  std::filesystem::path folder_;

  std::unordered_map<std::string, std::pair<std::string, std::string>>
      sensors_;  ///< token -> channel, modality
  std::unordered_map<std::string, CalibRow> calibs_;
  std::unordered_map<std::string, std::pair<std::string, std::string>> logs_;  ///< token -> logfile, location
  std::vector<SceneRow> scenes_;
  std::unordered_map<std::string, std::uint32_t> scene_index_;
  std::vector<SampleRow> samples_;
  std::unordered_map<std::string, std::uint32_t> sample_index_;
  std::vector<std::uint32_t> kept_;  ///< sample row of each kept sample, in walk order
  NuScenesDataset* out_ = nullptr;   ///< the kept samples are out_->samples[base_ + kept]
  std::size_t base_ = 0;
  std::vector<std::uint8_t> has_pose_;  ///< per kept sample: bit `slot` set once its ego pose is read
  std::unordered_map<std::string, std::int64_t> ego_refs_head_;
  std::vector<EgoRef> ego_refs_;
};

}  // namespace lcpr
