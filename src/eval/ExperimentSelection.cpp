#include "eval/ExperimentSelection.hpp"

#include <set>
#include <sstream>

#include "core/CameraOrder.hpp"
#include "core/Error.hpp"

namespace lcpr {
namespace {

std::string trimmed(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

}  // namespace

const std::vector<std::string>& ExperimentSelection::names() {
  static const std::vector<std::string> n = {
      "all", "none", "occlusion", "camera-blackout", "lidar-occlusion", "brightness", "yaw", "day-night"};
  return n;
}

ExperimentSelection ExperimentSelection::parse(const std::string& list) {
  ExperimentSelection s;
  const std::string text = trimmed(list);
  if (text == "all") return s;
  s.camera_blackout = s.lidar_occlusion = s.brightness = s.yaw = s.day_night = false;
  if (text == "none") return s;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    item = trimmed(item);
    if (item == "occlusion") {
      s.camera_blackout = s.lidar_occlusion = true;
    } else if (item == "camera-blackout") {
      s.camera_blackout = true;
    } else if (item == "lidar-occlusion") {
      s.lidar_occlusion = true;
    } else if (item == "brightness") {
      s.brightness = true;
    } else if (item == "yaw") {
      s.yaw = true;
    } else if (item == "day-night") {
      s.day_night = true;
    } else {
      std::string choices;
      for (const std::string& n : names()) choices += (choices.empty() ? "" : ", ") + n;
      throw Error("--experiments: unknown experiment '" + item + "' (choose from " + choices + ")");
    }
  }
  return s;
}

std::vector<Experiment> ExperimentSelection::experiments() const {
  std::vector<Experiment> out{Experiment::baseline()};
  if (camera_blackout) {
    for (std::size_t c = 0; c < kNumCameras; ++c)
      out.push_back(Experiment::cameraBlackout(static_cast<int>(c)));
  }
  if (lidar_occlusion) out.push_back(Experiment::lidarOcclusion(occlusion));
  if (brightness) {
    if (brightness_factors.empty()) throw Error("--brightness: give at least one factor");
    for (double f : brightness_factors) out.push_back(Experiment::brightness(f));
  }
  if (yaw) {
    if (yaw_degrees.empty()) throw Error("--yaw: give at least one angle");
    for (double d : yaw_degrees) out.push_back(Experiment::yaw(d));
  }
  std::set<std::string> ids;
  for (const Experiment& e : out) {
    if (!ids.insert(e.id).second) throw Error("experiments: '" + e.id + "' is given twice");
  }
  return out;
}

}  // namespace lcpr
