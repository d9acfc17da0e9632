#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lcpr {

/// An 8-bit image, interleaved (HWC) and row-major: pixel (y, x), channel c is
/// data[(y * width + x) * channels + c]. Camera images are RGB (channels = 3).
struct ImageU8 {
  int height = 0;    ///< rows
  int width = 0;     ///< columns
  int channels = 3;  ///< interleaved channels per pixel
  std::vector<std::uint8_t> data;  ///< height * width * channels bytes

  ImageU8() = default;
  ImageU8(int h, int w, int c = 3, std::uint8_t fill = 0)
      : height(h), width(w), channels(c), data(static_cast<std::size_t>(h) * w * c, fill) {}

  bool empty() const { return data.empty(); }
  std::size_t size() const { return data.size(); }
  std::uint8_t* pixel(int y, int x) { return data.data() + (static_cast<std::size_t>(y) * width + x) * channels; }
  const std::uint8_t* pixel(int y, int x) const {
    return data.data() + (static_cast<std::size_t>(y) * width + x) * channels;
  }
};

}  // namespace lcpr
