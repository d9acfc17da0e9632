#include <gtest/gtest.h>

#include <cmath>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"
#include "data/JpegCodec.hpp"
#include "data/PcdBin.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;

fs::path keyframeDir() { return test::sharedDir() / "data/mmdetection3d/demo/data/nuscenes"; }

TEST(PcdBin, ReadsTheRealKeyframeSweep) {
  auto cloud = PcdBin::read(keyframeDir() / "n015-2018-07-24-11-22-45+0800__LIDAR_TOP__1532402927647951.pcd.bin");
  EXPECT_EQ(cloud.size(), 34688u);
  // Ring indices of an HDL-32E are 0..31.
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_GE(cloud.point(i)[4], 0.0f);
    ASSERT_LE(cloud.point(i)[4], 31.0f);
  }
}

TEST(PcdBin, SizeNotMultipleOf20IsAnErrorNamingTheFile) {
  test::TempDir dir;
  std::vector<char> bytes(41, 0);
  test::writeBytes(dir / "bad.pcd.bin", bytes.data(), bytes.size());
  try {
    PcdBin::read(dir / "bad.pcd.bin");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.pcd.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("multiple of 20"), std::string::npos) << e.what();
  }
}

TEST(PcdBin, RoundTrip) {
  test::TempDir dir;
  PointCloud c;
  c.data = {1, 2, 3, 4, 5, -1, -2, -3, 0.5f, 31};
  PcdBin::write(dir / "c.pcd.bin", c);
  EXPECT_EQ(PcdBin::read(dir / "c.pcd.bin").data, c.data);
}

TEST(FileBytes, MissingFileIsAnErrorNamingIt) {
  try {
    readFileBytes("/nonexistent/x.bin");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.bin"), std::string::npos);
  }
}

TEST(JpegCodec, DecodesTheRealCameraImage) {
  auto img = JpegCodec::decodeFile(keyframeDir() / "n015-2018-07-24-11-22-45+0800__CAM_FRONT__1532402927612460.jpg");
  EXPECT_EQ(img.width, 1600);
  EXPECT_EQ(img.height, 900);
  EXPECT_EQ(img.channels, 3);
}

TEST(JpegCodec, TruncatedAndNonJpegAreErrors) {
  test::TempDir dir;
  auto bytes = readFileBytes(keyframeDir() / "n015-2018-07-24-11-22-45+0800__CAM_FRONT__1532402927612460.jpg");
  bytes.resize(bytes.size() / 2);
  EXPECT_THROW(JpegCodec::decode(bytes.data(), bytes.size(), "half.jpg"), Error);
  const std::uint8_t png[] = {0x89, 'P', 'N', 'G', 0, 0, 0, 0};
  try {
    JpegCodec::decode(png, sizeof png, "x.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("x.png"), std::string::npos);
  }
}

TEST(JpegCodec, EncodeDecodeRoundTripIsClose) {
  ImageU8 img(48, 64, 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      auto* p = img.pixel(y, x);
      p[0] = static_cast<std::uint8_t>(x * 4);
      p[1] = static_cast<std::uint8_t>(y * 5);
      p[2] = 128;
    }
  auto bytes = JpegCodec::encode(img, 95);
  auto back = JpegCodec::decode(bytes.data(), bytes.size(), "mem");
  ASSERT_EQ(back.width, 64);
  ASSERT_EQ(back.height, 48);
  double err = 0;
  for (std::size_t i = 0; i < img.size(); ++i) err += std::abs(int(img.data[i]) - int(back.data[i]));
  EXPECT_LT(err / img.size(), 3.0);
}

}  // namespace
}  // namespace lcpr
