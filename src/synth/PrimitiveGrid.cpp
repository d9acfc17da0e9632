#include "synth/PrimitiveGrid.hpp"

#include <algorithm>
#include <cmath>

namespace lcpr::synth {
namespace {

constexpr double kInf = 1e300;

// One 2-D DDA walker over square cells of size `cell` (Amanatides and Woo 1987). `inv` holds
// 1 / dir.x and 1 / dir.y (infinite for a zero component), computed once per ray.
struct Dda {
  int i, j, step_i, step_j;
  double t_next_x, t_next_y, t_delta_x, t_delta_y;

  Dda(const Ray& ray, const double inv[2], double t, double cell, double inv_cell, int i_lo, int i_hi,
      int j_lo, int j_hi) {
    const double px = ray.origin.x + ray.dir.x * t, py = ray.origin.y + ray.dir.y * t;
    i = std::clamp(static_cast<int>(std::floor(px * inv_cell)), i_lo, i_hi);
    j = std::clamp(static_cast<int>(std::floor(py * inv_cell)), j_lo, j_hi);
    init(ray.origin.x, ray.dir.x, inv[0], i, cell, step_i, t_next_x, t_delta_x);
    init(ray.origin.y, ray.dir.y, inv[1], j, cell, step_j, t_next_y, t_delta_y);
  }
  static void init(double o, double d, double inv, int idx, double cell, int& step, double& t_next,
                   double& t_delta) {
    if (d > 1e-15) {
      step = 1;
      t_delta = cell * inv;
      t_next = ((idx + 1) * cell - o) * inv;
    } else if (d < -1e-15) {
      step = -1;
      t_delta = -cell * inv;
      t_next = (idx * cell - o) * inv;
    } else {
      step = 0;
      t_delta = kInf;
      t_next = kInf;
    }
  }
  double exitT() const { return std::min(t_next_x, t_next_y); }
  void advance() {
    if (t_next_x < t_next_y) {
      i += step_i;
      t_next_x += t_delta_x;
    } else {
      j += step_j;
      t_next_y += t_delta_y;
    }
  }
};

// Lowest z of the ray over [t0, t1].
inline double lowestZ(const Ray& ray, double t0, double t1) {
  return ray.origin.z + ray.dir.z * (ray.dir.z > 0.0 ? t0 : t1);
}

}  // namespace

PrimitiveGrid::PrimitiveGrid(const std::vector<Primitive>& primitives, double size, double cell_size)
    : prims_(primitives), size_(size), cell_(cell_size) {
  nc_ = static_cast<int>(std::ceil(size / (cell_ * kCoarse)));
  n_ = nc_ * kCoarse;
  size_ = n_ * cell_;
  const std::size_t cells = static_cast<std::size_t>(n_) * n_;
  std::vector<std::uint32_t> count(cells + 1, 0);
  cell_top_.assign(cells, 0.0f);
  auto range = [&](const Primitive& p, int& i0, int& i1, int& j0, int& j1) {
    i0 = clampI(static_cast<int>(std::floor((p.cx - p.boundX()) / cell_)));
    i1 = clampI(static_cast<int>(std::floor((p.cx + p.boundX()) / cell_)));
    j0 = clampI(static_cast<int>(std::floor((p.cy - p.boundY()) / cell_)));
    j1 = clampI(static_cast<int>(std::floor((p.cy + p.boundY()) / cell_)));
  };
  for (const Primitive& p : prims_) {
    int i0, i1, j0, j1;
    range(p, i0, i1, j0, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const std::size_t c = static_cast<std::size_t>(j) * n_ + i;
        ++count[c + 1];
        cell_top_[c] = std::max(cell_top_[c], static_cast<float>(p.z1));
      }
    z_max_ = std::max(z_max_, p.z1);
  }
  start_.assign(cells + 1, 0);
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] = start_[c] + count[c + 1];
  ids_.assign(start_[cells], 0);
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::uint32_t k = 0; k < prims_.size(); ++k) {
    int i0, i1, j0, j1;
    range(prims_[k], i0, i1, j0, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) ids_[fill[static_cast<std::size_t>(j) * n_ + i]++] = k;
  }
  coarse_top_.assign(static_cast<std::size_t>(nc_) * nc_, 0.0f);
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < n_; ++i) {
      float& top = coarse_top_[static_cast<std::size_t>(j / kCoarse) * nc_ + i / kCoarse];
      top = std::max(top, cell_top_[static_cast<std::size_t>(j) * n_ + i]);
    }
}

bool PrimitiveGrid::walkCoarseCell(const Ray& ray, const double inv[2], int ci, int cj, double t_enter,
                                   double t_exit, double t_min, Hit& best) const {
  Dda dda(ray, inv, t_enter, cell_, 1.0 / cell_, ci * kCoarse, ci * kCoarse + kCoarse - 1, cj * kCoarse,
          cj * kCoarse + kCoarse - 1);
  double t0 = t_enter;
  Hit h;
  for (;;) {
    const double t1 = std::min(dda.exitT(), t_exit);
    const std::size_t c = static_cast<std::size_t>(dda.j) * n_ + dda.i;
    if (lowestZ(ray, t0, t1) <= cell_top_[c]) {
      for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k)
        if (prims_[ids_[k]].intersect(ray, t_min, best.t, h)) {
          best = h;
          best.primitive = static_cast<int>(ids_[k]);
        }
      if (best.t <= t1) return true;
    }
    if (t1 >= t_exit) return false;
    dda.advance();
    if (dda.i < ci * kCoarse || dda.i >= (ci + 1) * kCoarse || dda.j < cj * kCoarse ||
        dda.j >= (cj + 1) * kCoarse)
      return false;
    t0 = t1;
  }
}

bool PrimitiveGrid::intersect(const Ray& ray, double t_min, double t_max, Hit& hit) const {
  // Clip the ray to the grid's box [0, size]^2 x [-inf, z_max].
  double t0 = std::max(t_min, 0.0), t1 = t_max;
  const double o[2] = {ray.origin.x, ray.origin.y}, d[2] = {ray.dir.x, ray.dir.y};
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < 0.0 || o[a] > size_) return false;
      continue;
    }
    double ta = (0.0 - o[a]) / d[a], tb = (size_ - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (ray.dir.z > 0.0) {
    if (ray.origin.z > z_max_) return false;
    t1 = std::min(t1, (z_max_ - ray.origin.z) / ray.dir.z);
  } else if (ray.origin.z > z_max_) {
    if (ray.dir.z >= 0.0) return false;
    t0 = std::max(t0, (z_max_ - ray.origin.z) / ray.dir.z);
  }
  if (t0 >= t1) return false;

  const double coarse = cell_ * kCoarse;
  const double inv[2] = {1.0 / ray.dir.x, 1.0 / ray.dir.y};
  Dda dda(ray, inv, t0, coarse, 1.0 / coarse, 0, nc_ - 1, 0, nc_ - 1);
  Hit best;
  best.t = t1;
  double te = t0;
  for (;;) {
    const double tx = std::min(dda.exitT(), t1);
    if (lowestZ(ray, te, tx) <= coarse_top_[static_cast<std::size_t>(dda.j) * nc_ + dda.i] &&
        walkCoarseCell(ray, inv, dda.i, dda.j, te, tx, t_min, best))
      break;
    if (best.primitive >= 0 && best.t <= tx) break;
    if (tx >= t1) break;
    dda.advance();
    if (dda.i < 0 || dda.j < 0 || dda.i >= nc_ || dda.j >= nc_) break;
    te = tx;
  }
  if (best.primitive < 0) return false;
  hit = best;
  return true;
}

}  // namespace lcpr::synth
