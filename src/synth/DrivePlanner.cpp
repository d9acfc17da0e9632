#include "synth/DrivePlanner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "synth/CivilTime.hpp"
#include "synth/DrivePath.hpp"
#include "synth/Rigid.hpp"
#include "synth/Rng.hpp"
#include "synth/SensorRig.hpp"
#include "synth/StreetNetwork.hpp"

namespace lcpr::synth {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kKeyframeInterval = 0.5;  // seconds (2 Hz)
constexpr double kRouteMargin = 30.0;      // metres of route before the first and after the last slot

// How one log moves along the route: arc(t) for t seconds after its scene's start.
struct Motion {
  double start = 0.0;      // arc at t = 0
  double direction = 1.0;  // +1 forward, -1 reverse
  double speed = 8.0;
  double surge = 0.06;   // relative speed variation
  double period = 20.0;  // seconds
  double phase = 0.0;
  double distance(double t) const {
    const double w = 2.0 * kPi / period;
    return speed * t - speed * surge / w * (std::cos(w * t + phase) - std::cos(phase));
  }
  double arcAt(double t) const { return start + direction * distance(t); }
};

// The lateral offset (to the right of the driving direction) along the route for one log:
// its lane where the road has it, a constant bias and a slow weave, smoothed over +-15 m so
// that lane changes at junctions are gradual.
std::vector<double> lateralProfile(const DrivePath& path, int lane, double bias, double weave, double period,
                                   double phase) {
  const std::size_t n = path.samples();
  std::vector<double> raw(n), out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = i * DrivePath::kStep;
    const int l = std::min(lane, path.lanes(s) - 1);
    raw[i] = (l + 0.5) * Road::kLaneWidth + bias + weave * std::sin(2.0 * kPi * s / period + phase);
  }
  const int half = static_cast<int>(15.0 / DrivePath::kStep);
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + raw[i];
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= static_cast<std::size_t>(half) ? i - half : 0;
    const std::size_t hi = std::min(n, i + half + 1);
    out[i] = (prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo);
  }
  return out;
}

class LogPlanner {
 public:
  LogPlanner(const DrivePath& path, std::vector<double> offsets, bool reverse)
      : path_(path), offsets_(std::move(offsets)), side_(reverse ? 1.0 : -1.0), dir_(reverse ? -1.0 : 1.0) {}

  Vec2 position(double arc) const {
    const double f = std::clamp(arc / DrivePath::kStep, 0.0, static_cast<double>(offsets_.size() - 1));
    const std::size_t i = std::min(static_cast<std::size_t>(f), offsets_.size() - 2);
    const double o = offsets_[i] + (offsets_[i + 1] - offsets_[i]) * (f - static_cast<double>(i));
    return path_.point(arc) + path_.tangent(arc).left() * (side_ * o);
  }
  Pose pose(double arc) const {
    const Vec2 p = position(arc);
    const Vec2 d = position(arc + dir_ * 0.5) - position(arc - dir_ * 0.5);
    return yawPose(p.x, p.y, 0.0, std::atan2(d.y, d.x));
  }

 private:
  const DrivePath& path_;
  std::vector<double> offsets_;
  double side_, dir_;
};

std::string describe(const SynthLocation& loc, const SynthLog& log, const SynthScene& scene) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s, %s, %s, stretch %d %s, lane %d, %.1f m/s", log.night ? "Night" : "Day",
                loc.name.c_str(), log.overcast > 0.5 ? "overcast" : "clear", scene.slot,
                scene.reverse ? "reverse" : "forward", log.lane, log.speed);
  return buf;
}

// The conditions of log k: day, time, sky, lane, speed, vehicle, lighting (no scenes yet).
SynthLog logConditions(const SynthSettings& st, const SynthLocation& loc, int k, std::int64_t base_s,
                       Rng& rng) {
  SynthLog log;
  log.index = k;
  log.day = st.logs > 1 ? static_cast<int>(std::lround(k * st.span_days / (st.logs - 1))) : 0;
  log.night = st.night_every > 0 && (k + 1) % st.night_every == 0;
  log.hour = log.night ? rng.uniform(20.5, 23.0) : rng.uniform(8.0, 16.5);
  log.overcast = rng.chance(0.3) ? rng.uniform(0.6, 1.0) : rng.uniform(0.0, 0.3);
  log.reverse = k % 2 == 1;
  log.lane = rng.chance(0.2) ? 1 : 0;
  log.speed = rng.uniform(st.speed_min, st.speed_max);
  const int vehicle = k % 2;
  log.vehicle_seed = hashOf(loc.seed, 0x7E41ull, static_cast<std::uint64_t>(vehicle));
  const std::int64_t start_s = base_s + static_cast<std::int64_t>(log.day) * 86400 +
                               static_cast<std::int64_t>(std::lround(log.hour * 3600.0));
  const CivilTime civil = CivilTime::fromMicros(start_s * 1000000);
  log.date = civil.date();
  const double day_of_year =
      static_cast<double>(start_s / 86400 - CivilTime::daysFromCivil(civil.year, 1, 1)) + log.hour / 24.0;
  log.lighting = Lighting::forDrive(log.night, log.hour, log.overcast, day_of_year,
                                    hashOf(loc.seed, 0x11ull, static_cast<std::uint64_t>(k)));
  log.lighting.shadows = st.shadows && !log.night;
  return log;
}

// Scene q of a log: stretch q / 2, driven one way (q even: the log's first direction) or back.
SynthScene planScene(const SynthSettings& st, double spacing, const SynthLog& log, const LogPlanner& forward,
                     const LogPlanner& backward, int q, std::int64_t start_us, Rng& rng) {
  const double duration = (st.frames - 1) * kKeyframeInterval;
  SynthScene scene;
  scene.slot = q / 2;
  scene.reverse = (q % 2 == 1) != log.reverse;
  const LogPlanner& drive = scene.reverse ? backward : forward;
  const double anchor = kRouteMargin + scene.slot * spacing;
  Motion m;
  m.direction = scene.reverse ? -1.0 : 1.0;
  m.speed = log.speed * rng.uniform(0.95, 1.05);
  m.surge = rng.uniform(0.02, 0.08);
  m.period = rng.uniform(12.0, 30.0);
  m.phase = rng.uniform(0.0, 2.0 * kPi);
  m.start =
      scene.reverse ? anchor + m.distance(duration) + rng.uniform(0.0, 4.0) : anchor + rng.uniform(0.0, 4.0);
  // Time: the passes before this one, a minute to turn round after each, and the way between stretches.
  const double lead = q * (duration + 60.0) + scene.slot * spacing / log.speed;
  const std::int64_t t0 = start_us + static_cast<std::int64_t>(std::llround(lead * 1e6));
  for (int f = 0; f < st.frames; ++f) {
    SynthFrame fr;
    fr.timestamp =
        t0 + static_cast<std::int64_t>(f) * 500000 + static_cast<std::int64_t>(rng.uniform(-1500.0, 1500.0));
    const double t = static_cast<double>(fr.timestamp - t0) * 1e-6;
    fr.arc = m.arcAt(t);
    fr.ego = drive.pose(fr.arc);
    for (int c = 0; c < static_cast<int>(kNumCameras); ++c) {
      fr.camera_timestamps[c] = fr.timestamp + SensorRig::timestampOffsetUs(c);
      fr.camera_ego[c] = drive.pose(m.arcAt(static_cast<double>(fr.camera_timestamps[c] - t0) * 1e-6));
    }
    scene.frames.push_back(fr);
  }
  return scene;
}

void planLog(const SynthSettings& st, const DrivePath& path, double spacing, std::int64_t base_s,
             SynthLocation& loc, int k) {
  Rng rng(hashOf(loc.seed, 0x106ull, static_cast<std::uint64_t>(k)));
  SynthLog log = logConditions(st, loc, k, base_s, rng);
  const double bias = rng.uniform(-0.4, 0.4), weave = rng.uniform(0.05, 0.25);
  const double weave_period = rng.uniform(40.0, 90.0), weave_phase = rng.uniform(0.0, 2.0 * kPi);
  const std::vector<double> offsets = lateralProfile(path, log.lane, bias, weave, weave_period, weave_phase);
  const LogPlanner forward(path, offsets, false), backward(path, offsets, true);
  const std::int64_t start_s = base_s + static_cast<std::int64_t>(log.day) * 86400 +
                               static_cast<std::int64_t>(std::lround(log.hour * 3600.0));
  const std::int64_t start_us = start_s * 1000000 + static_cast<std::int64_t>(rng.uniform(0.0, 1e6));
  for (int q = 0; q < st.scenes; ++q)
    log.scenes.push_back(planScene(st, spacing, log, forward, backward, q, start_us, rng));
  loc.logs.push_back(std::move(log));
}

}  // namespace

SynthPlan DrivePlanner::plan(const SynthSettings& st) {
  st.validate();
  SynthPlan plan;
  plan.seed = st.seed;
  plan.width = st.width;
  plan.height = st.height;
  // 2019-03-04 00:00:00 UTC; each location starts a few days later than the previous one.
  const std::int64_t epoch_s = CivilTime::daysFromCivil(2019, 3, 4) * 86400;
  const double duration = (st.frames - 1) * kKeyframeInterval;
  // Slots are long enough for a scene at the highest speed (+ surge), with a gap between them.
  const double spacing = duration * st.speed_max * 1.1 + 30.0;
  int scene_number = 0;
  for (int li = 0; li < static_cast<int>(st.locations.size()); ++li) {
    SynthLocation loc;
    loc.name = st.locations[li];
    loc.seed = hashOf(st.seed, hashString(loc.name));
    loc.style = CityStyle::preset(li, st.city_size);
    const StreetNetwork net = StreetNetwork::generate(loc.style, loc.seed);
    const double needed = 2.0 * kRouteMargin + ((st.scenes + 1) / 2) * spacing;
    const DrivePath path(net, DrivePath::randomWalk(net, needed + 30.0, loc.seed));
    loc.route_length = path.length();
    const std::int64_t base_s = epoch_s + static_cast<std::int64_t>(li) * 3 * 86400;
    for (int k = 0; k < st.logs; ++k) planLog(st, path, spacing, base_s, loc, k);
    for (SynthLog& log : loc.logs) {
      log.location = li;
      log.vehicle = "s" + std::to_string(100 * (li + 1) + 1 + log.index % 2);
      const CivilTime start = CivilTime::fromMicros(log.scenes.front().frames.front().timestamp);
      log.logfile = log.vehicle + "-" + start.stamp() + "+0000";
      for (SynthScene& scene : log.scenes) {
        char name[32];
        std::snprintf(name, sizeof name, "scene-%04d", ++scene_number);
        scene.name = name;
        scene.description = describe(loc, log, scene);
      }
    }
    plan.locations.push_back(std::move(loc));
  }
  return plan;
}

}  // namespace lcpr::synth
