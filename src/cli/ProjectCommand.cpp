#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "cli/Commands.hpp"
#include "cli/ImageSizeOption.hpp"
#include "core/MachineLimits.hpp"
#include "core/RangeProjection.hpp"
#include "core/RotateYaw.hpp"
#include "data/FileBytes.hpp"
#include "data/PcdBin.hpp"

namespace lcpr::cli {
namespace {

struct ProjectOptions {
  std::string lidar, out, size = "32x1056";
  RangeProjectionSettings settings;
  double rotate_yaw = 0.0;
};

void runProject(const ProjectOptions& o) {
  RangeProjectionSettings s = o.settings;
  std::tie(s.height, s.width) = parseImageSize(o.size, "--range-size");
  // The range image and the projection's per-pixel depth and index buffers.
  checkMemoryFits("--range-size " + o.size, static_cast<std::uint64_t>(s.height) * s.width * 16,
                  "the range image");
  const RangeProjection projection(s);
  PointCloud cloud = PcdBin::read(o.lidar);
  if (o.rotate_yaw != 0.0) cloud = rotateYaw(cloud, o.rotate_yaw);
  const RangeProjectionResult r = projection.project(cloud);
  writeFileAtomic(o.out, r.image.data.data(), r.image.data.size() * sizeof(float));
  std::size_t filled = 0;
  for (float v : r.image.data) filled += v != -1.0f;
  std::cout << o.lidar << ": " << r.points_in << " points -> " << o.out << " (" << s.height << "x" << s.width
            << " float32, row-major, little-endian, -1 = empty)\n"
            << "projected " << r.projected << " into " << filled << " pixels; dropped: non-finite "
            << r.dropped_non_finite << ", close box " << r.dropped_close_box << ", out of range "
            << r.dropped_out_of_range << "\n";
}

}  // namespace

void addProjectCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("project", "Project a LiDAR sweep (.pcd.bin) into a range image (float32 file)");
  auto o = std::make_shared<ProjectOptions>();
  cmd->add_option("--lidar", o->lidar, "nuScenes sweep: float32 x 5 per point (x y z intensity ring)")
      ->required();
  cmd->add_option("--out", o->out, "output: H x W float32, row-major, little-endian")->required();
  cmd->add_option("--range-size", o->size, "range image size HEIGHTxWIDTH")->capture_default_str();
  auto& s = o->settings;
  cmd->add_option("--fov-up", s.fov_up_deg, "elevation of the top row edge, degrees")->capture_default_str();
  cmd->add_option("--fov-down", s.fov_down_deg, "elevation of the bottom row edge, degrees")
      ->capture_default_str();
  cmd->add_option("--min-range", s.min_range, "keep points with range > this, metres")->capture_default_str();
  cmd->add_option("--max-range", s.max_range, "keep points with range < this, metres")->capture_default_str();
  cmd->add_option("--close-box", s.close_box_half, "drop points with |x| < b and |y| < b, metres (0: off)")
      ->capture_default_str();
  cmd->add_option("--yaw-offset", s.yaw_offset_deg, "rotation about z before projecting, degrees")
      ->capture_default_str();
  cmd->add_option("--rotate-yaw", o->rotate_yaw,
                  "rotate the sweep about z first, degrees (the paper's yaw experiment)")
      ->capture_default_str();
  cmd->callback([o] { runProject(*o); });
}

}  // namespace lcpr::cli
