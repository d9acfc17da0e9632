// lcpr::LoopCloser (include/lcpr/LoopCloser.hpp): exact search over the descriptors of the frames
// outside the recent window, then SweepRegistration of the two sweeps.
#include "lcpr/LoopCloser.hpp"

#include <cmath>
#include <deque>
#include <limits>
#include <utility>

#include "core/Error.hpp"
#include "loop/LoopThresholds.hpp"
#include "loop/SweepRegistration.hpp"
#include "loop/VehicleOffset.hpp"
#include "runtime/SensorViews.hpp"

namespace lcpr {

struct LoopCloser::Impl {
  const Model* model = nullptr;
  double threshold = 0.0;
  bool verify = true;
  double exclude_recent_s = 30.0;
  double radius_m = 9.0;
  Pose lidar_to_vehicle;
  SweepRegistration registration;

  struct Stored {
    std::vector<float> descriptor;
    PointCloud sweep;  ///< cropped and downsampled (SweepRegistration::downsample)
    std::int64_t timestamp_us = 0;
    std::string id;
  };
  std::vector<Stored> frames;  ///< every frame added, in order
  std::size_t searchable = 0;  ///< frames[0 .. searchable) are older than the recent window
  std::vector<LoopClosure> closures;
};

LoopCloser::LoopCloser(const Model& model, const LoopCloserOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.model = &model;
  RegistrationSettings reg;
  reg.min_fitness = options.min_fitness;
  if (!options.thresholds_file.empty()) {
    const LoopThresholds t = LoopThresholds::read(options.thresholds_file);
    if (t.weights_digest != model.weightsDigest())
      throw Error::at(options.thresholds_file, "was chosen for other weights (digest " + t.weights_digest +
                                                   ", the model's " + model.weightsDigest() + ")");
    m.threshold = t.threshold;
    m.verify = t.verify;
    m.exclude_recent_s = t.exclude_recent_s;
    m.radius_m = t.positive_radius_m;
    reg = t.registration;
  } else {
    if (!(options.threshold >= 0.0) || !std::isfinite(options.threshold))
      throw Error("loop closer: give a descriptor threshold >= 0 or a thresholds file");
    if (!(options.exclude_recent_s >= 0.0) || !(options.radius_m > 0.0) || !(options.min_fitness >= 0.0) ||
        options.min_fitness > 1.0)
      throw Error("loop closer: the recent window must be >= 0 s, the radius > 0 m, the fitness in [0, 1]");
    m.threshold = options.threshold;
    m.verify = options.verify;
    m.exclude_recent_s = options.exclude_recent_s;
    m.radius_m = options.radius_m;
  }
  m.lidar_to_vehicle.translation = options.lidar_translation;
  m.lidar_to_vehicle.rotation = options.lidar_rotation_wxyz;
  m.registration = SweepRegistration(reg);
}

LoopCloser::~LoopCloser() = default;
LoopCloser::LoopCloser(LoopCloser&&) noexcept = default;
LoopCloser& LoopCloser::operator=(LoopCloser&&) noexcept = default;

std::optional<LoopClosure> LoopCloser::addFrame(const CameraImagesView& images, const SweepView& sweep,
                                                std::int64_t timestamp_us, const std::string& id) {
  return addDescriptor(impl_->model->describe(images, sweep), sweep, timestamp_us, id);
}

std::optional<LoopClosure> LoopCloser::addDescriptor(const std::vector<float>& descriptor,
                                                     const SweepView& sweep, std::int64_t timestamp_us,
                                                     const std::string& id) {
  Impl& m = *impl_;
  if (static_cast<int>(descriptor.size()) != m.model->descriptorSize())
    throw Error("loop closer: a descriptor of " + std::to_string(descriptor.size()) +
                " floats, the model's has " + std::to_string(m.model->descriptorSize()));
  if (!m.frames.empty() && timestamp_us < m.frames.back().timestamp_us)
    throw Error("loop closer: frame " + (id.empty() ? std::to_string(m.frames.size()) : id) +
                " is older than the frame before it (frames must come in time order)");
  const auto window = static_cast<std::int64_t>(std::llround(m.exclude_recent_s * 1e6));
  while (m.searchable < m.frames.size() && m.frames[m.searchable].timestamp_us <= timestamp_us - window)
    ++m.searchable;
  // The nearest searchable frame (exact, squared L2).
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_i = 0;
  for (std::size_t i = 0; i < m.searchable; ++i) {
    double d = 0.0;
    const std::vector<float>& v = m.frames[i].descriptor;
    for (std::size_t k = 0; k < v.size(); ++k) {
      const double e = static_cast<double>(v[k]) - static_cast<double>(descriptor[k]);
      d += e * e;
    }
    if (d < best) best = d, best_i = i;
  }
  const PointCloud now = m.registration.downsample(pointCloudOf(sweep));
  std::optional<LoopClosure> out;
  if (m.searchable > 0 && best <= m.threshold) {
    const Impl::Stored& then = m.frames[best_i];
    LoopClosure c;
    c.frame = m.frames.size();
    c.matched_frame = best_i;
    c.id = id;
    c.matched_id = then.id;
    c.timestamp_us = timestamp_us;
    c.matched_timestamp_us = then.timestamp_us;
    c.descriptor_distance = best;
    bool accept = true;
    if (m.verify) {
      const RegistrationResult r = m.registration.align(then.sweep, now);  // p_now = T p_then
      accept = r.accepted && vehicleOffsetM(r.relative, m.lidar_to_vehicle, m.lidar_to_vehicle) <= m.radius_m;
      c.verified = true;
      c.fitness = r.fitness;
      c.rmse_m = r.rmse_m;
      c.translation = r.relative.translation;
      c.rotation_wxyz = r.relative.rotation;
      c.information = r.information;
      c.verify_ms = r.milliseconds;
    }
    if (accept) {
      m.closures.push_back(c);
      out = c;
    }
  }
  m.frames.push_back({descriptor, now, timestamp_us, id});
  return out;
}

std::size_t LoopCloser::frames() const {
  return impl_->frames.size();
}

const std::vector<LoopClosure>& LoopCloser::closures() const {
  return impl_->closures;
}

double LoopCloser::threshold() const {
  return impl_->threshold;
}

}  // namespace lcpr
