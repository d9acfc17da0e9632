#pragma once
#include <filesystem>

#include "synth/StreetNetwork.hpp"

namespace lcpr::synth {

/// The map table's raster: the city's drivable area (carriageways and junctions) as an 8-bit
/// greyscale PNG, 255 drivable and 0 elsewhere, at the nuScenes devkit's MapMask resolution of
/// 0.1 m per pixel, with global (0, 0) at the bottom-left corner (the devkit's convention: column
/// = x / 0.1, row = height - y / 0.1). Written row by row, so a large city needs little memory.
struct MapMask {
  static constexpr double kResolution = 0.1;  ///< metres per pixel

  /// Writes the mask of a `size` x `size` m city. Throws lcpr::Error on I/O errors.
  static void write(const std::filesystem::path& path, const StreetNetwork& net, double size);
};

}  // namespace lcpr::synth
