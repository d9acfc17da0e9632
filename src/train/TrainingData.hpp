#pragma once
// Torch-free.
#include <filesystem>
#include <string>
#include <vector>

#include "core/PlaceXY.hpp"
#include "data/NuScenesDataset.hpp"
#include "data/SplitsFile.hpp"

namespace lcpr {

/// The samples of one training run: a splits file (`lcpr prepare`) joined with the records of
/// its dataroot. Positions are those the protocol uses: float32-rounded when the splits were
/// made with the reference's float32 arrays.
struct TrainingData {
  NuScenesDataset dataset;  ///< owns the records the pointers below point to
  SplitsFile splits;
  std::vector<const SampleRecord*> database, train, validation;  ///< by role, in splits order
  std::vector<PlaceXY> database_xy, train_xy, validation_xy;     ///< their positions, metres
  std::string digest;  ///< FNV-1a 64 (hex) of the roles and tokens: a checkpoint's splits must match

  TrainingData() = default;
  TrainingData(TrainingData&&) = default;
  TrainingData& operator=(TrainingData&&) = default;
  TrainingData(const TrainingData&) = delete;
  TrainingData& operator=(const TrainingData&) = delete;

  /// Reads the splits file and the dataroot's tables (the splits' versions and location). Throws
  /// lcpr::Error naming the file for a split token the dataroot lacks, or when there is no
  /// database sample or no training query.
  static TrainingData load(const std::filesystem::path& dataroot, const std::filesystem::path& splits);
};

}  // namespace lcpr
