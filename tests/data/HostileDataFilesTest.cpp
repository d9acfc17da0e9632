// Sensor files and tables from strangers: every reader of the data layer turns empty,
// truncated, random, mislabelled, forged-size and non-finite input into an lcpr::Error naming
// the file (or into a documented, counted result), never a crash, a hang or a huge allocation.
// The per-reader tests next to this file cover the ordinary malformed cases; these are the ones
// a fuzzer or an attacker would try.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "core/RangeProjection.hpp"
#include "data/JpegCodec.hpp"
#include "data/JsonTableReader.hpp"
#include "data/NpyArray.hpp"
#include "data/PcdBin.hpp"
#include "support/ErrorMatchers.hpp"

namespace lcpr {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes randomBytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  Bytes b(n);
  for (auto& x : b) x = static_cast<std::uint8_t>(rng());
  return b;
}

Bytes textBytes(const std::string& s) {
  return Bytes(s.begin(), s.end());
}

// Every reader here either parses or throws lcpr::Error naming `name`; nothing else escapes.
template <typename Parse>
void parsesOrNamesTheFile(const Bytes& b, const std::string& name, Parse parse) {
  try {
    parse(b);
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(name, 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

// ---- .pcd.bin ------------------------------------------------------------------------------

TEST(HostilePcdBin, EmptyAndTruncatedSweepsAreErrors) {
  // A sweep with no points is a failed copy, not a scene with nothing in it: the range image
  // would be silently empty.
  test::expectError([] { PcdBin::parse(nullptr, 0, "empty.pcd.bin"); }, {"empty.pcd.bin", "empty"});
  const Bytes b(20 * 3 + 7, 0);
  test::expectError([&] { PcdBin::parse(b.data(), b.size(), "cut.pcd.bin"); },
                    {"cut.pcd.bin", "size 67 bytes is not a multiple of 20"});
}

TEST(HostilePcdBin, RandomAndNonFiniteValuesAreCountedNeverProjectedWrongly) {
  const RangeProjection projection;
  std::vector<float> special = {std::numeric_limits<float>::quiet_NaN(),
                                std::numeric_limits<float>::infinity(),
                                -std::numeric_limits<float>::infinity(),
                                std::numeric_limits<float>::max(),
                                -std::numeric_limits<float>::max(),
                                std::numeric_limits<float>::denorm_min(),
                                1e30f,
                                -0.0f,
                                3.0f};
  PointCloud cloud;
  for (float x : special)
    for (float y : special)
      for (float z : special) cloud.data.insert(cloud.data.end(), {x, y, z, 0.0f, 0.0f});
  const Bytes file = PcdBin::serialize(cloud);
  for (const Bytes& b : {file, randomBytes(20 * 5000, 7)}) {
    const PointCloud c = PcdBin::parse(b.data(), b.size(), "odd.pcd.bin");
    const RangeProjectionResult r = projection.project(c);
    EXPECT_EQ(r.points_in, c.size());
    EXPECT_EQ(r.projected + r.dropped_non_finite + r.dropped_close_box + r.dropped_out_of_range, r.points_in);
    for (float v : r.image.data) EXPECT_TRUE(v == -1.0f || (v >= 0.0f && v <= 80.0f)) << v;
  }
  // x, y or z NaN / inf: 9^3 - 6^3 points.
  EXPECT_EQ(projection.project(cloud).dropped_non_finite, 729u - 216u);
}

// ---- JPEG ----------------------------------------------------------------------------------

// A small real JPEG whose SOF0 header then declares width x height.
Bytes jpegDeclaring(int width, int height) {
  ImageU8 img(16, 16, 3, 128);
  Bytes b = JpegCodec::encode(img, 90);
  for (std::size_t i = 0; i + 8 < b.size(); ++i) {
    if (b[i] == 0xFF && b[i + 1] == 0xC0) {
      b[i + 5] = static_cast<std::uint8_t>(height >> 8);
      b[i + 6] = static_cast<std::uint8_t>(height & 0xff);
      b[i + 7] = static_cast<std::uint8_t>(width >> 8);
      b[i + 8] = static_cast<std::uint8_t>(width & 0xff);
      return b;
    }
  }
  ADD_FAILURE() << "no SOF0 marker";
  return b;
}

TEST(HostileJpeg, EmptyWrongMagicAndRandomBytes) {
  test::expectError([] { JpegCodec::decode(nullptr, 0, "empty.jpg"); }, {"empty.jpg", "not a JPEG file"});
  const Bytes png = textBytes("\x89PNG\r\n\x1a\n....");
  test::expectError([&] { JpegCodec::decode(png.data(), png.size(), "a.png"); },
                    {"a.png", "not a JPEG file"});
  for (std::uint32_t seed = 0; seed < 50; ++seed) {
    Bytes b = randomBytes(64 + seed * 37, seed);
    if (seed % 2 == 0) b[0] = 0xFF, b[1] = 0xD8;  // past the magic
    for (int scale : {1, 2, 4, 8})
      parsesOrNamesTheFile(b, "r.jpg",
                           [&](const Bytes& x) { JpegCodec::decode(x.data(), x.size(), "r.jpg", scale); });
  }
}

TEST(HostileJpeg, EveryTruncationIsAnErrorAtEveryScale) {
  const Bytes good = JpegCodec::encode(ImageU8(24, 40, 3, 90), 85);
  ASSERT_NO_THROW(JpegCodec::decode(good.data(), good.size(), "good.jpg"));
  for (std::size_t n = 0; n + 2 < good.size(); n += 3)
    for (int scale : {1, 8})
      EXPECT_THROW(JpegCodec::decode(good.data(), n, "cut.jpg", scale), Error) << n << " bytes";
}

TEST(HostileJpeg, HugeAndZeroDeclaredSizesAllocateNothing) {
  // 65500 x 65500 x 3 would be 12 GiB; PIL refuses more than 2 x 89478485 pixels, and so do we.
  const Bytes huge = jpegDeclaring(65500, 65500);
  test::expectError([&] { JpegCodec::decode(huge.data(), huge.size(), "bomb.jpg"); },
                    {"bomb.jpg", "65500x65500", "exceeds the 178956970-pixel limit"});
  test::expectError([&] { JpegCodec::decodedSize(huge.data(), huge.size(), "bomb.jpg", 8); },
                    {"bomb.jpg", "exceeds"});
  const Bytes at_limit = jpegDeclaring(13377, 13377);  // 178,944,129 pixels: allowed, then truncated
  EXPECT_EQ(JpegCodec::decodedSize(at_limit.data(), at_limit.size(), "big.jpg", 8).first, 1673);
  const Bytes zero = jpegDeclaring(0, 16);
  EXPECT_THROW(JpegCodec::decode(zero.data(), zero.size(), "zero.jpg"), Error);
}

// ---- JSON tables ---------------------------------------------------------------------------

std::size_t tableRows(const Bytes& b) {
  return JsonTableReader::forEachRow(
      b.data(), b.size(), [](const JsonRow& r) { (void)r.where(); }, "t.json");
}

TEST(HostileJsonTable, EmptyRandomAndDeeplyNested) {
  test::expectError([] { tableRows({}); }, {"t.json", "malformed JSON at byte offset 0"});
  for (std::uint32_t seed = 0; seed < 50; ++seed)
    parsesOrNamesTheFile(randomBytes(200, seed), "t.json", [](const Bytes& b) { tableRows(b); });
  // A million nested arrays inside a row: no recursion, an error.
  const std::string deep = "[{\"a\": " + std::string(1000000, '[') + std::string(1000000, ']') + "}]";
  test::expectError([&] { tableRows(textBytes(deep)); }, {"t.json", "row 0 is nested deeper than"});
  const std::string top = std::string(1000000, '[') + std::string(1000000, ']');
  test::expectError([&] { tableRows(textBytes(top)); }, {"t.json", "row 0 is an array, not an object"});
}

TEST(HostileJsonTable, HugeRowsAndArraysKeepMemoryBounded) {
  // A row with 100k fields, an array field with a million numbers: no unbounded buffers.
  std::string wide = "[{";
  for (int i = 0; i < 100000; ++i) wide += "\"k" + std::to_string(i) + "\": 0,";
  wide += "\"token\": \"t\"}]";
  test::expectError([&] { tableRows(textBytes(wide)); }, {"t.json", "row 0 has more than 1024 fields"});
  std::string longer = "[{\"token\": \"t\", \"translation\": [";
  for (int i = 0; i < 1000000; ++i) longer += "1,";
  longer += "1]}]";
  const Bytes b = textBytes(longer);
  JsonTableReader::forEachRow(
      b.data(), b.size(),
      [](const JsonRow& r) {
        test::expectError([&] { r.numbers<3>("translation"); }, {"must be an array of 3 numbers"});
      },
      "t.json");
}

TEST(HostileJsonTable, OverflowingNumbersAreErrorsOrNotIntegers) {
  test::expectError([] { tableRows(textBytes("[{\"x\": 1e400}]")); },
                    {"t.json", "number overflow parsing '1e400'"});
  test::expectError([] { tableRows(textBytes("[{\"x\": NaN}]")); }, {"t.json", "malformed JSON"});
  const Bytes big = textBytes("[{\"token\": \"a\", \"timestamp\": 123456789012345678901234567890}]");
  JsonTableReader::forEachRow(
      big.data(), big.size(),
      [](const JsonRow& r) {
        test::expectError([&] { r.integer("timestamp"); }, {"'timestamp' must be an integer, not a number"});
      },
      "t.json");
}

// ---- .npy ----------------------------------------------------------------------------------

TEST(HostileNpy, RandomBytesAfterTheMagicAndHugeShapes) {
  for (std::uint32_t seed = 0; seed < 200; ++seed) {
    Bytes b = randomBytes(16 + seed, seed);
    const char magic[] = "\x93NUMPY\x01\x00";
    std::copy(magic, magic + 8, b.begin());
    parsesOrNamesTheFile(b, "r.npy",
                         [](const Bytes& x) { parseNpy(x.data(), x.size(), "r.npy").toFloat64(); });
  }
  // A shape whose element count is 2^64 / 8 + ... (no overflow to a small size), and one of 2^40
  // elements in a 100-byte file: errors before anything is allocated.
  auto withShape = [](const std::string& shape) {
    std::string h = "{'descr': '<f8', 'fortran_order': False, 'shape': " + shape + ", }";
    h.append((64 - (10 + h.size() + 1) % 64) % 64, ' ');  // data aligned to 64, as NumPy writes
    h += '\n';
    std::string s = std::string("\x93NUMPY\x01\x00", 8);
    s += static_cast<char>(h.size() & 0xff);
    s += static_cast<char>(h.size() >> 8);
    return textBytes(s + h + std::string(16, '\0'));
  };
  const Bytes wrap = withShape("(2305843009213693952, 8)");  // 2^61 x 8 x 8 bytes = 2^67
  test::expectError([&] { parseNpy(wrap.data(), wrap.size(), "wrap.npy"); }, {"wrap.npy", "overflows"});
  const Bytes big = withShape("(1099511627776,)");
  test::expectError([&] { parseNpy(big.data(), big.size(), "big.npy"); }, {"big.npy", "the file has 16"});
}

}  // namespace
}  // namespace lcpr
