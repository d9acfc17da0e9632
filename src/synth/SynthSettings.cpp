#include "synth/SynthSettings.hpp"

#include <cmath>
#include <set>

#include "core/Error.hpp"

namespace lcpr::synth {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw Error("synth: " + what);
}

}  // namespace

void SynthSettings::validate() const {
  require(!out.empty(), "--out is required");
  require(!locations.empty(), "--locations needs at least one name");
  std::set<std::string> seen;
  for (const std::string& name : locations) {
    require(!name.empty(), "--locations has an empty name");
    require(name.find_first_of("/\\ \t\n\"") == std::string::npos,
            "location name '" + name + "' must not contain slashes, spaces or quotes");
    require(seen.insert(name).second, "location '" + name + "' is listed twice");
  }
  require(logs >= 1 && logs <= 1000, "--logs must be 1..1000, got " + std::to_string(logs));
  require(scenes >= 1 && scenes <= 1000, "--scenes must be 1..1000, got " + std::to_string(scenes));
  require(frames >= 1 && frames <= 10000, "--frames must be 1..10000, got " + std::to_string(frames));
  require(width >= 16 && width <= 8192 && height >= 16 && height <= 8192,
          "--image-size must be between 16x16 and 8192x8192, got " + std::to_string(height) + "x" +
              std::to_string(width));
  require(threads >= 0 && threads <= 1024, "--threads must be 0..1024, got " + std::to_string(threads));
  require(std::isfinite(city_size) && city_size >= 300.0 && city_size <= 3000.0,
          "--city-size must be 300..3000 m, got " + std::to_string(city_size));
  require(night_every >= 0, "--night-every must be >= 0");
  require(std::isfinite(span_days) && span_days >= 0.0 && span_days <= 3650.0, "--span-days must be 0..3650");
  require(std::isfinite(speed_min) && std::isfinite(speed_max) && speed_min >= 1.0 && speed_max <= 30.0 &&
              speed_min <= speed_max,
          "speeds must satisfy 1 <= min <= max <= 30 m/s");
  require(jpeg_quality >= 1 && jpeg_quality <= 100, "--jpeg-quality must be 1..100");
  require(version.rfind("v1.0-", 0) == 0 && version.find('/') == std::string::npos,
          "--version must look like v1.0-<name>, got '" + version + "'");
}

}  // namespace lcpr::synth
