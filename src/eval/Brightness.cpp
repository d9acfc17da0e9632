#include "eval/Brightness.hpp"

#include <array>
#include <cmath>
#include <string>

#include "core/Error.hpp"

namespace lcpr {
namespace {

/// Pillow's ImagingBlend(im1 = black, im2 = image, alpha) for one value, in its float arithmetic
/// (libImaging/Blend.c: alpha is a C float; the interpolation branch truncates, the extrapolation
/// branch clamps).
std::uint8_t blendWithBlack(std::uint8_t v, float alpha) {
  const float t = 0.0f + alpha * static_cast<float>(static_cast<int>(v));
  if (alpha >= 0.0f && alpha <= 1.0f) return static_cast<std::uint8_t>(t);
  if (t <= 0.0f) return 0;
  if (t >= 255.0f) return 255;
  return static_cast<std::uint8_t>(t);
}

}  // namespace

void adjustBrightness(ImageU8& image, double factor) {
  if (!std::isfinite(factor) || factor < 0.0) {
    throw Error("brightness: factor " + std::to_string(factor) + " must be finite and >= 0");
  }
  if (factor == 1.0) return;  // Pillow copies the image unchanged (ImagingBlend, alpha == 1)
  const float alpha = static_cast<float>(factor);
  std::array<std::uint8_t, 256> lut{};
  for (int v = 0; v < 256; ++v)
    lut[static_cast<std::size_t>(v)] = blendWithBlack(static_cast<std::uint8_t>(v), alpha);
  for (std::uint8_t& v : image.data) v = lut[v];
}

}  // namespace lcpr
