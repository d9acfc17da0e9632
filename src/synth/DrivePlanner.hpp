#pragma once
#include "synth/SynthPlan.hpp"
#include "synth/SynthSettings.hpp"

namespace lcpr::synth {

/// Plans the drives of a dataset, deterministically from the settings. For each location: the
/// city's street network and one long route (DrivePath::randomWalk) with ceil(scenes / 2)
/// stretches (slots) on it. Every log drives every stretch twice, there and back (scene 2i one
/// way, scene 2i + 1 the other way, in the opposite lanes), so places are revisited across days
/// in both directions. Logs differ in day (spread evenly over span_days, so the reference's
/// 105-day rule puts early logs into training and late ones into validation and test), time of
/// day (every night_every-th log at night), sky, which direction comes first (alternating), lane
/// and lateral offset (a bias of up to +-0.4 m and a slow weave within the lane, sometimes the
/// inner lane of a major road, 3.5 m further; 3.5 m or more between the directions), speed
/// (speed_min..speed_max, varying by a few percent within a scene) and vehicle (two per
/// location, with their own calibrations).
struct DrivePlanner {
  static SynthPlan plan(const SynthSettings& settings);
};

}  // namespace lcpr::synth
