#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/ImageU8.hpp"

namespace lcpr {

/// JPEG decode and encode with libjpeg-turbo (TurboJPEG API). Decoding uses the accurate integer
/// DCT and fancy upsampling, as PIL (Pillow's libjpeg) does by default, so decoded pixels equal
/// PIL.Image.open(f).convert('RGB').
struct JpegCodec {
  /// Decodes a JPEG to RGB (channels = 3). `source` names the file in errors. A truncated or
  /// corrupt stream is an error (not a grey-filled image), as in PIL. `scale_denom` in {1, 2, 4, 8}
  /// asks libjpeg-turbo for DCT-domain downscaling (the fast image path); 1 is exact.
  static ImageU8 decode(const std::uint8_t* data, std::size_t size, const std::string& source,
                        int scale_denom = 1);
  static ImageU8 decodeFile(const std::filesystem::path& path, int scale_denom = 1);

  /// Width and height the decode at 1/scale_denom produces (checks the header as decode does:
  /// an image of more than 2 x 89478485 pixels is an error, as in PIL).
  static std::pair<int, int> decodedSize(const std::uint8_t* data, std::size_t size,
                                         const std::string& source, int scale_denom = 1);
  /// decode() into a caller buffer of decodedSize() width * height * 3 bytes (RGB, HWC), for
  /// callers that reuse or do not zero their buffers.
  static void decodeInto(const std::uint8_t* data, std::size_t size, const std::string& source,
                         int scale_denom, std::uint8_t* out);

  /// Width and height from the header only. Throws lcpr::Error if not a JPEG.
  static std::pair<int, int> readSize(const std::uint8_t* data, std::size_t size, const std::string& source);

  /// Encodes RGB (channels = 3) or greyscale (channels = 1) at quality 1..100, 4:2:0 chroma.
  static std::vector<std::uint8_t> encode(const ImageU8& image, int quality = 90);
};

}  // namespace lcpr
