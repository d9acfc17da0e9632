// libFuzzer target: a nuScenes .pcd.bin sweep on arbitrary bytes, parsed (PcdBin::parse) and
// projected into the range image with the reference settings: the projection is where forged
// values (NaN, inf, 1e38, denormals) meet trigonometry and float-to-int conversions. Anything but
// an lcpr::Error, a crash, a sanitizer report or a broken count invariant is a finding.
#include <cstddef>
#include <cstdint>

#include "core/Error.hpp"
#include "core/RangeProjection.hpp"
#include "data/PcdBin.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const lcpr::RangeProjection reference;  // 32 x 1056, the parity settings
  try {
    const lcpr::PointCloud cloud = lcpr::PcdBin::parse(data, size, "fuzz.pcd.bin");
    const lcpr::RangeProjectionResult r = reference.project(cloud);
    // Every input point is counted exactly once (RangeProjectionResult's contract).
    if (r.points_in != cloud.size() ||
        r.projected + r.dropped_non_finite + r.dropped_close_box + r.dropped_out_of_range != r.points_in)
      __builtin_trap();
    for (float v : r.image.data)
      if (!(v == -1.0f || (v >= 0.0f && v <= 80.0f))) __builtin_trap();  // -1 or a kept range
  } catch (const lcpr::Error&) {
  }
  return 0;
}
