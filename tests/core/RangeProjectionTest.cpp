#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/Error.hpp"
#include "core/RangeProjection.hpp"
#include "core/RotateYaw.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

namespace fs = std::filesystem;

const char* kSweep =
    "data/mmdetection3d/demo/data/nuscenes/"
    "n015-2018-07-24-11-22-45+0800__LIDAR_TOP__1532402927647951.pcd.bin";

PointCloud readSweep(const fs::path& path) {
  const auto bytes = test::readBytes(path);
  PointCloud cloud;
  cloud.data.resize(bytes.size() / sizeof(float));
  std::memcpy(cloud.data.data(), bytes.data(), cloud.data.size() * sizeof(float));
  return cloud;
}

void addPoint(PointCloud& c, float x, float y, float z, float intensity = 1.0f, float ring = 0.0f) {
  for (float v : {x, y, z, intensity, ring}) c.data.push_back(v);
}

/// The projection written straight from ../shared/parity/README.md with libm angles, no shortcut:
/// what the fast path must reproduce pixel for pixel.
RangeImage naiveProjection(const PointCloud& cloud, const RangeProjectionSettings& s) {
  const double pi = 3.141592653589793;
  const double yaw_off = s.yaw_offset_deg * pi / 180.0, c = std::cos(yaw_off), sn = std::sin(yaw_off);
  const double up = s.fov_up_deg / 180.0 * pi, down = s.fov_down_deg / 180.0 * pi, fov = up - down;
  RangeImage img(s.height, s.width, -1.0f);
  auto clampFloor = [](double v, int n) {
    return static_cast<int>(std::max(0.0, std::min(n - 1.0, std::floor(v))));
  };
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float* p = cloud.point(i);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    if (std::fabs(p[0]) < s.close_box_half && std::fabs(p[1]) < s.close_box_half) continue;
    const double x = (c * p[0] - sn * p[1]) + 0.0, y = (sn * p[0] + c * p[1]) + 0.0, z = p[2];
    const double r = std::sqrt((x * x + y * y) + z * z);
    if (!(r > s.min_range && r < s.max_range)) continue;
    const int col = clampFloor(0.5 * (-std::atan2(y, x) / pi + 1.0) * s.width, s.width);
    const int row = clampFloor((1.0 - (std::asin(z / r) - down) / fov) * s.height, s.height);
    float& px = img.at(row, col);
    if (px < 0 || static_cast<float>(r) < px) px = static_cast<float>(r);
  }
  return img;
}

void expectSameImage(const RangeImage& a, const RangeImage& b, const std::string& what) {
  ASSERT_EQ(a.height, b.height) << what;
  ASSERT_EQ(a.width, b.width) << what;
  std::size_t differ = 0, first = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i)
    if (std::memcmp(&a.data[i], &b.data[i], sizeof(float)) != 0 && differ++ == 0) first = i;
  EXPECT_EQ(differ, 0u) << what << ": first at row " << first / a.width << " col " << first % a.width << ": "
                        << a.data[first] << " vs " << b.data[first];
}

TEST(RangeProjection, RealKeyframeEqualsTheReferenceAtEveryPixel) {
  const PointCloud cloud = readSweep(test::sharedDir() / kSweep);
  ASSERT_EQ(cloud.size(), 34688u);
  const auto res = RangeProjection().project(cloud);

  const auto ref_bytes = test::readBytes(test::sharedDir() / "parity/range_image_32x1056.f32");
  ASSERT_EQ(ref_bytes.size(), 32u * 1056 * 4);
  RangeImage ref(32, 1056);
  std::memcpy(ref.data.data(), ref_bytes.data(), ref_bytes.size());
  expectSameImage(res.image, ref, "real keyframe");

  // The reference's own counts: 8526 points in the 2 m box, 26020 kept by 0 < r < 80.
  EXPECT_EQ(res.points_in, 34688u);
  EXPECT_EQ(res.dropped_non_finite, 0u);
  EXPECT_EQ(res.dropped_close_box, 8526u);
  EXPECT_EQ(res.projected, 26020u);
  EXPECT_EQ(res.dropped_out_of_range, 34688u - 8526u - 26020u);
}

TEST(RangeProjection, EqualsTheReferenceFormulaForOtherSettings) {
  const PointCloud real = readSweep(test::sharedDir() / kSweep);
  std::vector<RangeProjectionSettings> variants(5);
  variants[1].height = 64, variants[1].width = 2048, variants[1].yaw_offset_deg = 37.5;
  variants[2].height = 8, variants[2].width = 48, variants[2].close_box_half = 0, variants[2].max_range = 30;
  variants[3].fov_up_deg = -2, variants[3].fov_down_deg = -24.8,
  variants[3].min_range = 5;  // all below horizon
  variants[4].fov_up_deg = 45, variants[4].fov_down_deg = 15, variants[4].yaw_offset_deg = 0;  // all above
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const auto& s = variants[v];
    expectSameImage(RangeProjection(s).project(real).image, naiveProjection(real, s),
                    "variant " + std::to_string(v));
  }
}

TEST(RangeProjection, PointsOnPixelBordersLandWhereTheExactFormulaPutsThem) {
  // Points a few ulps either side of every column border and of every row border: where a fast
  // angle approximation would go wrong, if anywhere.
  RangeProjectionSettings s;
  const double pi = 3.141592653589793;
  PointCloud cloud;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> radius(3.0, 70.0), jitter(-4e-7, 4e-7);
  for (int k = 0; k <= s.width; ++k) {
    // Column border k: -atan2(y, x) = (2k / W - 1) pi in the rotated frame; rotate back by +90 deg.
    const double az = -(2.0 * k / s.width - 1.0) * pi + jitter(rng);
    const double r = radius(rng), xr = r * std::cos(az), yr = r * std::sin(az);
    addPoint(cloud, static_cast<float>(-yr), static_cast<float>(xr), static_cast<float>(jitter(rng) * r));
  }
  const double up = 10.0 / 180.0 * pi, down = -30.0 / 180.0 * pi;
  for (int k = 0; k <= s.height; ++k) {
    for (int j = 0; j < 40; ++j) {
      const double el = up - k * (up - down) / s.height + jitter(rng), az = j * 0.157;
      const double r = radius(rng);
      addPoint(cloud, static_cast<float>(r * std::cos(el) * std::cos(az)),
               static_cast<float>(r * std::cos(el) * std::sin(az)), static_cast<float>(r * std::sin(el)));
    }
  }
  // All together (the SIMD pass, four points at a time): the closest point of each pixel.
  const RangeProjection proj(s);
  expectSameImage(proj.project(cloud).image, naiveProjection(cloud, s), "border points together");
  // One at a time (the scalar pass), so that no point hides behind a closer one.
  int checked = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    PointCloud one;
    one.data.assign(cloud.point(i), cloud.point(i) + 5);
    const auto got = proj.project(one).image, want = naiveProjection(one, s);
    for (std::size_t p = 0; p < got.data.size(); ++p)
      if (got.data[p] != want.data[p]) ADD_FAILURE() << "point " << i << " pixel " << p;
    checked += 1;
  }
  EXPECT_EQ(checked, static_cast<int>(cloud.size()));
}

TEST(RangeProjection, NonFinitePointsAreDroppedAndCountedNeverProjected) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  PointCloud finite;
  addPoint(finite, 10, 0, 0);
  addPoint(finite, 0, 20, 1);
  PointCloud mixed = finite;
  addPoint(mixed, nan, 5, 0);
  addPoint(mixed, 5, inf, 0);
  addPoint(mixed, 5, 5, -inf);
  addPoint(mixed, nan, nan, nan);
  addPoint(mixed, 30, 1, 0, nan, nan);  // non-finite intensity and ring do not matter to the range
  addPoint(finite, 30, 1, 0, nan, nan);
  const auto got = RangeProjection().project(mixed);
  EXPECT_EQ(got.points_in, 7u);
  EXPECT_EQ(got.dropped_non_finite, 4u);
  EXPECT_EQ(got.projected, 3u);
  expectSameImage(got.image, RangeProjection().project(finite).image, "finite points only");
  for (float v : got.image.data) EXPECT_TRUE(std::isfinite(v));
}

TEST(RangeProjection, CountsCloseBoxRangeAndClosestPoint) {
  PointCloud c;
  addPoint(c, 1.9f, -1.9f, 0);  // in the box
  addPoint(c, 1.9f, 2.0f, 0);   // |y| = 2 is not < 2: kept
  addPoint(c, 80.0f, 0, 0);     // range 80 is not < 80
  addPoint(c, 0, 0, 0);         // in the box
  addPoint(c, 40.0f, 0.0f, 0);  // two points in one pixel: the closer wins
  addPoint(c, 40.5f, 0.0f, 0);
  const auto res = RangeProjection().project(c);
  EXPECT_EQ(res.dropped_close_box, 2u);
  EXPECT_EQ(res.dropped_out_of_range, 1u);
  EXPECT_EQ(res.projected, 3u);
  EXPECT_EQ(res.points_in,
            res.projected + res.dropped_close_box + res.dropped_out_of_range + res.dropped_non_finite);
  std::vector<float> filled;
  for (float v : res.image.data)
    if (v != -1.0f) filled.push_back(v);
  ASSERT_EQ(filled.size(), 2u);  // (1.9, 2) and the shared pixel of the two points ahead
  EXPECT_TRUE(filled[0] == 40.0f || filled[1] == 40.0f);
  // Straight ahead (+x), after the -90 degree offset: x' = 0, y' = -x, so -atan2 = +pi/2 and the
  // column is 3W/4; the elevation 0.1 rad is in row floor((1 - (0.1 + 30 deg) / 40 deg) * 32) = 3.
  PointCloud ahead;
  addPoint(ahead, 30.0f, -0.05f, static_cast<float>(30.0 * std::tan(0.1)));  // 0.28 columns right
  EXPECT_NEAR(RangeProjection().project(ahead).image.at(3, 792), std::hypot(30.0, 0.05, 30.0 * std::tan(0.1)),
              1e-5);

  RangeProjectionSettings no_box;
  no_box.close_box_half = 0;
  EXPECT_EQ(RangeProjection(no_box).project(c).dropped_close_box, 0u);
  EXPECT_EQ(RangeProjection(no_box).project(c).dropped_out_of_range, 2u);  // the origin has range 0
}

TEST(RangeProjection, EmptyCloudGivesAnEmptyImage) {
  const auto res = RangeProjection().project(PointCloud{});
  EXPECT_EQ(res.image.data.size(), 32u * 1056);
  for (float v : res.image.data) ASSERT_EQ(v, -1.0f);
}

TEST(RangeProjection, BadSettingsAreErrorsNamingTheField) {
  auto expectError = [](RangeProjectionSettings s, const std::string& field) {
    try {
      RangeProjection p(s);
      ADD_FAILURE() << "no error for " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  RangeProjectionSettings s;
  s.height = 0;
  expectError(s, "height");
  s = {};
  s.fov_up_deg = -40;
  expectError(s, "fov");
  s = {};
  s.max_range = 0;
  expectError(s, "max_range");
  s = {};
  s.close_box_half = std::nan("");
  expectError(s, "close_box_half");
}

TEST(RotateYaw, RotatesAboutZAndKeepsTheOtherFields) {
  PointCloud c;
  addPoint(c, 1, 0, 2, 7, 3);
  const auto r = rotateYaw(c, 90);
  EXPECT_NEAR(r.point(0)[0], 0.0f, 1e-7);
  EXPECT_NEAR(r.point(0)[1], 1.0f, 1e-7);
  EXPECT_EQ(r.point(0)[2], 2.0f);
  EXPECT_EQ(r.point(0)[3], 7.0f);
  EXPECT_EQ(r.point(0)[4], 3.0f);
  EXPECT_THROW(rotateYaw(c, std::nan("")), Error);
}

TEST(RotateYaw, ARotationByWholeColumnsShiftsTheRangeImage) {
  const PointCloud cloud = readSweep(test::sharedDir() / kSweep);
  const RangeProjection proj;
  const int W = proj.settings().width, shift = 176;  // one camera slot: 60 degrees
  const auto a = proj.project(cloud).image;
  const auto b = proj.project(rotateYaw(cloud, 360.0 * shift / W)).image;
  // Rotating counter-clockwise moves points to smaller columns.
  std::size_t same = 0, filled = 0;
  for (int r = 0; r < a.height; ++r)
    for (int col = 0; col < W; ++col) {
      const float va = a.at(r, col), vb = b.at(r, ((col - shift) % W + W) % W);
      if (va != -1.0f) ++filled;
      if (va == -1.0f ? vb == -1.0f : std::fabs(va - vb) < 1e-4f) ++same;
    }
  EXPECT_GT(filled, 20000u);
  // Float32 rounding of the rotated points moves a few points across borders, nothing else.
  EXPECT_GT(static_cast<double>(same) / a.data.size(), 0.995);
}

}  // namespace
}  // namespace lcpr
