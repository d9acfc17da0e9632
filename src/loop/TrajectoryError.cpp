#include "loop/TrajectoryError.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/Error.hpp"

namespace lcpr {

TrajectoryError TrajectoryError::of(const std::vector<Pose>& estimate, const std::vector<Pose>& truth) {
  if (estimate.size() != truth.size())
    throw Error("trajectory error: " + std::to_string(estimate.size()) + " estimated poses for " +
                std::to_string(truth.size()) + " true ones");
  TrajectoryError e;
  e.frames = truth.size();
  double sum = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const auto& a = estimate[i].translation;
    const auto& b = truth[i].translation;
    const double d = std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    sum += d * d;
    e.max_m = std::max(e.max_m, d);
  }
  e.rmse_m = truth.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(truth.size()));
  return e;
}

}  // namespace lcpr
