#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "synth/Vec3.hpp"

namespace lcpr::synth {

/// The character of one city (one nuScenes "location"): street layout, building stock, street
/// furniture and colours. Separate locations get separate styles and seeds, so a model trained on
/// one meets new architecture, not only new streets, on the other (the zero-shot protocol).
/// Lengths in metres; probabilities in [0, 1].
struct CityStyle {
  std::string name;            ///< preset name, for the summary
  double size = 1000.0;        ///< the city is the square [0, size] x [0, size] (global frame)
  double block_mean = 90.0;    ///< mean spacing of the street grid
  double block_jitter = 0.35;  ///< relative spread of the spacings (0.35: 0.65..1.35 x mean)
  double node_jitter = 6.0;    ///< random displacement of junctions
  double drop_edge = 0.15;     ///< probability that a grid street is left out (merged blocks)
  double curve_edge = 0.15;    ///< probability that a street is a curve instead of straight
  double curve_bulge = 0.18;   ///< sideways bulge of a curved street, relative to its length
  int major_every = 3;         ///< every n-th grid line is a major road (2 lanes each way)
  double sidewalk = 3.5;       ///< sidewalk width
  // Buildings
  double lot_min = 9.0, lot_max = 26.0;       ///< frontage width of a lot
  double depth_min = 10.0, depth_max = 24.0;  ///< building depth
  double setback_max = 3.0;                   ///< distance from the sidewalk to the facade
  double gap_chance = 0.25;                   ///< probability of an empty lot (gap, plaza)
  double floors_min = 2.0, floors_median = 5.0, floors_max = 30.0;  ///< floor counts
  double centre_boost = 1.8;  ///< height multiplier at the city centre, falling off to 1 at the edge
  double tower_chance = 0.08, round_chance = 0.04, lshape_chance = 0.15;
  double shop_chance = 0.55;   ///< probability of a shop front (glass, sign) on the ground floor
  double interior_fill = 0.6;  ///< how densely block interiors are filled with back buildings
  // Street furniture
  double tree_road_chance = 0.6;  ///< probability that a street side is lined with trees
  double lamp_spacing = 30.0;     ///< street lamp spacing
  double sign_chance = 0.3;       ///< road sign probability per 60 m of street side
  double shelter_chance = 0.15;   ///< bus shelter probability per street side
  double parking_chance = 0.7;    ///< probability that a minor street has parking lanes
  // Colours (linear RGB albedo), drawn with jitter
  std::array<Vec3, 6> wall_palette{};
  std::array<Vec3, 3> roof_palette{};
  Vec3 glass{0.05, 0.08, 0.11};
  Vec3 grass{0.10, 0.22, 0.05};
  Vec3 plaza{0.32, 0.28, 0.22};

  /// The preset for the i-th location of a dataset (cycles through the presets). `size` sets the
  /// city's extent.
  static CityStyle preset(int index, double size);
};

}  // namespace lcpr::synth
