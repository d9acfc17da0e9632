#include "synth/CityStyle.hpp"

namespace lcpr::synth {
namespace {

// A dense downtown: tight regular blocks, tall buildings in brick and stone, many shops.
CityStyle downtown() {
  CityStyle s;
  s.name = "downtown";
  s.block_mean = 85.0;
  s.curve_edge = 0.08;
  s.drop_edge = 0.12;
  s.floors_median = 6.0;
  s.floors_max = 40.0;
  s.centre_boost = 2.2;
  s.tower_chance = 0.12;
  s.shop_chance = 0.7;
  s.gap_chance = 0.15;
  s.tree_road_chance = 0.45;
  s.wall_palette = {Vec3{0.42, 0.16, 0.10}, Vec3{0.55, 0.45, 0.33}, Vec3{0.30, 0.30, 0.30},
                    Vec3{0.62, 0.58, 0.50}, Vec3{0.35, 0.22, 0.15}, Vec3{0.20, 0.25, 0.32}};
  s.roof_palette = {Vec3{0.12, 0.12, 0.12}, Vec3{0.25, 0.24, 0.22}, Vec3{0.18, 0.10, 0.08}};
  s.glass = {0.04, 0.07, 0.10};
  return s;
}

// A garden suburb: larger irregular blocks, curved streets, low pastel houses, lots of trees.
CityStyle garden() {
  CityStyle s;
  s.name = "garden";
  s.block_mean = 110.0;
  s.block_jitter = 0.45;
  s.node_jitter = 10.0;
  s.curve_edge = 0.35;
  s.curve_bulge = 0.22;
  s.drop_edge = 0.2;
  s.major_every = 4;
  s.lot_min = 12.0;
  s.lot_max = 30.0;
  s.setback_max = 6.0;
  s.gap_chance = 0.3;
  s.floors_median = 3.0;
  s.floors_max = 16.0;
  s.centre_boost = 1.5;
  s.tower_chance = 0.05;
  s.round_chance = 0.06;
  s.shop_chance = 0.35;
  s.tree_road_chance = 0.8;
  s.interior_fill = 0.45;
  s.wall_palette = {Vec3{0.75, 0.72, 0.62}, Vec3{0.55, 0.68, 0.66}, Vec3{0.78, 0.62, 0.45},
                    Vec3{0.70, 0.50, 0.52}, Vec3{0.60, 0.66, 0.42}, Vec3{0.82, 0.80, 0.78}};
  s.roof_palette = {Vec3{0.35, 0.12, 0.08}, Vec3{0.15, 0.17, 0.20}, Vec3{0.30, 0.30, 0.28}};
  s.glass = {0.06, 0.10, 0.12};
  s.grass = {0.09, 0.25, 0.05};
  return s;
}

// A harbour/industrial district: long blocks, wide sheds and a few glass towers.
CityStyle harbour() {
  CityStyle s;
  s.name = "harbour";
  s.block_mean = 120.0;
  s.block_jitter = 0.3;
  s.curve_edge = 0.12;
  s.drop_edge = 0.18;
  s.major_every = 2;
  s.lot_min = 18.0;
  s.lot_max = 45.0;
  s.depth_min = 15.0;
  s.depth_max = 35.0;
  s.floors_min = 1.0;
  s.floors_median = 3.0;
  s.floors_max = 25.0;
  s.tower_chance = 0.1;
  s.shop_chance = 0.25;
  s.tree_road_chance = 0.3;
  s.wall_palette = {Vec3{0.45, 0.47, 0.50}, Vec3{0.25, 0.35, 0.45}, Vec3{0.60, 0.60, 0.58},
                    Vec3{0.50, 0.30, 0.15}, Vec3{0.18, 0.30, 0.22}, Vec3{0.70, 0.70, 0.72}};
  s.roof_palette = {Vec3{0.30, 0.32, 0.34}, Vec3{0.15, 0.15, 0.15}, Vec3{0.40, 0.38, 0.35}};
  s.glass = {0.05, 0.09, 0.13};
  return s;
}

}  // namespace

CityStyle CityStyle::preset(int index, double size) {
  CityStyle s;
  switch (index % 3) {
    case 0:
      s = downtown();
      break;
    case 1:
      s = garden();
      break;
    default:
      s = harbour();
      break;
  }
  s.size = size;
  return s;
}

}  // namespace lcpr::synth
