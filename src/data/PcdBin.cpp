#include "data/PcdBin.hpp"

#include <cstring>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {

static_assert(sizeof(float) == 4, "float32 required");

PointCloud PcdBin::parse(const std::uint8_t* data, std::size_t size, const std::string& source) {
  // No nuScenes sweep is empty; an empty file is a failed copy, and would give an empty range
  // image without a word.
  if (size == 0) throw Error::at(source, "empty file (0 points): not a LiDAR sweep");
  if (size % kBytesPerPoint != 0)
    throw Error::at(source,
                    "size " + std::to_string(size) +
                        " bytes is not a multiple of 20 (float32 x 5 per point): not a nuScenes .pcd.bin");
  PointCloud cloud;
  cloud.data.resize(size / sizeof(float));
  if (size > 0) std::memcpy(cloud.data.data(), data, size);  // x86-64 and aarch64 are little-endian
  return cloud;
}

PointCloud PcdBin::read(const std::filesystem::path& path) {
  const auto bytes = readFileBytes(path);
  return parse(bytes.data(), bytes.size(), path.string());
}

std::vector<std::uint8_t> PcdBin::serialize(const PointCloud& cloud) {
  std::vector<std::uint8_t> bytes(cloud.data.size() * sizeof(float));
  if (!bytes.empty()) std::memcpy(bytes.data(), cloud.data.data(), bytes.size());
  return bytes;
}

void PcdBin::write(const std::filesystem::path& path, const PointCloud& cloud) {
  const auto bytes = serialize(cloud);
  writeFileAtomic(path, bytes.data(), bytes.size());
}

}  // namespace lcpr
