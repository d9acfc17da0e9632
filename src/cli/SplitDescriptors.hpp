#pragma once
// Descriptors of the samples of one role of a splits file, computed with a model: what `lcpr
// describe --splits`, `lcpr index --checkpoint` and `lcpr query --checkpoint` share.
#include <string>
#include <vector>

#include "cli/ModelLoading.hpp"
#include "core/PlaceXY.hpp"
#include "data/SampleRecord.hpp"
#include "pipeline/DescriptorPipeline.hpp"

namespace lcpr::cli {

struct SplitDescriptors {
  std::vector<SampleRecord> samples;  ///< the samples described, in splits order (failed ones left out)
  std::vector<PlaceXY> xy;            ///< their positions from the splits file, metres
  std::vector<float> descriptors;     ///< samples.size() x dim, float32
  int dim = 256;
  std::vector<FrameFailure>
      failures;  ///< frames that could not be read (skipped; index into the role's samples)
  std::string location;
};

/// The samples of one role of a splits file, in splits order, with their positions.
struct RoleSamples {
  std::vector<SampleRecord> samples;
  std::vector<PlaceXY> xy;  ///< metres, from the splits file
  std::string location;
};

/// Reads `splits`, checks it against the tables under `dataroot` and returns the samples of
/// `role` ("database", "train", "val", "test", "dropped" or "all"); lcpr::Error naming the file
/// for a bad role, a sample missing from the tables or a role with no sample.
RoleSamples readRoleSamples(const std::string& dataroot, const std::string& splits, const std::string& role);

/// The samples of `role` ("database", "train", "val", "test", "dropped" or "all") of `splits`
/// under `dataroot`, described by `model` with the options' sizes, batch and threads. Prints
/// progress unless `quiet`. Unreadable frames are skipped and listed unless options.strict.
SplitDescriptors describeSplit(const LoadedModel& model, const ModelOptions& options,
                               const std::string& dataroot, const std::string& splits,
                               const std::string& role, bool quiet);

}  // namespace lcpr::cli
