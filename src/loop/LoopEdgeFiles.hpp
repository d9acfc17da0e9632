#pragma once
// Loop edges in the file formats pose-graph tools read: g2o (VERTEX_SE3:QUAT / EDGE_SE3:QUAT),
// TUM-style text and JSON. Each writes atomically (temporary file, rename).
#include <filesystem>
#include <vector>

#include "core/Pose.hpp"
#include "loop/LoopEdge.hpp"

namespace lcpr {

/// A g2o pose graph: one VERTEX_SE3:QUAT per frame (its pose in `poses`, the sensor frame in the
/// world), an EDGE_SE3:QUAT between consecutive frames (their relative pose from `poses`, with
/// `odometry_information`), and one per loop edge. g2o's edge error is (t, q_xyz) of the unit
/// quaternion (w >= 0), about half the rotation angle: the rotation blocks of our (t, r)
/// information are scaled by 1/4 (r-r) and 1/2 (t-r) to it. The 21 upper-triangular entries are
/// written row by row.
void writeG2o(const std::filesystem::path& path, const std::vector<Pose>& poses,
              const std::array<double, 36>& odometry_information, const std::vector<LoopEdge>& loops);

/// One line per loop edge: "from_time to_time tx ty tz qx qy qz qw" (seconds, metres, the
/// quaternion of `relative`), after a '#' header naming the columns, as TUM's trajectory format.
void writeTumEdges(const std::filesystem::path& path, const std::vector<LoopEdge>& loops);

/// {"format": "lcpr-loop-edges", "version": 1, "edges": [{from, to, tokens, timestamps,
/// translation, rotation_wxyz, information (36, row-major, tx ty tz rx ry rz), fitness, rmse_m,
/// descriptor_distance}]}.
void writeJsonEdges(const std::filesystem::path& path, const std::vector<LoopEdge>& loops);

/// lcpr::Error naming the path unless its extension is one writeLoopEdges knows.
void checkLoopEdgesPath(const std::filesystem::path& path);

/// By the path's extension: .g2o, .tum / .txt, .json; anything else is an lcpr::Error naming it.
void writeLoopEdges(const std::filesystem::path& path, const std::vector<Pose>& poses,
                    const std::array<double, 36>& odometry_information, const std::vector<LoopEdge>& loops);

}  // namespace lcpr
