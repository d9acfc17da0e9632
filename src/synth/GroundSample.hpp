#pragma once
#include <cstdint>

#include "synth/Vec3.hpp"

namespace lcpr::synth {

/// What the flat ground (z = 0) is at one point.
enum class GroundKind : std::uint8_t { Asphalt, Marking, Kerb, Sidewalk, Grass, Plaza };

/// The ground's surface at one point: kind, albedo (linear RGB, 0..1) and LiDAR reflectivity
/// (0..1; lane markings are retro-reflective and return high intensities, as on real roads).
struct GroundSample {
  GroundKind kind = GroundKind::Grass;
  Vec3 albedo;
  double reflectivity = 0.2;
};

}  // namespace lcpr::synth
