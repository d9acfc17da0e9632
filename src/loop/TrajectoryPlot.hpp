#pragma once
// The trajectories of a drive from above, as an SVG picture: ground truth, the drifted odometry,
// the optimised estimate, and the loop edges (between the optimised positions).
#include <filesystem>
#include <string>
#include <vector>

#include "core/Pose.hpp"
#include "loop/LoopEdge.hpp"

namespace lcpr {

struct TrajectoryPlot {
  std::vector<Pose> truth, drifted, optimised;  ///< any may be empty; equal lengths otherwise
  std::vector<LoopEdge> loops;
  std::string title;

  /// The SVG document (x east, y north; metres scaled to fit 800 x 800 px with a legend).
  std::string svg() const;
  /// svg(), written atomically.
  void write(const std::filesystem::path& path) const;
};

}  // namespace lcpr
