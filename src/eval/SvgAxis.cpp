#include "eval/SvgAxis.hpp"

#include <cmath>
#include <cstdio>

namespace lcpr {

SvgAxis SvgAxis::nice(std::string label, double lo, double hi, int count) {
  SvgAxis a;
  a.label = std::move(label);
  if (!(hi > lo)) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double raw = (hi - lo) / std::max(1, count);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  a.min = std::floor(lo / step) * step;
  a.max = std::ceil(hi / step) * step;
  for (double t = a.min; t <= a.max + step * 1e-6; t += step)
    a.ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  return a;
}

std::string SvgAxis::text(double v) const {
  if (format) return format(v);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace lcpr
