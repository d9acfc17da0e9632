// libFuzzer target: JPEG decoding (JpegCodec, libjpeg-turbo's TurboJPEG API) on arbitrary bytes.
// The first byte picks the DCT scale (1, 2, 4 or 8, as the fast camera path uses); the rest is
// the file. libjpeg-turbo itself is Debian's uninstrumented build, so coverage guidance reaches
// our wrapper only; ASan still sees every write into the buffers we allocate and hand to it.
#include <cstddef>
#include <cstdint>

#include "core/Error.hpp"
#include "data/JpegCodec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int scale = 1 << (data[0] & 3);
  ++data;
  --size;
  try {
    const auto [w, h] = lcpr::JpegCodec::decodedSize(data, size, "fuzz.jpg", scale);
    // Large images are legal (JpegCodec caps them at PIL's limit); decoding one costs a big
    // zero-filled buffer per run and finds nothing a small one would not.
    if (static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) > (1u << 22)) return 0;
    const lcpr::ImageU8 img = lcpr::JpegCodec::decode(data, size, "fuzz.jpg", scale);
    if (img.width != w || img.height != h || img.channels != 3) __builtin_trap();
  } catch (const lcpr::Error&) {
  }
  return 0;
}
