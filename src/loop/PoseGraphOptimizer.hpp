#pragma once
// Pose-graph optimisation of a drive: odometry edges between consecutive frames and loop edges,
// solved by Open3D 0.16's GlobalOptimization (Levenberg-Marquardt over SE(3) with Choi et al.'s
// line process on the loop edges, which can switch off a loop edge that contradicts the rest).
#include <array>
#include <vector>

#include "core/Pose.hpp"
#include "loop/LoopEdge.hpp"

namespace lcpr {

struct PoseGraphResult {
  std::vector<Pose> poses;          ///< optimised, one per frame (frame 0 held fixed)
  std::size_t loop_edges_kept = 0;  ///< loop edges the line process kept (weight >= the prune threshold)
  double milliseconds = 0.0;
};

/// `poses`: the odometry's poses (the initial estimate; odometry edges are their relative poses);
/// `odometry_information` per step (tx..rz, row-major; odometryInformation); `loops`: LoopEdge::from
/// and ::to index `poses`. Open3D solves a dense linear system of 6 x frames unknowns per
/// iteration: meant for drives of up to a few thousand frames.
PoseGraphResult optimisePoseGraph(const std::vector<Pose>& poses,
                                  const std::vector<std::array<double, 36>>& odometry_information,
                                  const std::vector<LoopEdge>& loops);

}  // namespace lcpr
