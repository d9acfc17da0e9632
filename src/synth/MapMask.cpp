#include "synth/MapMask.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <vector>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr::synth {
namespace {

struct Capsule {
  Vec2 a, b;
  double radius;
};

// The x-interval where the horizontal line at y meets a capsule (segment a-b swept by a disc);
// false if it misses. The capsule is convex, so the union of the line's intervals with the two
// end discs and the middle rectangle is one interval.
bool capsuleSpan(const Capsule& c, double y, double& x0, double& x1) {
  x0 = 1e300;
  x1 = -1e300;
  for (const Vec2& e : {c.a, c.b}) {
    const double dy = y - e.y;
    if (std::abs(dy) > c.radius) continue;
    const double w = std::sqrt(c.radius * c.radius - dy * dy);
    x0 = std::min(x0, e.x - w);
    x1 = std::max(x1, e.x + w);
  }
  const Vec2 d = c.b - c.a;
  const double len = d.norm();
  if (len > 1e-9) {
    const Vec2 u = d * (1.0 / len), n = u.left();
    // Constraints on x for p = (x, y): 0 <= (p - a).u <= len and |(p - a).n| <= radius.
    double lo = -1e300, hi = 1e300;
    auto clip = [&](double coef, double offset, double cmin, double cmax) {
      // cmin <= coef * x + offset <= cmax
      if (std::abs(coef) < 1e-12) {
        if (offset < cmin || offset > cmax) hi = lo - 1.0;
        return;
      }
      double t0 = (cmin - offset) / coef, t1 = (cmax - offset) / coef;
      if (t0 > t1) std::swap(t0, t1);
      lo = std::max(lo, t0);
      hi = std::min(hi, t1);
    };
    clip(u.x, (y - c.a.y) * u.y - c.a.x * u.x, 0.0, len);
    clip(n.x, (y - c.a.y) * n.y - c.a.x * n.x, -c.radius, c.radius);
    if (lo <= hi) {
      x0 = std::min(x0, lo);
      x1 = std::max(x1, hi);
    }
  }
  return x0 <= x1;
}

struct PngWriter {
  std::FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngWriter() {
    if (png) png_destroy_write_struct(&png, info ? &info : nullptr);
    if (file) std::fclose(file);
  }
};

// The drivable area as capsules (road segments swept by the carriageway's half width, and the
// junction discs), bucketed by 8 m bands of y so that each row looks at a few.
struct Capsules {
  static constexpr double kBand = 8.0;
  std::vector<Capsule> caps;
  std::vector<std::vector<int>> by_band;

  Capsules(const StreetNetwork& net, double size) {
    for (const Road& r : net.roads)
      for (std::size_t i = 0; i + 1 < r.points.size(); ++i)
        caps.push_back({r.points[i], r.points[i + 1], r.halfWidth()});
    for (const RoadNode& node : net.nodes) caps.push_back({node.position, node.position, node.radius});
    const int bands = static_cast<int>(std::ceil(size / kBand)) + 1;
    by_band.resize(bands);
    for (int k = 0; k < static_cast<int>(caps.size()); ++k) {
      const double y0 = std::min(caps[k].a.y, caps[k].b.y) - caps[k].radius;
      const double y1 = std::max(caps[k].a.y, caps[k].b.y) + caps[k].radius;
      for (int b = std::max(0, static_cast<int>(y0 / kBand));
           b <= std::min(bands - 1, static_cast<int>(y1 / kBand)); ++b)
        by_band[b].push_back(k);
    }
  }

  // Sets the drivable pixels of the row at height y (pixel centres at (c + 0.5) * resolution).
  void fillRow(double y, double resolution, std::vector<png_byte>& row) const {
    std::fill(row.begin(), row.end(), 0);
    const int n = static_cast<int>(row.size());
    const int b = std::clamp(static_cast<int>(y / kBand), 0, static_cast<int>(by_band.size()) - 1);
    for (int k : by_band[b]) {
      double x0, x1;
      if (!capsuleSpan(caps[k], y, x0, x1)) continue;
      const int c0 = std::max(0, static_cast<int>(std::ceil(x0 / resolution - 0.5)));
      const int c1 = std::min(n - 1, static_cast<int>(std::floor(x1 / resolution - 0.5)));
      if (c0 <= c1) std::fill(row.begin() + c0, row.begin() + c1 + 1, 255);
    }
  }
};

}  // namespace

void MapMask::write(const std::filesystem::path& path, const StreetNetwork& net, double size) {
  const int n = static_cast<int>(std::ceil(size / kResolution));
  const Capsules capsules(net, size);
  const std::string where = path.string();
  const std::filesystem::path tmp = where + ".tmp";
  const PendingTempFile pending(tmp);  // removed if a signal stops the write
  PngWriter w;
  w.file = std::fopen(tmp.c_str(), "wb");
  if (!w.file) throw Error::at(where, "cannot create " + tmp.string());
  w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  w.info = w.png ? png_create_info_struct(w.png) : nullptr;
  if (!w.png || !w.info) throw Error::at(where, "libpng: cannot create a writer");
  std::vector<png_byte> row(static_cast<std::size_t>(n), 0);
  if (setjmp(png_jmpbuf(w.png))) throw Error::at(where, "libpng: write failed (disk full?)");
  png_init_io(w.png, w.file);
  png_set_compression_level(w.png, 6);
  png_set_filter(w.png, 0, PNG_FILTER_NONE);
  png_set_IHDR(w.png, w.info, static_cast<png_uint_32>(n), static_cast<png_uint_32>(n), 8,
               PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(w.png, w.info);
  for (int r = 0; r < n; ++r) {
    capsules.fillRow((n - r - 0.5) * kResolution, kResolution, row);
    png_write_row(w.png, row.data());
  }
  png_write_end(w.png, nullptr);
  if (std::fflush(w.file) != 0) throw Error::at(where, "write failed");
  std::fclose(w.file);
  w.file = nullptr;
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error::at(where, "rename failed: " + ec.message());
}

}  // namespace lcpr::synth
