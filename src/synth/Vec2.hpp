#pragma once
#include <cmath>

namespace lcpr::synth {

/// A 2-vector of doubles: positions on the ground plane (x east, y north, metres) and directions.
struct Vec2 {
  double x = 0.0, y = 0.0;

  constexpr Vec2() = default;
  constexpr Vec2(double x_, double y_) : x(x_), y(y_) {}

  constexpr Vec2 operator+(const Vec2& o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(const Vec2& o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator-() const { return {-x, -y}; }
  constexpr Vec2 operator*(double s) const { return {x * s, y * s}; }
  constexpr double dot(const Vec2& o) const { return x * o.x + y * o.y; }
  /// z of the 3-D cross product: positive when o is counter-clockwise of this.
  constexpr double cross(const Vec2& o) const { return x * o.y - y * o.x; }
  double norm() const { return std::sqrt(x * x + y * y); }
  Vec2 normalized() const {
    const double n = norm();
    return n > 0.0 ? Vec2{x / n, y / n} : Vec2{};
  }
  /// Rotated 90 degrees counter-clockwise (the left normal of a direction).
  constexpr Vec2 left() const { return {-y, x}; }
};

inline constexpr Vec2 operator*(double s, const Vec2& v) {
  return v * s;
}

}  // namespace lcpr::synth
