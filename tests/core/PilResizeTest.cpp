#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "core/Error.hpp"
#include "core/PilResize.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

ImageU8 randomImage(int h, int w, int c, std::uint32_t seed) {
  ImageU8 img(h, w, c);
  std::mt19937 rng(seed);
  // Smooth gradients plus noise plus saturated blocks: every rounding path gets exercised.
  std::uniform_int_distribution<int> noise(-40, 40), pick(0, 9);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) {
        int v = (x * 255) / std::max(1, w - 1) / (k + 1) + (y * 97) / std::max(1, h - 1) + noise(rng);
        const int p = pick(rng);
        if (p == 0) v = 0;
        if (p == 1) v = 255;
        img.pixel(y, x)[k] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
      }
  return img;
}

struct Case {
  int h, w, c, oh, ow;
};

std::string describe(const Case& k) {
  std::ostringstream s;
  s << k.h << "x" << k.w << "x" << k.c << " -> " << k.oh << "x" << k.ow;
  return s.str();
}

// Pillow itself on the same bytes: mode L for one channel, RGB for three, CMYK for four (Pillow
// premultiplies LA and RGBA before resampling, which is a different operation).
const char* kPilScript = R"(
import sys
from PIL import Image
args = sys.argv[1:]
for i in range(0, len(args), 6):
    path, h, w, c, oh, ow = args[i], *map(int, args[i + 1:i + 6])
    mode = {1: 'L', 3: 'RGB', 4: 'CMYK'}[c]
    im = Image.frombytes(mode, (w, h), open(path, 'rb').read())
    open(path + '.pil', 'wb').write(im.resize((ow, oh), Image.BILINEAR).tobytes())
)";

TEST(PilResize, EqualsPillowBitForBit) {
  const std::vector<Case> cases = {
      {900, 1600, 3, 256, 704},  // the reference's camera resize, on random content
      {450, 800, 3, 256, 704},   // the fast path's resize after a 1/2 JPEG decode
      {37, 53, 3, 16, 24},      {10, 10, 3, 23, 31},   {1, 1, 3, 5, 3},     {5, 7, 3, 1, 1},
      {300, 17, 3, 17, 300},    {64, 64, 3, 64, 33},   {64, 64, 3, 20, 64}, {33, 47, 3, 32, 46},
      {129, 250, 1, 31, 17},    {40, 100, 1, 111, 99}, {61, 75, 4, 20, 38}, {3, 1000, 3, 2, 7},
  };
  test::TempDir dir;
  std::vector<std::string> args;
  std::vector<ImageU8> inputs;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& k = cases[i];
    inputs.push_back(randomImage(k.h, k.w, k.c, static_cast<std::uint32_t>(100 + i)));
    const auto path = (dir / ("case" + std::to_string(i))).string();
    test::writeBytes(path, inputs.back().data.data(), inputs.back().size());
    for (const std::string& a : {path, std::to_string(k.h), std::to_string(k.w), std::to_string(k.c),
                                 std::to_string(k.oh), std::to_string(k.ow)})
      args.push_back(a);
  }
  const auto r = test::runPython(kPilScript, args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& k = cases[i];
    const auto pil = test::readBytes(dir / ("case" + std::to_string(i) + ".pil"));
    for (auto kernel : {PilResizeKernel::kAuto, PilResizeKernel::kScalar}) {
      const ImageU8 ours = pilResizeBilinear(inputs[i], k.oh, k.ow, kernel);
      ASSERT_EQ(ours.height, k.oh);
      ASSERT_EQ(ours.width, k.ow);
      ASSERT_EQ(ours.size(), pil.size()) << describe(k);
      std::size_t differ = 0;
      for (std::size_t j = 0; j < pil.size(); ++j)
        differ += ours.data[j] != static_cast<std::uint8_t>(pil[j]);
      EXPECT_EQ(differ, 0u) << describe(k) << (kernel == PilResizeKernel::kScalar ? " scalar" : " auto");
    }
  }
}

TEST(PilResize, SimdAndScalarKernelsAgreeOnRandomShapes) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> size(1, 90), chan(1, 4);
  for (int i = 0; i < 150; ++i) {
    const Case k{size(rng), size(rng), chan(rng), size(rng), size(rng)};
    const ImageU8 img = randomImage(k.h, k.w, k.c, static_cast<std::uint32_t>(i));
    const ImageU8 a = pilResizeBilinear(img, k.oh, k.ow, PilResizeKernel::kAuto);
    const ImageU8 b = pilResizeBilinear(img, k.oh, k.ow, PilResizeKernel::kScalar);
    ASSERT_EQ(a.data, b.data) << describe(k);
  }
}

TEST(PilResize, SameSizeIsACopyAndConstantStaysConstant) {
  const ImageU8 img = randomImage(20, 30, 3, 1);
  EXPECT_EQ(pilResizeBilinear(img, 20, 30).data, img.data);
  const ImageU8 grey(50, 70, 3, 173);
  for (const auto& s : {std::pair{13, 29}, std::pair{90, 140}}) {
    const ImageU8 r = pilResizeBilinear(grey, s.first, s.second);
    for (auto v : r.data) ASSERT_EQ(v, 173);
  }
}

TEST(PilResize, BadArgumentsAreErrors) {
  EXPECT_THROW(pilResizeBilinear(ImageU8{}, 10, 10), Error);
  EXPECT_THROW(pilResizeBilinear(ImageU8(4, 4, 3), 0, 10), Error);
  EXPECT_THROW(pilResizeBilinear(ImageU8(4, 4, 3), 10, -1), Error);
  EXPECT_THROW(pilResizeBilinear(ImageU8(4, 4, 5), 2, 2), Error);
}

}  // namespace
}  // namespace lcpr
