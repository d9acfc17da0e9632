#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "core/Error.hpp"
#include "core/ImageNormalization.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

// torchvision's own ToTensor + Normalize on the same pixels.
const char* kTorchScript = R"(
import sys, numpy as np, torch
from PIL import Image
from torchvision import transforms
h, w = int(sys.argv[2]), int(sys.argv[3])
a = np.fromfile(sys.argv[1], dtype=np.uint8).reshape(h, w, 3)
t = transforms.Compose([transforms.ToTensor(),
                        transforms.Normalize(mean=[0.485, 0.456, 0.406], std=[0.229, 0.224, 0.225])])
t(Image.fromarray(a)).numpy().astype('<f4').tofile(sys.argv[1] + '.f32')
)";

TEST(ImageNormalization, EqualsTorchvisionToTensorNormalizeBitForBit) {
  const int h = 37, w = 53;
  ImageU8 img(h, w, 3);
  std::mt19937 rng(3);
  for (auto& v : img.data) v = static_cast<std::uint8_t>(rng() & 0xFF);
  for (int i = 0; i < 256; ++i) img.data[3 * i + i % 3] = static_cast<std::uint8_t>(i);  // every value
  test::TempDir dir;
  test::writeBytes(dir / "img.u8", img.data.data(), img.size());
  const auto r =
      test::runPython(kTorchScript, {(dir / "img.u8").string(), std::to_string(h), std::to_string(w)});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto ref = test::readBytes(dir / "img.u8.f32");
  ASSERT_EQ(ref.size(), img.size() * sizeof(float));
  std::vector<float> ours(img.size());
  normalizeImage(img, ours.data());
  EXPECT_EQ(std::memcmp(ours.data(), ref.data(), ref.size()), 0);
}

TEST(ImageNormalization, LayoutIsChannelsFirst) {
  ImageU8 img(2, 3, 3);
  img.pixel(1, 2)[0] = 255;  // R at (1, 2)
  img.pixel(0, 1)[2] = 0;    // B at (0, 1)
  std::vector<float> out(18);
  normalizeImage(img, out.data());
  EXPECT_FLOAT_EQ(out[0 * 6 + 1 * 3 + 2], (1.0f - 0.485f) / 0.229f);
  EXPECT_FLOAT_EQ(out[2 * 6 + 0 * 3 + 1], (0.0f - 0.406f) / 0.225f);
  EXPECT_FLOAT_EQ(out[1 * 6 + 0], -0.456f / 0.224f);
}

TEST(ImageNormalization, BadInputsAreErrors) {
  std::vector<float> out(16);
  EXPECT_THROW(normalizeImage(ImageU8(4, 4, 1), out.data()), Error);
  ImageNormalization bad;
  bad.std[1] = 0;
  EXPECT_THROW(normalizeImage(ImageU8(1, 1, 3), out.data(), bad), Error);
}

}  // namespace
}  // namespace lcpr
