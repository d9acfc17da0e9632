#pragma once
// Torch-free, so that the CLI can check --image-size / --range-size before building tensors.
#include <cstdint>
#include <string>

#include "model/ModelConfig.hpp"

namespace lcpr {

/// The network's input sizes and their alignment rule (docs/PROTOCOL.md "Inputs"). After the image
/// stem (stride 4) the six cameras side by side must be exactly as wide as the range image, so:
/// the camera width is a multiple of 32 (whole columns down to layer4, stride 32) and
/// range_width = 6 * image_width / 4. The NetVLAD sample count is then range_width / 8.
/// Heights are free (multiples of 32 and 8 keep every stage whole); the defaults are the paper's.
struct InputResolution {
  int64_t image_height = 256;  ///< camera image rows (pixels)
  int64_t image_width = 704;   ///< camera image columns (pixels)
  int64_t range_height = 32;   ///< range image rows (laser beams)
  int64_t range_width = 1056;  ///< range image columns (azimuth bins over 360 degrees)

  /// Throws lcpr::Error naming the sizes and the rule they break. lcpr-i checks only the image
  /// sizes, lcpr-l only the range image sizes (width a multiple of 8).
  void validate(Variant variant = Variant::Lcpr) const;
  /// The parts of validate(): the camera sizes (nothing for lcpr-l), the range image sizes
  /// (nothing for lcpr-i).
  void validateImage(Variant variant = Variant::Lcpr) const;
  void validateRange(Variant variant = Variant::Lcpr) const;

  /// Samples of each NetVLAD (the width of the layer4 features): range_width / 8 (= image_width * 6 / 32).
  int64_t netvladSamples(Variant variant = Variant::Lcpr) const;
};

/// "HxW" (rows x columns), as the error messages write an input size.
std::string sizeText(int64_t height, int64_t width);

}  // namespace lcpr
