#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>

#include "core/Error.hpp"
#include "data/CameraPipeline.hpp"
#include "data/FileBytes.hpp"
#include "data/JpegCodec.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;
using Files = std::array<fs::path, kNumCameras>;

fs::path keyframeDir() {
  return test::sharedDir() / "data/mmdetection3d/demo/data/nuscenes";
}

/// The real keyframe's six cameras in reference order.
Files keyframeCameras() {
  Files files;
  for (const auto& entry : fs::directory_iterator(keyframeDir())) {
    const std::string name = entry.path().filename().string();
    for (std::size_t c = 0; c < kNumCameras; ++c)
      if (name.find("__" + std::string(kCameraChannels[c]) + "__") != std::string::npos)
        files[c] = entry.path();
  }
  for (const auto& f : files) EXPECT_FALSE(f.empty()) << "a camera of the keyframe is missing";
  return files;
}

/// The reference's six resized images, 6 x 256 x 704 x 3.
std::vector<std::uint8_t> referenceImages() {
  const auto bytes = test::readBytes(test::sharedDir() / "parity/images_6x256x704x3.u8");
  EXPECT_EQ(bytes.size(), 6u * 256 * 704 * 3);
  return {bytes.begin(), bytes.end()};
}

struct Diff {
  int max = 0;
  double identical = 0, mean = 0;
};

Diff compare(const CameraImages& got, const std::vector<std::uint8_t>& ref) {
  const std::size_t per = 256 * 704 * 3;
  Diff d;
  std::size_t same = 0;
  double sum = 0;
  for (std::size_t c = 0; c < kNumCameras; ++c) {
    EXPECT_EQ(got.images[c].size(), per);
    for (std::size_t i = 0; i < per && i < got.images[c].size(); ++i) {
      const int e = std::abs(int(got.images[c].data[i]) - int(ref[c * per + i]));
      d.max = std::max(d.max, e);
      same += e == 0;
      sum += e;
    }
  }
  d.identical = static_cast<double>(same) / (per * kNumCameras);
  d.mean = sum / (per * kNumCameras);
  return d;
}

TEST(CameraPipeline, SixResizedImagesEqualTheReference) {
  const CameraImages got = CameraPipeline().load(keyframeCameras());
  const Diff d = compare(got, referenceImages());
  std::cout << "[ parity   ] six cameras vs images_6x256x704x3.u8: max |diff| " << d.max << ", identical "
            << 100.0 * d.identical << " %\n";
  EXPECT_LE(d.max, 1);
  EXPECT_GE(d.identical, 0.999);
  for (bool s : got.substituted) EXPECT_FALSE(s);
}

// PIL's own decode of the same files (the reference opens them with Image.open).
const char* kPilDecode = R"(
import sys, numpy as np
from PIL import Image
for f in sys.argv[1:]:
    np.asarray(Image.open(f).convert('RGB')).tofile(f.split('/')[-1] + '.rgb')
)";

TEST(CameraPipeline, JpegDecodeEqualsPilBitForBit) {
  const Files files = keyframeCameras();
  test::TempDir dir;
  std::string cmd = "cd " + test::shellQuote(dir.path().string()) + " && /usr/bin/python3 -c " +
                    test::shellQuote(kPilDecode);
  for (const auto& f : files) cmd += " " + test::shellQuote(f.string());
  const auto r = test::run(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const auto& f : files) {
    const ImageU8 ours = JpegCodec::decodeFile(f);
    const auto pil = test::readBytes(dir / (f.filename().string() + ".rgb"));
    ASSERT_EQ(ours.size(), pil.size()) << f;
    EXPECT_EQ(std::memcmp(ours.data.data(), pil.data(), pil.size()), 0) << f;
  }
}

TEST(CameraPipeline, JpegDecodedSizeAndDecodeIntoAtEveryScale) {
  const auto bytes = readFileBytes(keyframeCameras()[0]);
  for (int denom : {1, 2, 4, 8}) {
    const auto [w, h] = JpegCodec::decodedSize(bytes.data(), bytes.size(), "front.jpg", denom);
    EXPECT_EQ(w, (1600 + denom - 1) / denom);
    EXPECT_EQ(h, (900 + denom - 1) / denom);
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(w) * h * 3, 7);
    JpegCodec::decodeInto(bytes.data(), bytes.size(), "front.jpg", denom, buf.data());
    EXPECT_EQ(buf, JpegCodec::decode(bytes.data(), bytes.size(), "front.jpg", denom).data) << denom;
  }
  EXPECT_THROW(JpegCodec::decodedSize(bytes.data(), bytes.size(), "front.jpg", 3), Error);
}

TEST(CameraPipeline, NormalizedOutputIsTheNetworkInputLayout) {
  const CameraPipeline pipe;
  std::vector<float> buf(kNumCameras * pipe.floatsPerCamera(), std::nanf(""));
  const CameraImages got = pipe.load(keyframeCameras(), buf.data());
  for (std::size_t c = 0; c < kNumCameras; ++c) {
    std::vector<float> one(pipe.floatsPerCamera());
    normalizeImage(got.images[c], one.data());
    ASSERT_EQ(std::memcmp(one.data(), buf.data() + c * one.size(), one.size() * sizeof(float)), 0) << c;
  }
  // Camera 3 (CAM_BACK), channel G, row 10, column 20.
  const std::uint8_t g = got.images[3].pixel(10, 20)[1];
  EXPECT_EQ(buf[3 * pipe.floatsPerCamera() + 1 * 256 * 704 + 10 * 704 + 20], (g / 255.0f - 0.456f) / 0.224f);
}

TEST(CameraPipeline, ThreadCountDoesNotChangeTheResult) {
  const Files files = keyframeCameras();
  CameraPipelineSettings s;
  s.height = 64, s.width = 176;
  s.threads = 1;
  const CameraImages a = CameraPipeline(s).load(files);
  s.threads = 0;
  const CameraImages b = CameraPipeline(s).load(files);
  s.threads = 5;
  const CameraImages c = CameraPipeline(s).load(files);
  for (std::size_t i = 0; i < kNumCameras; ++i) {
    EXPECT_EQ(a.images[i].data, b.images[i].data);
    EXPECT_EQ(a.images[i].data, c.images[i].data);
    EXPECT_EQ(a.images[i].height, 64);
    EXPECT_EQ(a.images[i].width, 176);
  }
}

TEST(CameraPipeline, AMissingCameraIsAnErrorNamingTheFileUnlessSubstitutionIsAsked) {
  Files files = keyframeCameras();
  files[2] = "/nonexistent/CAM_BACK_RIGHT.jpg";
  try {
    CameraPipeline().load(files);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/CAM_BACK_RIGHT.jpg"), std::string::npos) << e.what();
  }
  CameraPipelineSettings s;
  s.substitute_missing = true;
  const CameraPipeline pipe(s);
  std::vector<float> buf(kNumCameras * pipe.floatsPerCamera());
  const CameraImages got = pipe.load(files, buf.data());
  const auto ref = referenceImages();
  const std::size_t per = 256 * 704 * 3;
  for (std::size_t c = 0; c < kNumCameras; ++c) {
    EXPECT_EQ(got.substituted[c], c == 2);
    if (c == 2) {
      for (auto v : got.images[c].data) ASSERT_EQ(v, 0);
      EXPECT_NE(got.substitution_reason[c].find("CAM_BACK_RIGHT.jpg"), std::string::npos);
      EXPECT_EQ(buf[c * pipe.floatsPerCamera()], -0.485f / 0.229f);  // black, then normalised
    } else {
      EXPECT_EQ(std::memcmp(got.images[c].data.data(), ref.data() + c * per, per), 0) << c;
    }
  }
}

TEST(CameraPipeline, TruncatedAndNonJpegFilesAreErrorsNamingTheFile) {
  test::TempDir dir;
  Files files = keyframeCameras();
  auto bytes = readFileBytes(files[0]);
  bytes.resize(bytes.size() * 2 / 3);
  test::writeBytes(dir / "truncated.jpg", bytes.data(), bytes.size());
  test::writeText(dir / "text.jpg", "this is not a JPEG file\n");
  for (const char* name : {"truncated.jpg", "text.jpg"}) {
    Files bad = files;
    bad[4] = dir / name;
    try {
      CameraPipeline().load(bad);
      ADD_FAILURE() << "no error for " << name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    CameraPipelineSettings s;
    s.substitute_missing = true;
    EXPECT_TRUE(CameraPipeline(s).load(bad).substituted[4]) << name;
  }
}

TEST(CameraPipeline, FastPathIsCloseToTheExactOne) {
  CameraPipelineSettings s;
  s.jpeg_scale_denom = 2;
  const Diff d = compare(CameraPipeline(s).load(keyframeCameras()), referenceImages());
  std::cout << "[ fast     ] 1/2 DCT decode + resize vs reference: max |diff| " << d.max << ", mean |diff| "
            << d.mean << ", identical " << 100.0 * d.identical << " %\n";
  // Not exact by design; a broken path (wrong scale, swapped channels) is far off.
  EXPECT_LT(d.mean, 2.0);
  EXPECT_GT(d.identical, 0.3);
}

TEST(CameraPipeline, BadSettingsAreErrors) {
  CameraPipelineSettings s;
  s.jpeg_scale_denom = 3;
  EXPECT_THROW(CameraPipeline{s}, Error);
  s = {};
  s.height = 0;
  EXPECT_THROW(CameraPipeline{s}, Error);
  s = {};
  s.threads = -1;
  EXPECT_THROW(CameraPipeline{s}, Error);
}

}  // namespace
}  // namespace lcpr
