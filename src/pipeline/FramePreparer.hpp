#pragma once
#include "core/RangeProjection.hpp"
#include "data/FrameLoader.hpp"
#include "model/InputResolution.hpp"
#include "pipeline/FrameTransforms.hpp"
#include "pipeline/PreparedFrame.hpp"

namespace lcpr {

/// Settings of the path raw files -> network input.
struct FramePreparerSettings {
  FrameLoaderSettings loader;     ///< camera decode/resize (image size), substitution switches
  RangeProjectionSettings range;  ///< range image size and the reference projection constants

  /// The network input sizes these settings prepare frames at.
  InputResolution resolution() const {
    InputResolution r;
    r.image_height = loader.cameras.height;
    r.image_width = loader.cameras.width;
    r.range_height = range.height;
    r.range_width = range.width;
    return r;
  }
};

/// Loads a sample's files, applies the experiment transforms, projects the sweep. Torch-free and
/// thread-safe (prepare() may run concurrently).
class FramePreparer {
 public:
  explicit FramePreparer(const FramePreparerSettings& settings = {});

  /// Throws lcpr::Error naming the file for unreadable input (unless substitution is enabled).
  PreparedFrame prepare(const SampleRecord& sample, const FrameTransforms& transforms = {}) const;
  /// A frame already in memory (e.g. from loadFiles or from a robot's drivers).
  PreparedFrame prepare(Frame frame, const FrameTransforms& transforms = {}) const;

  const FramePreparerSettings& settings() const { return settings_; }
  const FrameLoader& loader() const { return loader_; }

 private:
  FramePreparerSettings settings_;
  FrameLoader loader_;
  RangeProjection projection_;
};

}  // namespace lcpr
