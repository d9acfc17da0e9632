#include "core/RangeProjection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "core/CpuFeatures.hpp"
#include "core/Error.hpp"
#include "core/FastAtan2.hpp"

// The reference rounds every float64 operation separately; keep compilers from fusing them.
#ifdef __clang__
#pragma STDC FP_CONTRACT OFF
#endif

namespace lcpr {
namespace {

constexpr double kPi = 3.141592653589793;  // numpy.pi, M_PI
constexpr double kHalfPi = kPi / 2;

// Speed: the reference angles (libm atan2 and asin in float64, 0.54 ms for a 35k-point sweep) are
// only needed where a point lies within a hair of a pixel border. Everywhere else a polynomial
// atan2 with a known error decides the pixel, and the exact formula runs for the few points whose
// approximate coordinate lies closer to a border than the error bound allows. The pixel is
// therefore always the one the exact formula gives.
//
// What the fallback decision assumes about |approximate - exact angle|: 25 x fastAtan2's error.
constexpr double kAngleErrorBound = 1e-6;
static_assert(kAngleErrorBound > 20 * kFastAtan2MaxError, "keep a wide margin over the polynomial's error");

/// What a point became in the classification pass.
enum Status : std::uint8_t { kNonFinite = 0, kInBox = 1, kOutOfRange = 2, kPixel = 3, kExactPixel = 4 };

/// The numbers every pass needs, derived once per projection.
struct Constants {
  double c, s;                    ///< cos and sin of the yaw offset
  double box, min_r, max_r;       ///< close box half size and the exclusive range limits
  double fov_down, fov, inv_fov;  ///< radians
  double w, h;                    ///< image size as doubles
  double col_margin, row_margin;  ///< decide between the fast and the exact pixel
  int width, height;
};

/// floor(v) clamped into [0, n - 1], as the reference does (np.floor, np.minimum, np.maximum).
inline int clampFloor(double v, int n) {
  const double f = std::floor(v);
  if (!(f > 0)) return 0;
  if (f > n - 1) return n - 1;
  return static_cast<int>(f);
}

/// The rotated point as the reference computes it (numpy dot of R_z in float64). "+ 0.0" turns a
/// -0 into +0 as the accumulating matrix product does, which matters to atan2 on the -x axis.
inline void rotate(const float* p, const Constants& k, double& x, double& y) {
  const double x0 = p[0], y0 = p[1];
  x = (k.c * x0 - k.s * y0) + 0.0;
  y = (k.s * x0 + k.c * y0) + 0.0;
}

/// The reference's pixel, operation for operation (libm angles in float64).
std::int32_t exactPixel(const float* p, const Constants& k) {
  double x, y;
  rotate(p, k, x, y);
  const double z = p[2];
  const double depth = std::sqrt((x * x + y * y) + z * z);
  const double yaw = -std::atan2(y, x);
  const double pitch = std::asin(z / depth);
  const int col = clampFloor(0.5 * (yaw / kPi + 1.0) * k.width, k.width);
  const int row = clampFloor((1.0 - (pitch - k.fov_down) / k.fov) * k.height, k.height);
  return row * k.width + col;
}

/// Classifies one point: its status, and for kPixel the pixel index and for kPixel and
/// kExactPixel the float32 range. The SIMD version below does the same four points at a time.
Status classifyOne(const float* p, const Constants& k, std::int32_t& pixel, float& range) {
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return kNonFinite;
  if (std::fabs(double(p[0])) < k.box && std::fabs(double(p[1])) < k.box) return kInBox;
  double x, y;
  rotate(p, k, x, y);
  const double z = p[2];
  const double rxy2 = x * x + y * y;
  const double depth = std::sqrt(rxy2 + z * z);
  if (!(depth > k.min_r && depth < k.max_r)) return kOutOfRange;
  range = static_cast<float>(depth);
  const double rxy = std::sqrt(rxy2);
  // Approximate coordinates; asin(z / r) = atan2(z, rxy).
  const double fx = (0.5 - fastAtan2(y, x) * (0.5 / kPi)) * k.w;
  const double fy = (1.0 - (fastAtan2(z, rxy) - k.fov_down) * k.inv_fov) * k.h;
  const int c0 = clampFloor(fx - k.col_margin, k.width), c1 = clampFloor(fx + k.col_margin, k.width);
  const int r0 = clampFloor(fy - k.row_margin, k.height), r1 = clampFloor(fy + k.row_margin, k.height);
  // On an axis, and for near-vertical points (where asin's conditioning differs from atan2's), or
  // within the margin of a border: the exact formula decides.
  if (c0 != c1 || r0 != r1 || x == 0 || y == 0 || !(rxy > 1e-6 * std::fabs(z))) return kExactPixel;
  pixel = r0 * k.width + c0;
  return kPixel;
}

void classifyScalar(const float* pts, std::size_t n, const Constants& k, std::int32_t* pixel, float* range,
                    std::uint8_t* status) {
  for (std::size_t i = 0; i < n; ++i) {
    pixel[i] = 0;
    range[i] = 0;
    status[i] = classifyOne(pts + 5 * i, k, pixel[i], range[i]);
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LCPR_RANGE_AVX2 1

/// fastAtan2, four lanes at a time (same operations, same results).
__attribute__((target("avx2"))) inline __m256d atan2Avx2(__m256d y, __m256d x) {
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d ax = _mm256_andnot_pd(sign, x), ay = _mm256_andnot_pd(sign, y);
  const __m256d a = _mm256_div_pd(_mm256_min_pd(ax, ay), _mm256_max_pd(ax, ay));
  const __m256d s = _mm256_mul_pd(a, a);
  __m256d p = _mm256_set1_pd(kFastAtanCoeffs[7]);
  for (int i = 6; i >= 0; --i) p = _mm256_add_pd(_mm256_mul_pd(p, s), _mm256_set1_pd(kFastAtanCoeffs[i]));
  __m256d r = _mm256_mul_pd(a, p);
  r = _mm256_blendv_pd(r, _mm256_sub_pd(_mm256_set1_pd(kHalfPi), r), _mm256_cmp_pd(ay, ax, _CMP_GT_OQ));
  r = _mm256_blendv_pd(r, _mm256_sub_pd(_mm256_set1_pd(kPi), r),
                       _mm256_cmp_pd(x, _mm256_setzero_pd(), _CMP_LT_OQ));
  return _mm256_blendv_pd(r, _mm256_xor_pd(r, sign), _mm256_cmp_pd(y, _mm256_setzero_pd(), _CMP_LT_OQ));
}

__attribute__((target("avx2"))) inline __m256d clampFloorAvx2(__m256d v, __m256d n_minus_1) {
  return _mm256_min_pd(_mm256_max_pd(_mm256_floor_pd(v), _mm256_setzero_pd()), n_minus_1);
}

/// classifyScalar, four points at a time (same statuses, pixels and ranges; no FMA, so every
/// exact quantity rounds as in the scalar code).
__attribute__((target("avx2"))) void classifyAvx2(const float* pts, std::size_t n, const Constants& k,
                                                  std::int32_t* pixel, float* range, std::uint8_t* status) {
  const __m256d sign = _mm256_set1_pd(-0.0), zero = _mm256_setzero_pd();
  const __m256d big = _mm256_set1_pd(std::numeric_limits<double>::max());
  const __m256d c = _mm256_set1_pd(k.c), s = _mm256_set1_pd(k.s), box = _mm256_set1_pd(k.box);
  const __m256d min_r = _mm256_set1_pd(k.min_r), max_r = _mm256_set1_pd(k.max_r);
  const __m256d w1 = _mm256_set1_pd(k.width - 1.0), h1 = _mm256_set1_pd(k.height - 1.0);
  const __m256d cm = _mm256_set1_pd(k.col_margin), rm = _mm256_set1_pd(k.row_margin);
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const float* p = pts + 5 * i;
    const __m256d x0 = _mm256_cvtps_pd(_mm_setr_ps(p[0], p[5], p[10], p[15]));
    const __m256d y0 = _mm256_cvtps_pd(_mm_setr_ps(p[1], p[6], p[11], p[16]));
    const __m256d z = _mm256_cvtps_pd(_mm_setr_ps(p[2], p[7], p[12], p[17]));
    const __m256d ax0 = _mm256_andnot_pd(sign, x0), ay0 = _mm256_andnot_pd(sign, y0);
    const __m256d finite =
        _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(ax0, big, _CMP_LE_OQ), _mm256_cmp_pd(ay0, big, _CMP_LE_OQ)),
                      _mm256_cmp_pd(_mm256_andnot_pd(sign, z), big, _CMP_LE_OQ));
    const __m256d inbox =
        _mm256_and_pd(_mm256_cmp_pd(ax0, box, _CMP_LT_OQ), _mm256_cmp_pd(ay0, box, _CMP_LT_OQ));
    const __m256d x = _mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(c, x0), _mm256_mul_pd(s, y0)), zero);
    const __m256d y = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(s, x0), _mm256_mul_pd(c, y0)), zero);
    const __m256d rxy2 = _mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y));
    const __m256d depth = _mm256_sqrt_pd(_mm256_add_pd(rxy2, _mm256_mul_pd(z, z)));
    const __m256d inrange =
        _mm256_and_pd(_mm256_cmp_pd(depth, min_r, _CMP_GT_OQ), _mm256_cmp_pd(depth, max_r, _CMP_LT_OQ));
    const __m256d rxy = _mm256_sqrt_pd(rxy2);
    const __m256d fx = _mm256_mul_pd(
        _mm256_sub_pd(_mm256_set1_pd(0.5), _mm256_mul_pd(atan2Avx2(y, x), _mm256_set1_pd(0.5 / kPi))),
        _mm256_set1_pd(k.w));
    const __m256d fy = _mm256_mul_pd(
        _mm256_sub_pd(_mm256_set1_pd(1.0),
                      _mm256_mul_pd(_mm256_sub_pd(atan2Avx2(z, rxy), _mm256_set1_pd(k.fov_down)),
                                    _mm256_set1_pd(k.inv_fov))),
        _mm256_set1_pd(k.h));
    const __m256d c0 = clampFloorAvx2(_mm256_sub_pd(fx, cm), w1),
                  c1 = clampFloorAvx2(_mm256_add_pd(fx, cm), w1);
    const __m256d r0 = clampFloorAvx2(_mm256_sub_pd(fy, rm), h1),
                  r1 = clampFloorAvx2(_mm256_add_pd(fy, rm), h1);
    __m256d safe = _mm256_and_pd(_mm256_cmp_pd(c0, c1, _CMP_EQ_OQ), _mm256_cmp_pd(r0, r1, _CMP_EQ_OQ));
    safe = _mm256_and_pd(
        safe, _mm256_and_pd(_mm256_cmp_pd(x, zero, _CMP_NEQ_OQ), _mm256_cmp_pd(y, zero, _CMP_NEQ_OQ)));
    safe = _mm256_and_pd(
        safe, _mm256_cmp_pd(rxy, _mm256_mul_pd(_mm256_set1_pd(1e-6), _mm256_andnot_pd(sign, z)), _CMP_GT_OQ));
    const __m256d pix = _mm256_add_pd(_mm256_mul_pd(r0, _mm256_set1_pd(k.w)), c0);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(pixel + i), _mm256_cvttpd_epi32(pix));
    _mm_storeu_ps(range + i, _mm256_cvtpd_ps(depth));
    const int mf = _mm256_movemask_pd(finite), mb = _mm256_movemask_pd(inbox);
    const int mr = _mm256_movemask_pd(inrange), ms = _mm256_movemask_pd(safe);
    for (int j = 0; j < 4; ++j) {
      const int f = (mf >> j) & 1, b = (mb >> j) & 1, r = (mr >> j) & 1, sf = (ms >> j) & 1;
      status[i + j] = static_cast<std::uint8_t>(!f   ? kNonFinite
                                                : b  ? kInBox
                                                : !r ? kOutOfRange
                                                : sf ? kPixel
                                                     : kExactPixel);
    }
  }
  classifyScalar(pts + 5 * i, n - i, k, pixel + i, range + i, status + i);
}
#endif

/// classifyAvx2 where the CPU has AVX2, else classifyScalar.
void classify(const float* pts, std::size_t n, const Constants& k, std::int32_t* pixel, float* range,
              std::uint8_t* status) {
#ifdef LCPR_RANGE_AVX2
  static const bool avx2 = CpuFeatures::current().avx2;
  if (avx2) return classifyAvx2(pts, n, k, pixel, range, status);
#endif
  classifyScalar(pts, n, k, pixel, range, status);
}

}  // namespace

void RangeProjectionSettings::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    return Error("range projection setting " + field + ": " + why);
  };
  if (height <= 0 || height > 65536) throw bad("height", "must be 1..65536, got " + std::to_string(height));
  if (width <= 0 || width > 65536) throw bad("width", "must be 1..65536, got " + std::to_string(width));
  if (!std::isfinite(fov_up_deg) || !std::isfinite(fov_down_deg) || fov_up_deg > 90 || fov_down_deg < -90 ||
      !(fov_up_deg > fov_down_deg))
    throw bad("fov", "need -90 <= fov_down < fov_up <= 90 degrees, got fov_up " + std::to_string(fov_up_deg) +
                         ", fov_down " + std::to_string(fov_down_deg));
  if (!std::isfinite(min_range) || min_range < 0) throw bad("min_range", "must be finite and >= 0");
  if (!std::isfinite(max_range) || !(max_range > min_range))
    throw bad("max_range", "must be finite and > min_range");
  if (!std::isfinite(close_box_half) || close_box_half < 0)
    throw bad("close_box_half", "must be finite and >= 0");
  if (!std::isfinite(yaw_offset_deg)) throw bad("yaw_offset", "must be finite");
}

RangeProjection::RangeProjection(const RangeProjectionSettings& settings) : settings_(settings) {
  settings_.validate();
  // As the reference's eulerAngles2rotationMat: degrees * pi / 180.0, then cos and sin.
  const double yaw = settings_.yaw_offset_deg * kPi / 180.0;
  cos_yaw_ = std::cos(yaw);
  sin_yaw_ = std::sin(yaw);
  // The reference: fov_up / 180.0 * pi, fov = |fov_down| + |fov_up|, row offset pitch + |fov_down|.
  // fov_up - fov_down and pitch - fov_down are the same numbers bit for bit when fov_down <= 0 <=
  // fov_up, and stay correct for a field of view entirely above or below the horizon.
  const double up = settings_.fov_up_deg / 180.0 * kPi;
  fov_down_rad_ = settings_.fov_down_deg / 180.0 * kPi;
  fov_rad_ = up - fov_down_rad_;
  // Pixel coordinate per radian times the angle bound, plus room for the rounding of the exact
  // formula itself (a few ulps of the coordinate).
  col_margin_ = settings_.width / (2 * kPi) * kAngleErrorBound + settings_.width * 1e-14;
  row_margin_ = settings_.height / fov_rad_ * kAngleErrorBound + settings_.height * 1e-14;
}

RangeProjectionResult RangeProjection::project(const PointCloud& cloud) const {
  const auto& st = settings_;
  const Constants k{cos_yaw_,      sin_yaw_,    st.close_box_half, st.min_range,     st.max_range,
                    fov_down_rad_, fov_rad_,    1.0 / fov_rad_,    double(st.width), double(st.height),
                    col_margin_,   row_margin_, st.width,          st.height};
  const std::size_t n = cloud.size(), pixels = static_cast<std::size_t>(st.height) * st.width;

  RangeProjectionResult res;
  res.points_in = n;
  // Spare slots at the end take the writes of dropped points, so the scatter has no branch (eight,
  // so that consecutive dropped points do not wait on each other).
  constexpr std::size_t kSpare = 8;
  res.image.height = st.height;
  res.image.width = st.width;
  res.image.data.assign(pixels + kSpare, std::numeric_limits<float>::infinity());
  float* img = res.image.data.data();

  constexpr std::size_t kBlock = 512;
  std::int32_t pixel[kBlock];
  float range[kBlock];
  std::uint8_t status[kBlock];
  std::size_t counts[5] = {0, 0, 0, 0, 0};
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t m = std::min(kBlock, n - b);
    const float* pts = cloud.point(b);
    classify(pts, m, k, pixel, range, status);
    std::size_t exact = 0, kept = 0, box = 0, non_finite = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const std::uint8_t si = status[i];
      if (si == kExactPixel) pixel[i] = exactPixel(pts + 5 * i, k);  // rare
      exact += si == kExactPixel;
      kept += si >= kPixel;
      box += si == kInBox;
      non_finite += si == kNonFinite;
      const std::size_t at = si >= kPixel ? static_cast<std::size_t>(pixel[i]) : pixels + (i % kSpare);
      img[at] = std::min(img[at], range[i]);  // the closest point wins
    }
    counts[kExactPixel] += exact;
    counts[kPixel] += kept - exact;
    counts[kInBox] += box;
    counts[kNonFinite] += non_finite;
    counts[kOutOfRange] += m - kept - box - non_finite;
  }
  res.image.data.resize(pixels);
  for (float& v : res.image.data) v = v == std::numeric_limits<float>::infinity() ? -1.0f : v;

  res.dropped_non_finite = counts[kNonFinite];
  res.dropped_close_box = counts[kInBox];
  res.dropped_out_of_range = counts[kOutOfRange];
  res.projected = counts[kPixel] + counts[kExactPixel];
  return res;
}

}  // namespace lcpr
