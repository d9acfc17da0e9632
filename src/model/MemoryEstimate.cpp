#include "model/MemoryEstimate.hpp"

#include <algorithm>
#include <limits>

namespace lcpr {
namespace {

constexpr std::uint64_t kMiB = 1024ull * 1024;

// Measured with the lcpr binary (docs/LIMITS.md): inference 266 MB per frame at 256x704 / 32x1056
// (246 B per camera pixel) over about 320 MB of libraries and weights; training 880 B per camera
// pixel and frame over about 1 GB (weights, gradients, Adam's moments, the descriptor cache
// pass). Rounded up; the LiDAR branch (64 channels at full range resolution) is charged per
// range pixel.
constexpr std::uint64_t kInferenceBase = 384 * kMiB;
constexpr std::uint64_t kInferencePerCameraPixel = 256;
constexpr std::uint64_t kInferencePerRangePixel = 2048;
constexpr std::uint64_t kTrainingBase = 1024 * kMiB;
constexpr std::uint64_t kTrainingPerCameraPixel = 1024;
constexpr std::uint64_t kTrainingPerRangePixel = 8192;

/// base + frames * per-frame, saturating at UINT64_MAX (sizes come from the command line).
std::uint64_t estimate(const InputResolution& r, std::int64_t frames, std::uint64_t base,
                       std::uint64_t camera, std::uint64_t range) {
  const auto mul = [](std::uint64_t a, std::uint64_t b) {
    return b != 0 && a > std::numeric_limits<std::uint64_t>::max() / b
               ? std::numeric_limits<std::uint64_t>::max()
               : a * b;
  };
  const auto add = [](std::uint64_t a, std::uint64_t b) {
    return a > std::numeric_limits<std::uint64_t>::max() - b ? std::numeric_limits<std::uint64_t>::max()
                                                             : a + b;
  };
  const std::uint64_t camera_pixels =
      mul(6, mul(static_cast<std::uint64_t>(std::max<std::int64_t>(0, r.image_height)),
                 static_cast<std::uint64_t>(std::max<std::int64_t>(0, r.image_width))));
  const std::uint64_t range_pixels =
      mul(static_cast<std::uint64_t>(std::max<std::int64_t>(0, r.range_height)),
          static_cast<std::uint64_t>(std::max<std::int64_t>(0, r.range_width)));
  const std::uint64_t frame = add(mul(camera_pixels, camera), mul(range_pixels, range));
  return add(base, mul(frame, static_cast<std::uint64_t>(std::max<std::int64_t>(1, frames))));
}

}  // namespace

std::uint64_t inferenceMemoryBytes(const InputResolution& r, std::int64_t batch) {
  return estimate(r, batch, kInferenceBase, kInferencePerCameraPixel, kInferencePerRangePixel);
}

std::uint64_t trainingMemoryBytes(const InputResolution& r, std::int64_t frames) {
  return estimate(r, frames, kTrainingBase, kTrainingPerCameraPixel, kTrainingPerRangePixel);
}

}  // namespace lcpr
