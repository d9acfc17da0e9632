#pragma once
#include <cstdint>

#include "synth/Vec3.hpp"

namespace lcpr::synth {

/// The look of one building's walls: a wall colour, a grid of windows by floor, optionally a
/// shop front (large glass and a coloured band) on the ground floor, and a roof colour. Lengths in
/// metres, colours linear RGB.
struct FacadeStyle {
  Vec3 wall{0.5, 0.5, 0.5};
  Vec3 trim{0.3, 0.3, 0.3};  ///< window frames and the band above the shop front
  Vec3 glass{0.05, 0.08, 0.1};
  Vec3 roof{0.15, 0.15, 0.15};
  Vec3 shop{0.6, 0.1, 0.1};   ///< shop front band colour
  double floor_height = 3.2;  ///< storey height
  double window_width = 1.4;
  double window_spacing = 3.0;  ///< horizontal period of the window grid
  double window_fill = 0.55;    ///< fraction of a storey that is window (vertically)
  double shop_height = 0.0;     ///< height of the ground-floor shop front, 0 if none
  double lit_fraction = 0.3;    ///< share of windows lit at night
  bool columns = false;         ///< vertical pilasters between window columns
  std::uint32_t seed = 0;
};

}  // namespace lcpr::synth
