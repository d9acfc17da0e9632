#pragma once
#include <cstdint>
#include <vector>

#include "synth/Hit.hpp"
#include "synth/Primitive.hpp"
#include "synth/Ray.hpp"

namespace lcpr::synth {

/// The acceleration structure of the ray caster: a two-level uniform grid over the ground plane
/// (the world is 2.5-D: everything stands on z = 0 and is at most a few tens of metres tall).
/// Each fine cell lists the primitives whose footprint overlaps it and the tallest top among
/// them; each coarse cell (8 x 8 fine cells) keeps the tallest top of its fine cells. A ray walks
/// the coarse cells with a 2-D DDA (Amanatides and Woo) and descends into a coarse cell only if
/// its height range there reaches below the cell's tallest top, so rays towards the sky skip the
/// city in a few steps, and rays at street level test only the few primitives of the cells they
/// cross. A uniform grid rather than a BVH because the scene is flat, dense and evenly spread.
class PrimitiveGrid {
 public:
  /// Indexes `primitives` (kept by reference: they must outlive the grid) over [0, size]^2.
  PrimitiveGrid(const std::vector<Primitive>& primitives, double size, double cell_size = 4.0);

  /// Closest primitive hit with t in (t_min, t_max); false if none.
  bool intersect(const Ray& ray, double t_min, double t_max, Hit& hit) const;

  /// Calls f(index) for every primitive whose footprint cell lies within `radius` of (x, y)
  /// (a primitive may be reported more than once).
  template <typename F>
  void forEachNear(double x, double y, double radius, F&& f) const {
    const int i0 = clampI(static_cast<int>((x - radius) / cell_)),
              i1 = clampI(static_cast<int>((x + radius) / cell_));
    const int j0 = clampI(static_cast<int>((y - radius) / cell_)),
              j1 = clampI(static_cast<int>((y + radius) / cell_));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const std::size_t c = static_cast<std::size_t>(j) * n_ + i;
        for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k) f(static_cast<int>(ids_[k]));
      }
  }

  double maxHeight() const { return z_max_; }

 private:
  static constexpr int kCoarse = 8;  // fine cells per coarse cell, per axis
  int clampI(int i) const { return i < 0 ? 0 : (i >= n_ ? n_ - 1 : i); }
  bool walkCoarseCell(const Ray& ray, const double inv[2], int ci, int cj, double t_enter, double t_exit,
                      double t_min, Hit& best) const;

  const std::vector<Primitive>& prims_;
  double size_ = 0.0, cell_ = 4.0;
  int n_ = 0;   // fine cells per axis
  int nc_ = 0;  // coarse cells per axis
  double z_max_ = 0.0;
  std::vector<std::uint32_t> start_;  // CSR: cell c holds ids_[start_[c] .. start_[c + 1])
  std::vector<std::uint32_t> ids_;
  std::vector<float> cell_top_;    // per fine cell: tallest z1
  std::vector<float> coarse_top_;  // per coarse cell
};

}  // namespace lcpr::synth
