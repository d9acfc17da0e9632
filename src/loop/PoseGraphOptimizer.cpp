#include "loop/PoseGraphOptimizer.hpp"

#include <open3d/pipelines/registration/GlobalOptimization.h>
#include <open3d/pipelines/registration/PoseGraph.h>
#include <open3d/utility/Logging.h>

#include <Eigen/Core>
#include <chrono>

#include "core/Error.hpp"
#include "loop/Open3dPose.hpp"

namespace lcpr {
namespace {

namespace reg = open3d::pipelines::registration;
using open3d_pose::matrixOf;
using open3d_pose::open3dInformation;
using open3d_pose::poseOf;

}  // namespace

PoseGraphResult optimisePoseGraph(const std::vector<Pose>& poses,
                                  const std::vector<std::array<double, 36>>& odometry_information,
                                  const std::vector<LoopEdge>& loops) {
  const auto t0 = std::chrono::steady_clock::now();
  if (poses.size() >= 2 && odometry_information.size() + 1 != poses.size())
    throw Error("pose graph: " + std::to_string(odometry_information.size()) + " odometry informations for " +
                std::to_string(poses.size()) + " poses (one per step is needed)");
  reg::PoseGraph graph;
  for (const Pose& p : poses) graph.nodes_.emplace_back(matrixOf(p));
  // Open3D's edge (source s, target t, T) constrains T ~ pose_t^-1 pose_s (s's frame in t's).
  for (std::size_t i = 1; i < poses.size(); ++i)
    graph.edges_.emplace_back(static_cast<int>(i - 1), static_cast<int>(i),
                              matrixOf(poses[i].inverse() * poses[i - 1]),
                              open3dInformation(odometry_information[i - 1]), /*uncertain=*/false);
  for (const LoopEdge& e : loops) {
    if (e.from >= poses.size() || e.to >= poses.size())
      throw Error("pose graph: a loop edge names frame " + std::to_string(std::max(e.from, e.to)) + " of " +
                  std::to_string(poses.size()));
    // LoopEdge::relative maps the earlier frame (to) into the later (from): source to, target from.
    graph.edges_.emplace_back(static_cast<int>(e.to), static_cast<int>(e.from), matrixOf(e.relative),
                              open3dInformation(e.information), /*uncertain=*/true);
  }
  PoseGraphResult out;
  if (!poses.empty()) {
    const auto verbosity = open3d::utility::GetVerbosityLevel();
    open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
    reg::GlobalOptimizationOption option(/*max_correspondence_distance=*/1.0, /*edge_prune_threshold=*/0.25,
                                         /*preference_loop_closure=*/1.0, /*reference_node=*/0);
    reg::GlobalOptimization(graph, reg::GlobalOptimizationLevenbergMarquardt(),
                            reg::GlobalOptimizationConvergenceCriteria(), option);
    open3d::utility::SetVerbosityLevel(verbosity);
  }
  for (const auto& n : graph.nodes_) out.poses.push_back(poseOf(n.pose_));
  for (const auto& e : graph.edges_)
    if (e.uncertain_ && e.confidence_ >= 0.25) ++out.loop_edges_kept;
  out.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace lcpr
