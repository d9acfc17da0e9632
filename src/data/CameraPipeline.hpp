#pragma once
#include <array>
#include <filesystem>
#include <string>

#include "core/CameraOrder.hpp"
#include "core/ImageNormalization.hpp"
#include "core/ImageU8.hpp"

namespace lcpr {

/// How the six camera JPEGs of a frame become network input.
struct CameraPipelineSettings {
  int height = 256;  ///< output rows (the reference's 256)
  int width = 704;   ///< output columns (the reference's 704)
  /// 1: decode at full size, then Pillow's bilinear resize: the reference's bytes exactly.
  /// 2, 4 or 8: the fast path: libjpeg-turbo decodes at 1/n in the DCT domain, then the same
  /// resize. Not bit-exact (BENCHMARKS.md gives its pixel difference and speed).
  int jpeg_scale_denom = 1;
  /// false: a missing or unreadable camera file is an lcpr::Error naming the file. true: it
  /// becomes a black image (RGB 0, as the occlusion experiments black out a camera), flagged in
  /// CameraImages::substituted.
  bool substitute_missing = false;
  int threads = 2;                   ///< worker threads over the six cameras; 0 = all hardware threads
  ImageNormalization normalization;  ///< used by the normalised output

  /// Throws lcpr::Error naming the field if a value is out of its domain.
  void validate() const;
};

/// The six cameras of one frame, resized, in kCameraChannels order.
struct CameraImages {
  std::array<ImageU8, kNumCameras> images;                   ///< RGB, height x width x 3
  std::array<bool, kNumCameras> substituted{};               ///< true where a black image replaced the file
  std::array<std::string, kNumCameras> substitution_reason;  ///< the error that caused it, else ""
};

/// JPEG decode (libjpeg-turbo, equal to PIL's decode), Pillow's bilinear resize and, optionally,
/// ImageNet normalisation, for six cameras in parallel.
class CameraPipeline {
 public:
  explicit CameraPipeline(const CameraPipelineSettings& settings = {});

  /// files: the six camera JPEGs in kCameraChannels order. normalized, if not null, receives the
  /// network input 6 x 3 x height x width float32 (camera, channel, row, column).
  CameraImages load(const std::array<std::filesystem::path, kNumCameras>& files,
                    float* normalized = nullptr) const;

  /// One camera: decode and resize (no substitution). Throws lcpr::Error naming the file.
  ImageU8 loadOne(const std::filesystem::path& file) const;

  /// Floats in one normalised camera image: 3 * height * width.
  std::size_t floatsPerCamera() const {
    return 3 * static_cast<std::size_t>(settings_.height) * settings_.width;
  }
  const CameraPipelineSettings& settings() const { return settings_; }

 private:
  CameraPipelineSettings settings_;
};

}  // namespace lcpr
