#include "data/JpegCodec.hpp"

#include <turbojpeg.h>

#include <memory>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {
namespace {

struct TjDeleter {
  void operator()(void* h) const { tjDestroy(h); }
};
using TjHandle = std::unique_ptr<void, TjDeleter>;

TjHandle makeDecompressor() {
  TjHandle h(tjInitDecompress());
  if (!h) throw Error("libjpeg-turbo: cannot create a decompressor");
  return h;
}

constexpr unsigned char kSoi0 = 0xFF, kSoi1 = 0xD8;
// PIL refuses images above 2 * Image.MAX_IMAGE_PIXELS (DecompressionBombError); so do we, before
// allocating: a 65535 x 65535 header in a 200-byte file must not cost 12 GiB.
constexpr std::uint64_t kMaxPixels = 2 * 89478485ull;

void checkMagic(const std::uint8_t* data, std::size_t size, const std::string& source) {
  if (size < 4 || data[0] != kSoi0 || data[1] != kSoi1)
    throw Error::at(source, "not a JPEG file (no SOI marker)");
}

}  // namespace

std::pair<int, int> JpegCodec::readSize(const std::uint8_t* data, std::size_t size,
                                        const std::string& source) {
  checkMagic(data, size, source);
  TjHandle h = makeDecompressor();
  int w = 0, hgt = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(h.get(), data, static_cast<unsigned long>(size), &w, &hgt, &subsamp, &colorspace) !=
      0)
    throw Error::at(source, std::string("corrupt JPEG header: ") + tjGetErrorStr2(h.get()));
  return {w, hgt};
}

std::pair<int, int> JpegCodec::decodedSize(const std::uint8_t* data, std::size_t size,
                                           const std::string& source, int scale_denom) {
  if (scale_denom != 1 && scale_denom != 2 && scale_denom != 4 && scale_denom != 8)
    throw Error::at(source,
                    "JPEG scale denominator must be 1, 2, 4 or 8, got " + std::to_string(scale_denom));
  const auto [w, hgt] = readSize(data, size, source);
  if (w <= 0 || hgt <= 0 || w > 65535 || hgt > 65535)
    throw Error::at(source, "JPEG has an invalid size " + std::to_string(w) + "x" + std::to_string(hgt));
  if (static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(hgt) > kMaxPixels)
    throw Error::at(source, "JPEG of " + std::to_string(w) + "x" + std::to_string(hgt) +
                                " pixels exceeds the " + std::to_string(kMaxPixels) +
                                "-pixel limit (PIL's decompression-bomb limit)");
  return {TJSCALED(w, (tjscalingfactor{1, scale_denom})), TJSCALED(hgt, (tjscalingfactor{1, scale_denom}))};
}

void JpegCodec::decodeInto(const std::uint8_t* data, std::size_t size, const std::string& source,
                           int scale_denom, std::uint8_t* out) {
  const auto [ow, oh] = decodedSize(data, size, source, scale_denom);
  TjHandle h = makeDecompressor();
  // Accurate DCT and fancy upsampling (PIL's defaults); warnings such as a premature end of the
  // data are errors, as PIL raises on truncated images.
  const int flags = TJFLAG_ACCURATEDCT | TJFLAG_STOPONWARNING;
  if (tjDecompress2(h.get(), data, static_cast<unsigned long>(size), out, ow, 0, oh, TJPF_RGB, flags) != 0)
    throw Error::at(source, std::string("corrupt or truncated JPEG: ") + tjGetErrorStr2(h.get()));
}

ImageU8 JpegCodec::decode(const std::uint8_t* data, std::size_t size, const std::string& source,
                          int scale_denom) {
  const auto [ow, oh] = decodedSize(data, size, source, scale_denom);
  ImageU8 img(oh, ow, 3);
  decodeInto(data, size, source, scale_denom, img.data.data());
  return img;
}

ImageU8 JpegCodec::decodeFile(const std::filesystem::path& path, int scale_denom) {
  const auto bytes = readFileBytes(path);
  return decode(bytes.data(), bytes.size(), path.string(), scale_denom);
}

std::vector<std::uint8_t> JpegCodec::encode(const ImageU8& image, int quality) {
  if (image.channels != 3 && image.channels != 1) throw Error("JPEG encode: channels must be 1 or 3");
  if (image.empty()) throw Error("JPEG encode: empty image");
  struct CDel {
    void operator()(void* p) const { tjDestroy(p); }
  };
  std::unique_ptr<void, CDel> h(tjInitCompress());
  if (!h) throw Error("libjpeg-turbo: cannot create a compressor");
  unsigned char* out = nullptr;
  unsigned long out_size = 0;
  const int pf = image.channels == 3 ? TJPF_RGB : TJPF_GRAY;
  const int subsamp = image.channels == 3 ? TJSAMP_420 : TJSAMP_GRAY;
  if (tjCompress2(h.get(), image.data.data(), image.width, 0, image.height, pf, &out, &out_size, subsamp,
                  quality, TJFLAG_ACCURATEDCT) != 0) {
    std::string why = tjGetErrorStr2(h.get());
    tjFree(out);
    throw Error("JPEG encode failed: " + why);
  }
  std::vector<std::uint8_t> bytes(out, out + out_size);
  tjFree(out);
  return bytes;
}

}  // namespace lcpr
