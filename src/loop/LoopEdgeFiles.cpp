#include "loop/LoopEdgeFiles.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/Error.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {
namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

/// t x y z qx qy qz qw of a pose (g2o's and TUM's order).
std::string poseText(const Pose& p) {
  const double sign = p.rotation[0] < 0 ? -1.0 : 1.0;  // w >= 0: the error g2o measures is q_xyz
  std::string s;
  for (double t : p.translation) s += num(t) + " ";
  for (int i : {1, 2, 3, 0}) s += num(sign * p.rotation[i]) + (i == 0 ? "" : " ");
  return s;
}

/// The 21 upper-triangular entries of a (t, r) information matrix in g2o's (t, q_xyz) units.
std::string g2oInformation(const std::array<double, 36>& info) {
  std::string s;
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) {
      const double scale = (r >= 3 ? 2.0 : 1.0) * (c >= 3 ? 2.0 : 1.0);  // r = 2 q_xyz for small angles
      s += (s.empty() ? "" : " ") + num(info[6 * r + c] * scale);
    }
  return s;
}

}  // namespace

void writeG2o(const std::filesystem::path& path, const std::vector<Pose>& poses,
              const std::array<double, 36>& odometry_information, const std::vector<LoopEdge>& loops) {
  std::ostringstream out;
  for (std::size_t i = 0; i < poses.size(); ++i)
    out << "VERTEX_SE3:QUAT " << i << " " << poseText(poses[i]) << "\n";
  const std::string odo = g2oInformation(odometry_information);
  for (std::size_t i = 1; i < poses.size(); ++i)
    out << "EDGE_SE3:QUAT " << i - 1 << " " << i << " " << poseText(poses[i - 1].inverse() * poses[i]) << " "
        << odo << "\n";
  // An edge i -> j measures x_i^-1 x_j, the pose of j in i: ours is the earlier frame in the later.
  for (const LoopEdge& e : loops) {
    if (e.from >= poses.size() || e.to >= poses.size())
      throw Error::at(path.string(), "a loop edge names frame " + std::to_string(std::max(e.from, e.to)) +
                                         " of a drive of " + std::to_string(poses.size()));
    out << "EDGE_SE3:QUAT " << e.from << " " << e.to << " " << poseText(e.relative) << " "
        << g2oInformation(e.information) << "\n";
  }
  writeFileAtomic(path, out.str());
}

void writeTumEdges(const std::filesystem::path& path, const std::vector<LoopEdge>& loops) {
  std::ostringstream out;
  out << "# from_time to_time tx ty tz qx qy qz qw  (seconds; the earlier frame in the later one)\n";
  for (const LoopEdge& e : loops) {
    char times[64];
    std::snprintf(times, sizeof times, "%.6f %.6f ", 1e-6 * static_cast<double>(e.from_timestamp_us),
                  1e-6 * static_cast<double>(e.to_timestamp_us));
    out << times << poseText(e.relative) << "\n";
  }
  writeFileAtomic(path, out.str());
}

void writeJsonEdges(const std::filesystem::path& path, const std::vector<LoopEdge>& loops) {
  nlohmann::json edges = nlohmann::json::array();
  for (const LoopEdge& e : loops)
    edges.push_back({{"from", e.from},
                     {"to", e.to},
                     {"from_token", e.from_token},
                     {"to_token", e.to_token},
                     {"from_timestamp_us", e.from_timestamp_us},
                     {"to_timestamp_us", e.to_timestamp_us},
                     {"translation", e.relative.translation},
                     {"rotation_wxyz", e.relative.rotation},
                     {"information", e.information},
                     {"fitness", e.fitness},
                     {"rmse_m", e.rmse_m},
                     {"descriptor_distance", e.descriptor_distance}});
  const nlohmann::json doc = {{"format", "lcpr-loop-edges"}, {"version", 1}, {"edges", edges}};
  writeFileAtomic(path, doc.dump(1) + "\n");
}

void checkLoopEdgesPath(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext != ".g2o" && ext != ".tum" && ext != ".txt" && ext != ".json")
    throw Error::at(path.string(), "unknown loop-edge format '" + ext + "' (use .g2o, .tum, .txt or .json)");
}

void writeLoopEdges(const std::filesystem::path& path, const std::vector<Pose>& poses,
                    const std::array<double, 36>& odometry_information, const std::vector<LoopEdge>& loops) {
  const std::string ext = path.extension().string();
  if (ext == ".g2o") return writeG2o(path, poses, odometry_information, loops);
  if (ext == ".tum" || ext == ".txt") return writeTumEdges(path, loops);
  checkLoopEdgesPath(path);
  writeJsonEdges(path, loops);
}

}  // namespace lcpr
