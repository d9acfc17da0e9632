#pragma once
// Torch-free hooks through which experiments change a frame on its way to the network.
#include <functional>

#include "core/RangeImage.hpp"
#include "data/Frame.hpp"

namespace lcpr {

/// Optional changes applied to every frame a pipeline describes (the paper's robustness
/// experiments; docs/PROTOCOL.md "Evaluation"). Both run on the loader threads, so they must be
/// thread-safe (pure functions of their argument and captured constants).
struct FrameTransforms {
  /// After loading, before the range projection: e.g. black out a camera, scale brightness,
  /// roll the cameras and rotate the sweep about z (yaw experiment).
  std::function<void(Frame&)> frame;
  /// After the range projection: e.g. occlude a quarter of the range image.
  std::function<void(RangeImage&)> range;

  bool empty() const { return !frame && !range; }
};

}  // namespace lcpr
