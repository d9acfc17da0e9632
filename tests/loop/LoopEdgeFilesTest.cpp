// Loop edges in g2o, TUM-style text and JSON, read back and checked against what was written.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "loop/LoopEdgeFiles.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

Pose somePose(double k) {
  Pose p = Pose::fromYaw(0.3 * k, {10.0 * k, -2.0 * k, 0.5});
  // A small roll as well, so that x and y of the quaternion are not zero.
  Pose roll;
  roll.rotation = {std::cos(0.05 * k), std::sin(0.05 * k), 0.0, 0.0};
  return p * roll;
}

double poseError(const Pose& a, const Pose& b) {
  const Pose e = a.inverse() * b;
  return std::hypot(e.translation[0], e.translation[1], e.translation[2]) + e.angle();
}

std::vector<LoopEdge> someEdges() {
  LoopEdge e;
  e.from = 7;
  e.to = 2;
  e.from_token = "tok7";
  e.to_token = "tok2";
  e.from_timestamp_us = 1'600'000'007'000'000;
  e.to_timestamp_us = 1'600'000'002'500'000;
  e.relative = somePose(0.4);
  for (int i = 0; i < 6; ++i) e.information[7 * i] = 100.0 + i;
  e.information[1] = e.information[6] = 3.0;   // tx-ty
  e.information[3] = e.information[18] = 5.0;  // tx-rx
  e.fitness = 0.9;
  e.rmse_m = 0.2;
  e.descriptor_distance = 0.12;
  return {e};
}

std::vector<std::string> fields(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string f; in >> f;) out.push_back(f);
  return out;
}

TEST(LoopEdgeFiles, G2oHasEveryVertexOdometryAndTheLoopInG2osUnits) {
  test::TempDir dir;
  std::vector<Pose> poses;
  for (int i = 0; i < 8; ++i) poses.push_back(somePose(0.1 * i));
  std::array<double, 36> odo{};
  for (int i = 0; i < 6; ++i) odo[7 * i] = 1.0;
  const auto edges = someEdges();
  writeLoopEdges(dir / "g.g2o", poses, odo, edges);
  std::ifstream in(dir / "g.g2o");
  std::vector<std::vector<std::string>> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(fields(l));
  ASSERT_EQ(lines.size(), 8u + 7u + 1u);
  EXPECT_EQ(lines[0][0], "VERTEX_SE3:QUAT");
  ASSERT_EQ(lines[0].size(), 9u);
  for (const auto& l : lines)
    if (l[0] == "EDGE_SE3:QUAT") {
      EXPECT_EQ(l.size(), 3u + 7u + 21u);
    }
  // Odometry edge 3 -> 4 is x_3^-1 x_4.
  const auto& odo34 = lines[8 + 3];
  ASSERT_EQ(odo34[1], "3");
  const Pose rel = poses[3].inverse() * poses[4];
  EXPECT_NEAR(std::stod(odo34[3]), rel.translation[0], 1e-8);
  const auto& loop = lines.back();
  EXPECT_EQ(loop[1], "7");
  EXPECT_EQ(loop[2], "2");
  Pose back;
  back.translation = {std::stod(loop[3]), std::stod(loop[4]), std::stod(loop[5])};
  back.rotation = {std::stod(loop[9]), std::stod(loop[6]), std::stod(loop[7]), std::stod(loop[8])};
  EXPECT_LT(poseError(back, edges[0].relative), 1e-7);
  // Upper triangle row by row: (0,0) (0,1) .. (0,5) (1,1) ..; rotation entries in q units.
  EXPECT_NEAR(std::stod(loop[10]), 100.0, 1e-9);           // tx-tx
  EXPECT_NEAR(std::stod(loop[11]), 3.0, 1e-9);             // tx-ty
  EXPECT_NEAR(std::stod(loop[13]), 2 * 5.0, 1e-9);         // tx-rx: one rotation index, x2
  EXPECT_NEAR(std::stod(loop[10 + 15]), 4 * 103.0, 1e-9);  // rx-rx: x4
  EXPECT_THROW(writeLoopEdges(dir / "g.pcd", poses, odo, edges), Error);
  EXPECT_THROW(writeG2o(dir / "short.g2o", {poses[0]}, odo, edges), Error);
}

TEST(LoopEdgeFiles, TumAndJsonCarryTheSameEdge) {
  test::TempDir dir;
  const auto edges = someEdges();
  writeLoopEdges(dir / "e.tum", {}, {}, edges);
  std::ifstream tum(dir / "e.tum");
  std::string header, line;
  std::getline(tum, header);
  std::getline(tum, line);
  EXPECT_EQ(header[0], '#');
  const auto f = fields(line);
  ASSERT_EQ(f.size(), 9u);
  EXPECT_EQ(f[0], "1600000007.000000");
  EXPECT_EQ(f[1], "1600000002.500000");
  writeLoopEdges(dir / "e.json", {}, {}, edges);
  std::ifstream js(dir / "e.json");
  const nlohmann::json doc = nlohmann::json::parse(js);
  EXPECT_EQ(doc["format"], "lcpr-loop-edges");
  ASSERT_EQ(doc["edges"].size(), 1u);
  const auto& e = doc["edges"][0];
  EXPECT_EQ(e["from_token"], "tok7");
  EXPECT_EQ(e["information"].size(), 36u);
  EXPECT_NEAR(e["translation"][0].get<double>(), std::stod(f[2]), 1e-8);
  EXPECT_NEAR(e["fitness"].get<double>(), 0.9, 1e-12);
}

}  // namespace
}  // namespace lcpr
