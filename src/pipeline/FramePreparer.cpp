#include "pipeline/FramePreparer.hpp"

namespace lcpr {

FramePreparer::FramePreparer(const FramePreparerSettings& settings)
    : settings_(settings), loader_(settings.loader), projection_(settings.range) {}

PreparedFrame FramePreparer::prepare(const SampleRecord& sample, const FrameTransforms& transforms) const {
  return prepare(loader_.load(sample), transforms);
}

PreparedFrame FramePreparer::prepare(Frame frame, const FrameTransforms& transforms) const {
  if (transforms.frame) transforms.frame(frame);
  PreparedFrame out;
  out.token = frame.token;
  RangeProjectionResult projected = projection_.project(frame.lidar);
  out.range = std::move(projected.image);
  out.dropped_non_finite = projected.dropped_non_finite;
  if (transforms.range) transforms.range(out.range);
  out.cameras = std::move(frame.cameras);
  out.substituted = frame.lidar_substituted;
  for (bool s : frame.camera_substituted) out.substituted = out.substituted || s;
  return out;
}

}  // namespace lcpr
