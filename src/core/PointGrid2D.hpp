#pragma once
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

namespace lcpr {

/// A uniform hash grid over 2-D points (metres) for radius queries in O(1) per query on average,
/// instead of the O(n) nearest-neighbour fit per sample the reference protocol performs.
class PointGrid2D {
 public:
  /// `cell_size` > 0, in metres; queries up to about this radius touch 3 x 3 cells.
  explicit PointGrid2D(double cell_size);

  /// Adds point (x, y) with a caller's id.
  void add(double x, double y, std::uint32_t id);

  /// Distance (sqrt(dx^2 + dy^2), float64) from (x, y) to the nearest stored point that lies
  /// within `radius` of it; +infinity when there is none. Points farther than `radius` may be
  /// ignored, so only compare the result against values <= radius.
  double nearestWithin(double x, double y, double radius) const;

  /// The ids of every stored point within `radius` of (x, y) (distance computed as in
  /// nearestWithin, boundary included), in ascending id order.
  std::vector<std::uint32_t> idsWithin(double x, double y, double radius) const;

  std::size_t size() const { return count_; }

 private:
  struct Entry {
    double x, y;
    std::uint32_t id;
  };
  std::int64_t cellOf(double v) const;
  /// Calls f(entry) for every entry in the cells a disc of `radius` around (x, y) touches.
  template <typename F>
  void forEachNear(double x, double y, double radius, F&& f) const;
  static std::uint64_t key(std::int64_t cx, std::int64_t cy);

  double cell_size_;
  std::size_t count_ = 0;
  std::unordered_map<std::uint64_t, std::vector<Entry>> cells_;
};

}  // namespace lcpr
