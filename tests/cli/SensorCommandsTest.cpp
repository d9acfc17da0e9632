#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "support/TestEnv.hpp"

namespace lcpr::test {
namespace {

namespace fs = std::filesystem;

fs::path keyframeDir() {
  return sharedDir() / "data/mmdetection3d/demo/data/nuscenes";
}
const char* kPrefix = "n015-2018-07-24-11-22-45+0800__";

std::string sweep() {
  return (keyframeDir() / (std::string(kPrefix) + "LIDAR_TOP__1532402927647951.pcd.bin")).string();
}

std::string cameraArgs() {
  const char* files[] = {"CAM_FRONT__1532402927612460.jpg",      "CAM_FRONT_RIGHT__1532402927620339.jpg",
                         "CAM_BACK_RIGHT__1532402927627893.jpg", "CAM_BACK__1532402927637525.jpg",
                         "CAM_BACK_LEFT__1532402927647423.jpg",  "CAM_FRONT_LEFT__1532402927604844.jpg"};
  std::string s;
  for (const char* f : files) s += " " + shellQuote((keyframeDir() / (std::string(kPrefix) + f)).string());
  return s;
}

/// A failed command: exit code 1 and exactly one line, "lcpr: error: ...", that names `what`.
void expectOneLineError(const CommandResult& r, const std::string& what) {
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_EQ(r.output.rfind("lcpr: error: ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
}

TEST(ProjectCommand, WritesTheReferenceRangeImage) {
  TempDir dir;
  const auto r =
      runLcpr("project --lidar " + shellQuote(sweep()) + " --out " + shellQuote((dir / "r.f32").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(readBytes(dir / "r.f32"), readBytes(sharedDir() / "parity/range_image_32x1056.f32"));
  EXPECT_NE(r.output.find("non-finite 0, close box 8526, out of range 142"), std::string::npos) << r.output;
}

TEST(ProjectCommand, SettingsFlagsChangeTheImage) {
  TempDir dir;
  const auto out = (dir / "r.f32").string();
  const auto r =
      runLcpr("project --lidar " + shellQuote(sweep()) + " --out " + shellQuote(out) +
              " --range-size 64x900 --fov-up 3 --fov-down -25 --max-range 50 --close-box 0 --yaw-offset 0"
              " --rotate-yaw 55");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(fs::file_size(out), 64u * 900 * 4);
  EXPECT_NE(r.output.find("close box 0,"), std::string::npos) << r.output;
}

TEST(ProjectCommand, NonFinitePointsAreDroppedAndCounted) {
  TempDir dir;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const float pts[] = {10, 0, 0, 1, 0, nan, 1, 1, 1, 0, 3, inf, 0, 1, 0, 0, 20, 1, 1, 0};
  writeBytes(dir / "nan.pcd.bin", pts, sizeof pts);
  const auto out = (dir / "r.f32").string();
  const auto r =
      runLcpr("project --lidar " + shellQuote((dir / "nan.pcd.bin").string()) + " --out " + shellQuote(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("projected 2 into 2 pixels; dropped: non-finite 2,"), std::string::npos)
      << r.output;
  const auto bytes = readBytes(out);
  std::vector<float> img(bytes.size() / 4);
  std::memcpy(img.data(), bytes.data(), bytes.size());
  for (float v : img) ASSERT_TRUE(std::isfinite(v));
}

TEST(ProjectCommand, BadInputsAreOneLineErrorsNamingTheFile) {
  TempDir dir;
  const std::vector<char> odd(41, 0);
  writeBytes(dir / "odd.pcd.bin", odd.data(), odd.size());
  const auto out = " --out " + shellQuote((dir / "r.f32").string());
  expectOneLineError(runLcpr("project --lidar " + shellQuote((dir / "odd.pcd.bin").string()) + out),
                     "odd.pcd.bin");
  expectOneLineError(runLcpr("project --lidar " + shellQuote((dir / "absent.pcd.bin").string()) + out),
                     "absent.pcd.bin");
  expectOneLineError(runLcpr("project --lidar " + shellQuote(sweep()) + out + " --range-size 32by1056"),
                     "--range-size");
  expectOneLineError(runLcpr("project --lidar " + shellQuote(sweep()) + out + " --fov-up -40"), "fov");
  EXPECT_FALSE(fs::exists(dir / "r.f32"));
}

// Hostile sweeps: empty, a folder, random bytes of a sweep's size class, and one whose
// points are all NaN / inf (which is not an error: they are dropped and counted).
TEST(ProjectCommand, HostileSweepsAreOneLineErrorsOrCountedDrops) {
  TempDir dir;
  const auto out = " --out " + shellQuote((dir / "r.f32").string());
  writeBytes(dir / "empty.pcd.bin", "", 0);
  expectOneLineError(runLcpr("project --lidar " + shellQuote((dir / "empty.pcd.bin").string()) + out),
                     "empty.pcd.bin: empty file (0 points)");
  fs::create_directories(dir / "folder.pcd.bin");
  expectOneLineError(runLcpr("project --lidar " + shellQuote((dir / "folder.pcd.bin").string()) + out),
                     "folder.pcd.bin: read failed: Is a directory");
  std::vector<float> bad(5 * 64, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t i = 0; i < bad.size(); i += 2) bad[i] = std::numeric_limits<float>::infinity();
  writeBytes(dir / "nan.pcd.bin", bad.data(), bad.size() * sizeof(float));
  const auto r = runLcpr("project --lidar " + shellQuote((dir / "nan.pcd.bin").string()) + out);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("non-finite 64"), std::string::npos) << r.output;
}

// A real JPEG whose SOF0 header is rewritten to declare width x height.
std::vector<char> jpegDeclaring(const fs::path& real, int width, int height) {
  std::vector<char> b = readBytes(real);
  for (std::size_t i = 0; i + 8 < b.size(); ++i) {
    if (static_cast<unsigned char>(b[i]) == 0xFF && static_cast<unsigned char>(b[i + 1]) == 0xC0) {
      b[i + 5] = static_cast<char>(height >> 8), b[i + 6] = static_cast<char>(height & 0xff);
      b[i + 7] = static_cast<char>(width >> 8), b[i + 8] = static_cast<char>(width & 0xff);
      return b;
    }
  }
  ADD_FAILURE() << "no SOF0 marker in " << real;
  return b;
}

TEST(ImagesCommand, HostileJpegsAreOneLineErrorsNamingTheFile) {
  TempDir dir;
  const fs::path real = keyframeDir() / (std::string(kPrefix) + "CAM_BACK__1532402927637525.jpg");
  const std::vector<char> bomb = jpegDeclaring(real, 65000, 65000);  // 12 GiB if it were decoded
  writeBytes(dir / "bomb.jpg", bomb.data(), bomb.size());
  std::vector<char> noise = readBytes(real);
  for (std::size_t i = 2000; i < noise.size(); ++i) noise[i] = static_cast<char>((i * 2654435761u) >> 13);
  writeBytes(dir / "noise.jpg", noise.data(), noise.size());
  writeBytes(dir / "empty.jpg", "", 0);
  const std::string out = " --out " + shellQuote((dir / "i.u8").string()) + " --size 64x176";
  const std::pair<const char*, const char*> cases[] = {
      {"bomb.jpg", "JPEG of 65000x65000 pixels exceeds the 178956970-pixel limit"},
      {"noise.jpg", "corrupt or truncated JPEG"},
      {"empty.jpg", "not a JPEG file"}};
  for (const auto& [name, problem] : cases) {
    std::string cams = cameraArgs();
    cams = cams.substr(0, cams.rfind(' ')) + " " + shellQuote((dir / name).string());  // CAM_FRONT_LEFT
    expectOneLineError(runLcpr("images --cameras" + cams + out), (dir / name).string() + ": " + problem);
  }
  EXPECT_FALSE(fs::exists(dir / "i.u8"));
}

// The reference preprocessing itself (LCPR's img_transforms: torchvision Resize((256, 704)),
// ToTensor, Normalize) on the same six files.
const char* kReferenceTransform = R"(
import sys, numpy as np, torch
from PIL import Image
from torchvision import transforms
t = transforms.Compose([transforms.Resize((256, 704)), transforms.ToTensor(),
                        transforms.Normalize(mean=[0.485, 0.456, 0.406], std=[0.229, 0.224, 0.225])])
torch.stack([t(Image.open(f)) for f in sys.argv[2:]]).numpy().astype('<f4').tofile(sys.argv[1])
)";

TEST(ImagesCommand, WritesTheReferenceImagesAndNetworkInput) {
  TempDir dir;
  const auto r = runLcpr("images --cameras" + cameraArgs() + " --out " + shellQuote((dir / "i.u8").string()) +
                         " --normalized " + shellQuote((dir / "i.f32").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(readBytes(dir / "i.u8"), readBytes(sharedDir() / "parity/images_6x256x704x3.u8"));

  std::vector<std::string> args = {(dir / "torch.f32").string()};
  for (const char* c : {"CAM_FRONT__1532402927612460", "CAM_FRONT_RIGHT__1532402927620339",
                        "CAM_BACK_RIGHT__1532402927627893", "CAM_BACK__1532402927637525",
                        "CAM_BACK_LEFT__1532402927647423", "CAM_FRONT_LEFT__1532402927604844"})
    args.push_back((keyframeDir() / (std::string(kPrefix) + c + ".jpg")).string());
  const auto py = runPython(kReferenceTransform, args);
  ASSERT_EQ(py.exit_code, 0) << py.output;
  const auto ours = readBytes(dir / "i.f32"), ref = readBytes(dir / "torch.f32");
  ASSERT_EQ(ours.size(), 6u * 3 * 256 * 704 * 4);
  EXPECT_TRUE(ours == ref) << "the normalised input differs from torchvision's";
}

TEST(ImagesCommand, BadJpegsAreOneLineErrorsNamingTheFile) {
  TempDir dir;
  auto bytes = readBytes(keyframeDir() / (std::string(kPrefix) + "CAM_BACK__1532402927637525.jpg"));
  bytes.resize(bytes.size() / 2);
  writeBytes(dir / "truncated.jpg", bytes.data(), bytes.size());
  writeText(dir / "notjpeg.jpg", "GIF89a not a jpeg");
  const std::string out = " --out " + shellQuote((dir / "i.u8").string()) + " --size 64x176";
  for (const char* name : {"truncated.jpg", "notjpeg.jpg", "missing.jpg"}) {
    std::string cams = cameraArgs();
    const auto pos = cams.rfind(' ');  // replace CAM_FRONT_LEFT
    cams = cams.substr(0, pos) + " " + shellQuote((dir / name).string());
    expectOneLineError(runLcpr("images --cameras" + cams + out), name);
    if (std::string(name) != "truncated.jpg") continue;  // each lcpr start costs seconds (libtorch)
    const auto ok = runLcpr("images --black-missing --cameras" + cams + out);
    EXPECT_EQ(ok.exit_code, 0) << ok.output;
    EXPECT_NE(ok.output.find("CAM_FRONT_LEFT: " + (dir / name).string() + " -> black"), std::string::npos)
        << ok.output;
  }
}

}  // namespace
}  // namespace lcpr::test
