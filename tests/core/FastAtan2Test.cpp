#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/FastAtan2.hpp"

namespace lcpr {
namespace {

TEST(FastAtan2, ErrorStaysBelowTheStatedBoundEverywhere) {
  double worst = 0;
  // Every direction on a fine grid, at radii from millimetres to kilometres.
  for (int i = 0; i <= 2000000; ++i) {
    const double a = -M_PI + 2 * M_PI * i / 2000000.0;
    for (double r : {1e-3, 1.0, 47.3, 1e4}) {
      const double x = r * std::cos(a), y = r * std::sin(a);
      worst = std::max(worst, std::fabs(fastAtan2(y, x) - std::atan2(y, x)));
    }
  }
  // Random points, including nearly axis-aligned ones.
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-100, 100), tiny(-1e-9, 1e-9);
  for (int i = 0; i < 500000; ++i) {
    const double x = u(rng), y = i % 2 ? u(rng) : tiny(rng);
    worst = std::max(worst, std::fabs(fastAtan2(y, x) - std::atan2(y, x)));
    worst = std::max(worst, std::fabs(fastAtan2(x, y) - std::atan2(x, y)));
  }
  EXPECT_LT(worst, kFastAtan2MaxError);
  EXPECT_GT(worst, 1e-9);  // it is an approximation: a broken test harness would report 0
  EXPECT_EQ(fastAtan2(0.0, 5.0), 0.0);
  EXPECT_NEAR(fastAtan2(1.0, 0.0), M_PI / 2, 1e-15);
  EXPECT_NEAR(fastAtan2(0.0, -1.0), M_PI, 1e-15);
  EXPECT_TRUE(std::isnan(fastAtan2(0.0, 0.0)));
}

}  // namespace
}  // namespace lcpr
