#include "eval/Experiment.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/CameraOrder.hpp"
#include "core/Error.hpp"
#include "eval/Brightness.hpp"
#include "eval/CameraBlackout.hpp"
#include "eval/YawRotation.hpp"

namespace lcpr {
namespace {

/// Shortest fixed-point text of a value that reads back as it ("0.8", "55", "110", "12.5");
/// values that need more than 9 decimals keep 17 significant digits.
std::string shortNumber(double v) {
  char buf[64];
  for (int decimals = 0; decimals <= 9; ++decimals) {
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    if (std::strtod(buf, nullptr) == v) return buf;
  }
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string experimentKindName(ExperimentKind kind) {
  switch (kind) {
    case ExperimentKind::Baseline:
      return "baseline";
    case ExperimentKind::CameraBlackout:
      return "camera-blackout";
    case ExperimentKind::LidarOcclusion:
      return "lidar-occlusion";
    case ExperimentKind::Brightness:
      return "brightness";
    case ExperimentKind::Yaw:
      return "yaw";
  }
  return "unknown";
}

Experiment Experiment::baseline() {
  Experiment e;
  e.id = "baseline";
  e.label = "as recorded";
  return e;
}

Experiment Experiment::cameraBlackout(int camera) {
  if (camera < 0 || camera >= static_cast<int>(kNumCameras)) {
    throw Error("camera blackout: camera index " + std::to_string(camera) + " is not in 0..5");
  }
  Experiment e;
  e.kind = ExperimentKind::CameraBlackout;
  e.camera = camera;
  const std::string name(kCameraChannels[static_cast<std::size_t>(camera)]);
  e.id = "blackout-" + name;
  e.label = name + " blacked out";
  return e;
}

Experiment Experiment::lidarOcclusion(const RangeOcclusionSettings& settings) {
  occludedRows(32, settings);  // validates the quarter
  Experiment e;
  e.kind = ExperimentKind::LidarOcclusion;
  e.occlusion = settings;
  e.id = "lidar-occlusion";
  static const char* kQuarters[] = {"top", "second", "third", "bottom"};
  e.label = std::string("LIDAR_TOP ") + kQuarters[settings.quarter] + " quarter occluded";
  return e;
}

Experiment Experiment::brightness(double factor) {
  if (!std::isfinite(factor) || factor < 0.0) {
    throw Error("brightness: factor " + shortNumber(factor) + " must be finite and >= 0");
  }
  Experiment e;
  e.kind = ExperimentKind::Brightness;
  e.value = factor;
  e.id = "brightness-" + shortNumber(factor);
  e.label = "brightness x" + shortNumber(factor);
  return e;
}

Experiment Experiment::yaw(double degrees) {
  yawCameraSlots(degrees);  // validates the angle
  Experiment e;
  e.kind = ExperimentKind::Yaw;
  e.value = degrees;
  e.id = "yaw-" + shortNumber(degrees);
  e.label =
      "yaw " + shortNumber(degrees) + " deg (cameras " + std::to_string(yawCameraSlots(degrees)) + " slots)";
  return e;
}

FrameTransforms Experiment::transforms() const {
  FrameTransforms t;
  switch (kind) {
    case ExperimentKind::Baseline:
      break;
    case ExperimentKind::CameraBlackout: {
      const std::size_t c = static_cast<std::size_t>(camera);
      t.frame = [c](Frame& f) { blackoutCamera(f, c); };
      break;
    }
    case ExperimentKind::LidarOcclusion: {
      const RangeOcclusionSettings s = occlusion;
      t.range = [s](RangeImage& r) { occludeRange(r, s); };
      break;
    }
    case ExperimentKind::Brightness: {
      const double factor = value;
      t.frame = [factor](Frame& f) {
        for (ImageU8& image : f.cameras) adjustBrightness(image, factor);
      };
      break;
    }
    case ExperimentKind::Yaw: {
      const double degrees = value;
      t.frame = [degrees](Frame& f) { rotateFrameYaw(f, degrees); };
      break;
    }
  }
  return t;
}

bool Experiment::isIdentity() const {
  return kind == ExperimentKind::Baseline || (kind == ExperimentKind::Brightness && value == 1.0);
}

bool Experiment::appliesTo(Variant variant) const {
  switch (kind) {
    case ExperimentKind::CameraBlackout:
    case ExperimentKind::Brightness:
      return variant != Variant::LcprL;
    case ExperimentKind::LidarOcclusion:
      return variant != Variant::LcprI;
    default:
      return true;
  }
}

}  // namespace lcpr
