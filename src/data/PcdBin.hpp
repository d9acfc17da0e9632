#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/PointCloud.hpp"

namespace lcpr {

/// nuScenes `.pcd.bin` sweeps: a headerless array of little-endian float32 x 5 per point
/// (x, y, z in metres, intensity, ring index), 20 bytes a point.
struct PcdBin {
  static constexpr std::size_t kBytesPerPoint = 20;

  /// Parses a sweep. `source` names the file in errors: an empty file or a size that is not a
  /// multiple of 20 bytes is an error. Non-finite values are kept (the projection drops and
  /// counts them).
  static PointCloud parse(const std::uint8_t* data, std::size_t size, const std::string& source);
  static PointCloud read(const std::filesystem::path& path);

  /// Serialises a cloud in the same layout.
  static std::vector<std::uint8_t> serialize(const PointCloud& cloud);
  static void write(const std::filesystem::path& path, const PointCloud& cloud);
};

}  // namespace lcpr
