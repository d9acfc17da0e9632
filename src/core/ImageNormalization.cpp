#include "core/ImageNormalization.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/Error.hpp"

namespace lcpr {

void ImageNormalization::validate() const {
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(mean[c]) || !std::isfinite(std[c]) || !(std[c] > 0))
      throw Error("image normalisation: mean must be finite and std finite and > 0 (channel " +
                  std::to_string(c) + ")");
}

namespace {

/// Each channel's float32 result for each of the 256 u8 values (ToTensor divides by 255,
/// Normalize subtracts the mean and divides by the std, each rounded to float32).
struct NormalizationTable {
  float lut[3][256];
  NormalizationTable(const ImageU8& image, const ImageNormalization& norm) {
    if (image.channels != 3)
      throw Error("normalizeImage: expected an RGB image, got " + std::to_string(image.channels) +
                  " channels");
    norm.validate();
    for (int c = 0; c < 3; ++c)
      for (int v = 0; v < 256; ++v) lut[c][v] = (static_cast<float>(v) / 255.0f - norm.mean[c]) / norm.std[c];
  }
};

}  // namespace

void normalizeImage(const ImageU8& image, float* out, const ImageNormalization& norm) {
  const NormalizationTable t(image, norm);
  const std::size_t plane = static_cast<std::size_t>(image.height) * image.width;
  const std::uint8_t* px = image.data.data();
  float* r = out;
  float* g = out + plane;
  float* b = out + 2 * plane;
  for (std::size_t i = 0; i < plane; ++i) {
    r[i] = t.lut[0][px[3 * i]];
    g[i] = t.lut[1][px[3 * i + 1]];
    b[i] = t.lut[2][px[3 * i + 2]];
  }
}

void normalizeImageInterleaved(const ImageU8& image, float* out, const ImageNormalization& norm) {
  const NormalizationTable t(image, norm);
  const std::size_t plane = static_cast<std::size_t>(image.height) * image.width;
  const std::uint8_t* px = image.data.data();
  for (std::size_t i = 0; i < plane; ++i) {
    out[3 * i] = t.lut[0][px[3 * i]];
    out[3 * i + 1] = t.lut[1][px[3 * i + 1]];
    out[3 * i + 2] = t.lut[2][px[3 * i + 2]];
  }
}

}  // namespace lcpr
