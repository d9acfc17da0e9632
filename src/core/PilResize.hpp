#pragma once
#include <cstdint>

#include "core/ImageU8.hpp"

namespace lcpr {

/// Which implementation runs; both give the same bytes (PilResizeTest checks it).
enum class PilResizeKernel {
  kAuto,    ///< AVX2 where the CPU has it, else kScalar
  kScalar,  ///< a line-by-line transcription of Pillow's loops
};

/// Resamples an 8-bit image exactly as Pillow 9.x `Image.resize((width, height), Image.BILINEAR)`
/// does (torchvision's Resize on a PIL image, the reference's camera preprocessing): a triangle
/// filter whose support grows with the downscale factor (antialiasing), normalised coefficients
/// in fixed point (22 fraction bits), a horizontal pass rounded to 8 bits, then a vertical pass.
/// Plain bilinear interpolation (OpenCV, libjpeg scaling) gives different pixels.
///
/// src: H x W x C interleaved, C in 1..4 (C = 3 for RGB, 1 for L); result: height x width x C.
/// A size equal to the input's returns a copy, as Pillow does. Throws lcpr::Error on an empty
/// input or a non-positive size.
ImageU8 pilResizeBilinear(const ImageU8& src, int height, int width,
                          PilResizeKernel kernel = PilResizeKernel::kAuto);

/// The same for pixels in a caller buffer: src_height x src_width x channels bytes, interleaved.
ImageU8 pilResizeBilinear(const std::uint8_t* src, int src_height, int src_width, int channels, int height,
                          int width, PilResizeKernel kernel = PilResizeKernel::kAuto);

}  // namespace lcpr
