#pragma once
#include <array>

#include "core/ImageU8.hpp"

namespace lcpr {

/// Per-channel normalisation of camera images; the defaults are ImageNet's, as the reference's
/// torchvision Normalize uses them.
struct ImageNormalization {
  std::array<float, 3> mean{0.485f, 0.456f, 0.406f};  ///< subtracted after scaling to [0, 1], R G B
  std::array<float, 3> std{0.229f, 0.224f, 0.225f};   ///< divided by afterwards, R G B

  /// Throws lcpr::Error if a value is not finite or a std is not positive.
  void validate() const;
};

/// An RGB image (H x W x 3, u8) as the network's input: out[c * H * W + y * W + x] =
/// (v / 255 - mean[c]) / std[c] in float32, the same roundings as torchvision's ToTensor then
/// Normalize (true divisions, no reciprocals), so the floats equal the reference's bit for bit.
/// out: 3 * H * W floats (CHW), written, never read. Throws lcpr::Error unless channels == 3.
void normalizeImage(const ImageU8& image, float* out, const ImageNormalization& norm = {});
/// The same values in the image's own order: out[(y * W + x) * 3 + c] (HWC, i.e. a channels-last
/// map), 3 * H * W floats. Sequential in both arrays, so cheaper than the planar write.
void normalizeImageInterleaved(const ImageU8& image, float* out, const ImageNormalization& norm = {});

}  // namespace lcpr
