// Pillow's bilinear resampling, written here because no Debian library reproduces its pixels:
// OpenCV's INTER_LINEAR and INTER_AREA, libjpeg's DCT scaling and libswscale all use other
// filters, supports or rounding, while the reference network was trained on exactly these bytes.
// The arithmetic follows Pillow 9.x src/libImaging/Resample.c (precompute_coeffs,
// normalize_coeffs_8bpc, ImagingResampleHorizontal_8bpc / Vertical_8bpc, ImagingResampleInner).
// The AVX2 kernels reorder the same exact 32-bit integer sums, so they give the same bytes.
#include "core/PilResize.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/CpuFeatures.hpp"
#include "core/Error.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define LCPR_PIL_AVX2 1
#endif

namespace lcpr {
namespace {

// Pillow: 8 bits for the result, 2 for overflow of negative lobes (none for bilinear).
constexpr int kPrecisionBits = 32 - 8 - 2;
constexpr std::int32_t kHalf = 1 << (kPrecisionBits - 1);

/// Filter coefficients for one axis, in Pillow's layout.
struct Coeffs {
  int ksize = 0;                ///< coefficients reserved per output sample
  std::vector<int> bounds;      ///< per output sample: first input index, number of taps
  std::vector<std::int32_t> k;  ///< out_size * ksize fixed-point weights (zero past the taps)
};

double bilinearFilter(double x) {
  if (x < 0.0) x = -x;
  if (x < 1.0) return 1.0 - x;
  return 0.0;
}

/// precompute_coeffs + normalize_coeffs_8bpc for the box [0, in_size] (what resize() passes).
Coeffs precompute(int in_size, int out_size) {
  const float in0 = 0.0f, in1 = static_cast<float>(in_size);
  double filterscale, scale;
  filterscale = scale = static_cast<double>(in1 - in0) / out_size;
  if (filterscale < 1.0) filterscale = 1.0;
  const double support = 1.0 * filterscale;  // the bilinear filter's support is 1
  Coeffs c;
  c.ksize = static_cast<int>(std::ceil(support)) * 2 + 1;
  if (out_size > INT_MAX / (c.ksize * static_cast<int>(sizeof(double))))
    throw Error("PIL resize: " + std::to_string(in_size) + " -> " + std::to_string(out_size) +
                " is too large");
  c.bounds.resize(2 * static_cast<std::size_t>(out_size));
  c.k.assign(static_cast<std::size_t>(out_size) * c.ksize, 0);
  std::vector<double> w(c.ksize);
  for (int xx = 0; xx < out_size; ++xx) {
    const double center = in0 + (xx + 0.5) * scale;
    double ww = 0.0;
    const double ss = 1.0 / filterscale;
    int xmin = static_cast<int>(center - support + 0.5);  // Pillow's rounding: truncation
    if (xmin < 0) xmin = 0;
    int xmax = static_cast<int>(center + support + 0.5);
    if (xmax > in_size) xmax = in_size;
    xmax -= xmin;
    for (int x = 0; x < xmax; ++x) {
      w[x] = bilinearFilter((x + xmin - center + 0.5) * ss);
      ww += w[x];
    }
    for (int x = 0; x < xmax; ++x) {
      if (ww != 0.0) w[x] /= ww;
      // normalize_coeffs_8bpc
      c.k[static_cast<std::size_t>(xx) * c.ksize + x] =
          w[x] < 0 ? static_cast<std::int32_t>(-0.5 + w[x] * (1 << kPrecisionBits))
                   : static_cast<std::int32_t>(0.5 + w[x] * (1 << kPrecisionBits));
    }
    c.bounds[2 * xx] = xmin;
    c.bounds[2 * xx + 1] = xmax;
  }
  return c;
}

/// clip8: the top bits of the sum, clamped into 0..255.
inline std::uint8_t clip8(std::int32_t ss) {
  const std::int32_t v = ss >> kPrecisionBits;
  return static_cast<std::uint8_t>(v < 0 ? 0 : v > 255 ? 255 : v);
}

/// Horizontal pass: rows [y0, y0 + rows) of src (row_in bytes a row, C channels) into dst
/// (rows x out_w x C).
void horizontalScalar(const std::uint8_t* src, std::size_t row_in, int C, int y0, int rows, const Coeffs& h,
                      int out_w, std::uint8_t* dst) {
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* in = src + static_cast<std::size_t>(y0 + y) * row_in;
    std::uint8_t* out = dst + static_cast<std::size_t>(y) * out_w * C;
    for (int xx = 0; xx < out_w; ++xx) {
      const int xmin = h.bounds[2 * xx], xn = h.bounds[2 * xx + 1];
      const std::int32_t* k = &h.k[static_cast<std::size_t>(xx) * h.ksize];
      for (int c = 0; c < C; ++c) {
        std::int32_t ss = kHalf;
        for (int x = 0; x < xn; ++x) ss += in[(x + xmin) * C + c] * k[x];
        out[xx * C + c] = clip8(ss);
      }
    }
  }
}

/// Vertical pass: out row yy from input rows bounds[2 yy] - shift ... (row_bytes bytes a row).
void verticalScalar(const std::uint8_t* src, std::size_t row_bytes, const Coeffs& v, int shift, int out_h,
                    std::uint8_t* dst) {
  for (int yy = 0; yy < out_h; ++yy) {
    const int ymin = v.bounds[2 * yy] - shift, yn = v.bounds[2 * yy + 1];
    const std::int32_t* k = &v.k[static_cast<std::size_t>(yy) * v.ksize];
    std::uint8_t* out = dst + static_cast<std::size_t>(yy) * row_bytes;
    for (std::size_t j = 0; j < row_bytes; ++j) {
      std::int32_t ss = kHalf;
      for (int y = 0; y < yn; ++y) ss += src[static_cast<std::size_t>(ymin + y) * row_bytes + j] * k[y];
      out[j] = clip8(ss);
    }
  }
}

#ifdef LCPR_PIL_AVX2

/// 16 x 16 byte transpose: out[q] (16 bytes) = byte q of each of the 16 inputs.
__attribute__((target("avx2"))) inline void transpose16(const __m128i (&a)[16], __m128i (&w)[16]) {
  __m128i t[16], u[16], v[16];
  for (int i = 0; i < 8; ++i) {  // pairs of rows, 16-bit elements per column
    t[2 * i] = _mm_unpacklo_epi8(a[2 * i], a[2 * i + 1]);
    t[2 * i + 1] = _mm_unpackhi_epi8(a[2 * i], a[2 * i + 1]);
  }
  for (int g = 0; g < 4; ++g) {  // quads of rows, 32-bit elements
    u[4 * g + 0] = _mm_unpacklo_epi16(t[4 * g + 0], t[4 * g + 2]);
    u[4 * g + 1] = _mm_unpackhi_epi16(t[4 * g + 0], t[4 * g + 2]);
    u[4 * g + 2] = _mm_unpacklo_epi16(t[4 * g + 1], t[4 * g + 3]);
    u[4 * g + 3] = _mm_unpackhi_epi16(t[4 * g + 1], t[4 * g + 3]);
  }
  for (int h = 0; h < 2; ++h)  // octets of rows, 64-bit elements
    for (int m = 0; m < 4; ++m) {
      v[8 * h + 2 * m] = _mm_unpacklo_epi32(u[8 * h + m], u[8 * h + 4 + m]);
      v[8 * h + 2 * m + 1] = _mm_unpackhi_epi32(u[8 * h + m], u[8 * h + 4 + m]);
    }
  for (int p = 0; p < 8; ++p) {  // all 16 rows
    w[2 * p] = _mm_unpacklo_epi64(v[p], v[8 + p]);
    w[2 * p + 1] = _mm_unpackhi_epi64(v[p], v[8 + p]);
  }
}

/// 16 signed 32-bit sums (rows 0-7 in lo, 8-15 in hi) -> 16 bytes, with clip8's rounding and clamp.
__attribute__((target("avx2"))) inline __m128i packSums(__m256i lo, __m256i hi) {
  const __m256i p = _mm256_permute4x64_epi64(
      _mm256_packus_epi32(_mm256_srai_epi32(lo, kPrecisionBits), _mm256_srai_epi32(hi, kPrecisionBits)),
      0xD8);
  return _mm_packus_epi16(_mm256_castsi256_si128(p), _mm256_extracti128_si256(p, 1));
}

/// The horizontal taps for one block of 16 rows held transposed: T[j * 16 + r] is byte column j
/// of row r. Writes O[(xx * C + c) * 16 + r].
template <int C>
__attribute__((target("avx2"))) void horizontalBlockAvx2(const std::uint8_t* T, const Coeffs& h, int out_w,
                                                         std::uint8_t* O) {
  for (int xx = 0; xx < out_w; ++xx) {
    const int xmin = h.bounds[2 * xx], xn = h.bounds[2 * xx + 1];
    const std::int32_t* k = &h.k[static_cast<std::size_t>(xx) * h.ksize];
    __m256i acc[C][2];
    for (int c = 0; c < C; ++c) acc[c][0] = acc[c][1] = _mm256_set1_epi32(kHalf);
    const std::uint8_t* base = T + static_cast<std::size_t>(xmin) * C * 16;
    for (int t = 0; t < xn; ++t) {
      const __m256i kv = _mm256_set1_epi32(k[t]);
      for (int c = 0; c < C; ++c) {
        const std::uint8_t* col = base + (t * C + c) * 16;
        const __m256i lo = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(col)));
        const __m256i hi = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(col + 8)));
        acc[c][0] = _mm256_add_epi32(acc[c][0], _mm256_mullo_epi32(lo, kv));
        acc[c][1] = _mm256_add_epi32(acc[c][1], _mm256_mullo_epi32(hi, kv));
      }
    }
    for (int c = 0; c < C; ++c)
      _mm_storeu_si128(reinterpret_cast<__m128i*>(O + (xx * C + c) * 16), packSums(acc[c][0], acc[c][1]));
  }
}

/// horizontalScalar in blocks of 16 rows: transpose the block (rows become SIMD lanes), run the
/// taps with every lane sharing one coefficient, transpose back.
template <int C>
__attribute__((target("avx2"))) void horizontalAvx2(const std::uint8_t* src, std::size_t row_in, int y0,
                                                    int rows, const Coeffs& h, int out_w, std::uint8_t* dst) {
  const std::size_t in_bytes = row_in, out_bytes = static_cast<std::size_t>(out_w) * C;
  std::vector<std::uint8_t> T(in_bytes * 16), O(out_bytes * 16), zero_row(in_bytes, 0);
  for (int r0 = 0; r0 < rows; r0 += 16) {
    const int R = std::min(16, rows - r0);
    const std::uint8_t* rp[16];
    for (int i = 0; i < 16; ++i)
      rp[i] = i < R ? src + static_cast<std::size_t>(y0 + r0 + i) * row_in : zero_row.data();
    std::size_t j = 0;
    for (; j + 16 <= in_bytes; j += 16) {
      __m128i a[16], w[16];
      for (int i = 0; i < 16; ++i) a[i] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(rp[i] + j));
      transpose16(a, w);
      for (int q = 0; q < 16; ++q) _mm_storeu_si128(reinterpret_cast<__m128i*>(&T[(j + q) * 16]), w[q]);
    }
    for (; j < in_bytes; ++j)
      for (int i = 0; i < 16; ++i) T[j * 16 + i] = rp[i][j];

    horizontalBlockAvx2<C>(T.data(), h, out_w, O.data());

    std::uint8_t* out = dst + static_cast<std::size_t>(r0) * out_bytes;
    j = 0;
    for (; j + 16 <= out_bytes; j += 16) {
      __m128i a[16], w[16];
      for (int q = 0; q < 16; ++q) a[q] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&O[(j + q) * 16]));
      transpose16(a, w);
      for (int i = 0; i < R; ++i) _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i * out_bytes + j), w[i]);
    }
    for (; j < out_bytes; ++j)
      for (int i = 0; i < R; ++i) out[i * out_bytes + j] = O[j * 16 + i];
  }
}

/// verticalScalar, 32 output bytes at a time.
__attribute__((target("avx2"))) void verticalAvx2(const std::uint8_t* src, std::size_t row_bytes,
                                                  const Coeffs& v, int shift, int out_h, std::uint8_t* dst) {
  for (int yy = 0; yy < out_h; ++yy) {
    const int ymin = v.bounds[2 * yy] - shift, yn = v.bounds[2 * yy + 1];
    const std::int32_t* k = &v.k[static_cast<std::size_t>(yy) * v.ksize];
    std::uint8_t* out = dst + static_cast<std::size_t>(yy) * row_bytes;
    const std::uint8_t* first = src + static_cast<std::size_t>(ymin) * row_bytes;
    std::size_t j = 0;
    for (; j + 32 <= row_bytes; j += 32) {
      __m256i acc[4];
      for (auto& a : acc) a = _mm256_set1_epi32(kHalf);
      for (int y = 0; y < yn; ++y) {
        const __m256i kv = _mm256_set1_epi32(k[y]);
        const std::uint8_t* row = first + static_cast<std::size_t>(y) * row_bytes + j;
        for (int q = 0; q < 4; ++q) {
          const __m256i px =
              _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(row + 8 * q)));
          acc[q] = _mm256_add_epi32(acc[q], _mm256_mullo_epi32(px, kv));
        }
      }
      const __m128i a = packSums(acc[0], acc[1]), b = packSums(acc[2], acc[3]);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + j), a);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + j + 16), b);
    }
    for (; j < row_bytes; ++j) {
      std::int32_t ss = kHalf;
      for (int y = 0; y < yn; ++y) ss += first[static_cast<std::size_t>(y) * row_bytes + j] * k[y];
      out[j] = clip8(ss);
    }
  }
}

bool haveAvx2() {
  static const bool avx2 = CpuFeatures::current().avx2;
  return avx2;
}

#endif  // LCPR_PIL_AVX2

void horizontal(const std::uint8_t* src, std::size_t row_in, int C, int y0, int rows, const Coeffs& h,
                int out_w, std::uint8_t* dst, bool simd) {
#ifdef LCPR_PIL_AVX2
  if (simd) {
    switch (C) {
      case 1:
        return horizontalAvx2<1>(src, row_in, y0, rows, h, out_w, dst);
      case 2:
        return horizontalAvx2<2>(src, row_in, y0, rows, h, out_w, dst);
      case 3:
        return horizontalAvx2<3>(src, row_in, y0, rows, h, out_w, dst);
      case 4:
        return horizontalAvx2<4>(src, row_in, y0, rows, h, out_w, dst);
      default:
        break;
    }
  }
#else
  (void)simd;
#endif
  horizontalScalar(src, row_in, C, y0, rows, h, out_w, dst);
}

void vertical(const std::uint8_t* src, std::size_t row_bytes, const Coeffs& v, int shift, int out_h,
              std::uint8_t* dst, bool simd) {
#ifdef LCPR_PIL_AVX2
  if (simd) return verticalAvx2(src, row_bytes, v, shift, out_h, dst);
#else
  (void)simd;
#endif
  verticalScalar(src, row_bytes, v, shift, out_h, dst);
}

}  // namespace

ImageU8 pilResizeBilinear(const ImageU8& src, int height, int width, PilResizeKernel kernel) {
  if (src.data.size() !=
      static_cast<std::size_t>(std::max(src.height, 0)) * std::max(src.width, 0) * src.channels)
    throw Error("PIL resize: the image's data does not hold H x W x C bytes");
  return pilResizeBilinear(src.data.data(), src.height, src.width, src.channels, height, width, kernel);
}

ImageU8 pilResizeBilinear(const std::uint8_t* src, int src_height, int src_width, int channels, int height,
                          int width, PilResizeKernel kernel) {
  if (src_height <= 0 || src_width <= 0 || channels < 1 || channels > 4 || src == nullptr)
    throw Error("PIL resize: the input must be a non-empty H x W x C image with C in 1..4");
  if (height <= 0 || width <= 0)
    throw Error("PIL resize: the size must be positive, got " + std::to_string(height) + "x" +
                std::to_string(width));
  const int C = channels;
  const std::size_t src_row = static_cast<std::size_t>(src_width) * C;
  if (height == src_height && width == src_width) {  // Image.resize returns a copy
    ImageU8 copy(height, width, C);
    std::memcpy(copy.data.data(), src, copy.size());
    return copy;
  }

#ifdef LCPR_PIL_AVX2
  const bool simd = kernel == PilResizeKernel::kAuto && haveAvx2();
#else
  const bool simd = false;
  (void)kernel;
#endif
  const Coeffs cv = precompute(src_height, height);
  // ImagingResampleInner: the horizontal pass covers only the rows the vertical pass reads.
  const int ybox_first = cv.bounds[0];
  const int ybox_last = cv.bounds[2 * height - 2] + cv.bounds[2 * height - 1];

  ImageU8 out(height, width, C);
  if (width == src_width) {
    vertical(src, src_row, cv, 0, height, out.data.data(), simd);
    return out;
  }
  const Coeffs ch = precompute(src_width, width);
  const int temp_rows = ybox_last - ybox_first;
  const std::size_t temp_row = static_cast<std::size_t>(width) * C;
  if (height == src_height) {
    horizontal(src, src_row, C, ybox_first, temp_rows, ch, width, out.data.data(), simd);
    return out;
  }
  // Every byte of the intermediate is written before it is read: no need to zero it.
  std::unique_ptr<std::uint8_t[]> temp(new std::uint8_t[temp_row * temp_rows]);
  horizontal(src, src_row, C, ybox_first, temp_rows, ch, width, temp.get(), simd);
  vertical(temp.get(), temp_row, cv, ybox_first, height, out.data.data(), simd);
  return out;
}

}  // namespace lcpr
