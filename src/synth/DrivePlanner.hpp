#pragma once
#include "synth/SynthPlan.hpp"
#include "synth/SynthSettings.hpp"

namespace lcpr::synth {

/// Plans the drives of a dataset, deterministically from the settings. For each location: the
/// city's street network, one long route (DrivePath::randomWalk) cut into `scenes` stretches
/// (slots); every log of the location drives the same slots, so that places are revisited
/// across days. Logs differ in day (spread over span_days: the reference's 105-day train/test
/// rule then splits them), time of day (every night_every-th log at night), sky, direction
/// (every second log drives the route backwards, in the opposite lanes), lane and lateral
/// offset (a few decimetres of weave within the lane, 3.5 m between lanes, more between
/// directions), speed (speed_min..speed_max, varying by a few percent within a scene) and
/// vehicle (two per location, with their own calibrations).
struct DrivePlanner {
  static SynthPlan plan(const SynthSettings& settings);
};

}  // namespace lcpr::synth
