#include "eval/SvgAxis.hpp"

#include <algorithm>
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

SvgAxis SvgAxis::percent(const std::vector<double>& values, std::string label) {
  double lo = 100.0;
  for (double v : values)
    if (!std::isnan(v)) lo = std::min(lo, v);
  lo = std::max(0.0, std::floor((lo - 5.0) / 10.0) * 10.0);
  if (lo > 90.0) lo = 90.0;
  SvgAxis a = SvgAxis::nice(std::move(label), lo, 100.0, 5);
  a.max = 100.0;
  a.ticks.erase(std::remove_if(a.ticks.begin(), a.ticks.end(), [](double t) { return t > 100.0 + 1e-9; }),
                a.ticks.end());
  return a;
}

std::string SvgAxis::text(double v) const {
  if (format) return format(v);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace lcpr
