// Drift correction: a drive around a block twice, its odometry drifted by OdometryDrift, loop
// edges between the laps; the optimised trajectory's error is a fraction of the drifted one's. A
// single wrong loop edge (a place confused with another 40 m away) among true ones is switched
// off by the optimiser's line process; loop candidates are verified before they reach the graph
// all the same, as many wrong edges agreeing with each other would not be.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/Error.hpp"
#include "loop/OdometryDrift.hpp"
#include "loop/PoseGraphOptimizer.hpp"
#include "loop/TrajectoryError.hpp"
#include "loop/TrajectoryPlot.hpp"

namespace lcpr {
namespace {

constexpr double kHalfPi = 1.57079632679489661923;

/// Two laps around a 120 m x 80 m block, a frame every 2 m, turning left at the corners.
std::vector<Pose> twoLaps() {
  std::vector<Pose> poses;
  Pose p;
  for (int lap = 0; lap < 2; ++lap)
    for (double side : {120.0, 80.0, 120.0, 80.0}) {
      for (int k = 0; k < static_cast<int>(side / 2.0); ++k) {
        poses.push_back(p);
        p = p * Pose::fromYaw(0.0, {2.0, 0.0, 0.0});
      }
      p = p * Pose::fromYaw(kHalfPi);
    }
  return poses;
}

std::array<double, 36> diagonal(double t, double r) {
  std::array<double, 36> info{};
  for (int i = 0; i < 3; ++i) info[7 * i] = t;
  for (int i = 3; i < 6; ++i) info[7 * i] = r;
  return info;
}

/// Loop edges from the second lap to the first, every 10th frame: the true relative pose.
std::vector<LoopEdge> trueLoops(const std::vector<Pose>& truth) {
  std::vector<LoopEdge> loops;
  const std::size_t lap = truth.size() / 2;
  for (std::size_t i = lap; i < truth.size(); i += 10) {
    LoopEdge e;
    e.from = i;
    e.to = i - lap;
    e.relative = truth[i].inverse() * truth[i - lap];
    e.information = diagonal(1e3, 1e4);
    loops.push_back(e);
  }
  return loops;
}

std::vector<std::array<double, 36>> odometryInfo(const std::vector<Pose>& poses, const DriftSettings& s) {
  std::vector<std::array<double, 36>> info;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const Pose m = poses[i - 1].inverse() * poses[i];
    info.push_back(odometryInformation(s, std::hypot(m.translation[0], m.translation[1])));
  }
  return info;
}

TEST(PoseGraph, LoopEdgesBetweenTheLapsUndoTheDrift) {
  const std::vector<Pose> truth = twoLaps();
  DriftSettings drift;
  drift.seed = 3;
  const std::vector<Pose> drifted = driftedTrajectory(truth, drift);
  ASSERT_EQ(drifted.size(), truth.size());
  EXPECT_EQ(drifted.front().translation, truth.front().translation);
  const TrajectoryError before = TrajectoryError::of(drifted, truth);
  const std::vector<LoopEdge> loops = trueLoops(truth);
  const PoseGraphResult r = optimisePoseGraph(drifted, odometryInfo(drifted, drift), loops);
  const TrajectoryError after = TrajectoryError::of(r.poses, truth);
  std::printf(
      "[pose graph] %zu frames, %zu loop edges (%zu kept): ATE %.2f m (max %.2f) -> %.3f m (max %.3f), %.0f "
      "ms\n",
      truth.size(), loops.size(), r.loop_edges_kept, before.rmse_m, before.max_m, after.rmse_m, after.max_m,
      r.milliseconds);
  EXPECT_GT(before.rmse_m, 2.0) << "the drift model drifts";
  EXPECT_LT(after.rmse_m, before.rmse_m / 5.0);
  EXPECT_EQ(r.loop_edges_kept, loops.size());

  // A false loop: frame i taken for a place 40 m further along the first lap.
  std::vector<LoopEdge> with_false = loops;
  LoopEdge bad = loops[3];
  bad.to += 20;
  bad.relative =
      truth[bad.from].inverse() * truth[bad.from - truth.size() / 2];  // claims to be the old place
  with_false.push_back(bad);
  const PoseGraphResult worse = optimisePoseGraph(drifted, odometryInfo(drifted, drift), with_false);
  const TrajectoryError wrong = TrajectoryError::of(worse.poses, truth);
  std::printf("[pose graph] with one false loop edge: ATE %.3f m (max %.3f), %zu of %zu loop edges kept\n",
              wrong.rmse_m, wrong.max_m, worse.loop_edges_kept, with_false.size());
  EXPECT_EQ(worse.loop_edges_kept, loops.size()) << "the false edge is pruned";
  EXPECT_LT(wrong.rmse_m, 1.2 * after.rmse_m);

  TrajectoryPlot plot{truth, drifted, r.poses, loops, "two laps"};
  const std::string svg = plot.svg();
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("optimised"), std::string::npos);
  EXPECT_NE(svg.find("polyline"), std::string::npos);
}

TEST(PoseGraph, MismatchedInputsAreErrors) {
  const std::vector<Pose> truth = twoLaps();
  EXPECT_THROW(TrajectoryError::of({truth[0]}, truth), Error);
  EXPECT_THROW(optimisePoseGraph(truth, {}, {}), Error);
  LoopEdge e;
  e.from = truth.size();
  EXPECT_THROW(optimisePoseGraph(truth, odometryInfo(truth, {}), {e}), Error);
}

}  // namespace
}  // namespace lcpr
