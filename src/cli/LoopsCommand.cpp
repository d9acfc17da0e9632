// lcpr loops: loop-closure detection over a drive (one or more scenes, or a whole log), in time
// order: each frame is searched among the places seen more than N seconds before, then inserted.
// A candidate is accepted by its descriptor distance (a frozen threshold, or one chosen on this
// drive's ground truth for reporting) and, with --verify, by registering the two LiDAR sweeps.
// Verified loops become loop edges (--edges: g2o, TUM, JSON); with --drift the ground-truth poses
// are corrupted by an odometry drift model and --optimise corrects them with the loop edges
// (absolute trajectory error before and after, --plot an SVG of the trajectories).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "cli/Commands.hpp"
#include "cli/ModelLoading.hpp"
#include "cli/ProgressPrinter.hpp"
#include "core/Error.hpp"
#include "core/MachineLimits.hpp"
#include "data/FileBytes.hpp"
#include "data/NuScenesDataset.hpp"
#include "data/PcdBin.hpp"
#include "eval/LoopClosureDetector.hpp"
#include "loop/LoopEdgeFiles.hpp"
#include "loop/LoopThresholds.hpp"
#include "loop/OdometryDrift.hpp"
#include "loop/PoseGraphOptimizer.hpp"
#include "loop/SweepRegistration.hpp"
#include "loop/TrajectoryError.hpp"
#include "loop/TrajectoryPlot.hpp"
#include "loop/VehicleOffset.hpp"
#include "runtime/ModelLoader.hpp"

namespace lcpr::cli {
namespace {

struct LoopsOptions {
  ModelOptions model;
  std::string dataroot, out, log;
  std::vector<std::string> scenes;
  LoopClosureSettings loops;
  bool all = false, quiet = false;
  bool verify = false;
  RegistrationSettings registration;
  std::string thresholds_in, thresholds_out, edges, plot;
  bool drift = false, optimise = false;
  DriftSettings drift_settings;
};

/// The drive's samples: the scenes named (by name or token) or every scene of a log, in time order.
std::vector<SampleRecord> driveSamples(const NuScenesDataset& dataset, const LoopsOptions& o) {
  if (o.scenes.empty() == o.log.empty()) throw Error("lcpr loops: give --scene (one or more) or --log");
  std::set<std::string> wanted(o.scenes.begin(), o.scenes.end());
  std::set<std::string> found;
  std::vector<SampleRecord> out;
  for (const SceneRecord& s : dataset.scenes) {
    const bool take = o.log.empty() ? (wanted.count(s.name) || wanted.count(s.token)) : s.logfile == o.log;
    if (!take) continue;
    found.insert(wanted.count(s.name) ? s.name : s.token);
    out.insert(out.end(), dataset.samples.begin() + static_cast<std::ptrdiff_t>(s.first_sample),
               dataset.samples.begin() + static_cast<std::ptrdiff_t>(s.first_sample + s.num_samples));
  }
  for (const std::string& w : wanted) {
    if (!found.count(w)) throw Error::at(o.dataroot, "no scene named or with token '" + w + "'");
  }
  if (out.empty()) throw Error::at(o.dataroot, "no scene of log '" + o.log + "'");
  std::stable_sort(out.begin(), out.end(),
                   [](const SampleRecord& a, const SampleRecord& b) { return a.timestamp < b.timestamp; });
  return out;
}

nlohmann::json candidateJson(const LoopCandidate& c) {
  nlohmann::json j = {{"frame", c.frame},
                      {"token", c.record.token},
                      {"timestamp_us", c.record.timestamp_us},
                      {"x", c.record.xy.x},
                      {"y", c.record.xy.y},
                      {"revisit_possible", c.revisit},
                      {"nearest_place_m", c.nearest_place_m}};
  if (c.has_candidate) {
    j["candidate"] = {
        {"token", c.match.record.token},
        {"distance", c.match.distance},
        {"metres_apart", c.match_distance_m},
        {"true", c.true_match},
        {"accepted", c.accepted},
        {"seconds_earlier", 1e-6 * static_cast<double>(c.record.timestamp_us - c.match.record.timestamp_us)}};
    if (c.verification != LoopVerification::NotRun)
      j["candidate"]["verification"] = {{"passed", c.verification == LoopVerification::Passed},
                                        {"fitness", c.registration.fitness},
                                        {"rmse_m", c.registration.rmse_m},
                                        {"milliseconds", c.registration.milliseconds}};
  }
  return j;
}

void printCandidates(const std::vector<LoopCandidate>& candidates, bool all) {
  for (const LoopCandidate& c : candidates) {
    if (!c.has_candidate || (!all && !c.accepted)) continue;
    std::ostringstream line;
    line << "  frame " << c.frame << " " << c.record.token << " -> " << c.match.record.token << "  distance "
         << fixed(c.match.distance, 4) << "  " << fixed(c.match_distance_m, 1) << " m apart, "
         << fixed(1e-6 * static_cast<double>(c.record.timestamp_us - c.match.record.timestamp_us), 1)
         << " s earlier  " << (c.true_match ? "TRUE" : "false");
    if (c.verification != LoopVerification::NotRun)
      line << "  registration fitness " << fixed(c.registration.fitness, 3) << " RMSE "
           << fixed(c.registration.rmse_m, 3) << " m"
           << (c.verification == LoopVerification::Failed ? " FAILED" : "");
    line << (c.accepted ? "" : " (rejected)");
    std::cout << line.str() << "\n";
  }
}

/// The LIDAR_TOP sensor's pose in the world at a sample (ego pose x calibration).
Pose sensorPose(const SampleRecord& s) {
  return s.lidar.ego_pose * s.lidar.calibration.sensor_to_ego;
}

std::string driveText(const LoopsOptions& o) {
  std::string s = o.dataroot + (o.log.empty() ? " scenes" : " log " + o.log);
  for (const std::string& scene : o.scenes) s += " " + scene;
  return s;
}

void checkOptions(const LoopsOptions& o) {
  if (o.model.checkpoints.size() != 1) throw Error("--checkpoint: give exactly one");
  if (o.scenes.empty() == o.log.empty()) throw Error("lcpr loops: give --scene (one or more) or --log");
  if (!o.thresholds_in.empty() && (o.loops.threshold >= 0.0 || o.loops.target_precision >= 0.0))
    throw Error("--thresholds: the file sets the threshold; leave out --threshold and --target-precision");
  if (!o.thresholds_out.empty() && o.loops.threshold >= 0.0)
    throw Error("--save-thresholds: the threshold is chosen on this drive; leave out --threshold");
  if (!o.thresholds_out.empty() && !o.thresholds_in.empty())
    throw Error("--save-thresholds: give either it or --thresholds");
  if (!o.edges.empty() && !o.verify && o.thresholds_in.empty())
    throw Error("--edges: loop edges need their relative pose: add --verify");
  if (!o.edges.empty()) checkLoopEdgesPath(o.edges);
  if ((o.optimise || !o.plot.empty()) && !o.drift) throw Error("--optimise and --plot need --drift");
  if (o.optimise && !o.verify && o.thresholds_in.empty())
    throw Error("--optimise: the pose graph needs verified loop edges: add --verify");
  if (o.loops.target_precision > 1.0 || (o.loops.target_precision >= 0.0 && o.loops.target_precision <= 0.0))
    throw Error("--target-precision: expected a value in (0, 1]");
}

void runLoops(LoopsOptions o) {
  applyModelOptions(o.model);
  checkOptions(o);
  LoopThresholds frozen;
  if (!o.thresholds_in.empty()) {  // before the dataset and the checkpoint: cheap errors first
    frozen = LoopThresholds::read(o.thresholds_in);
    o.loops.threshold = frozen.threshold;
    o.loops.exclude_recent_s = frozen.exclude_recent_s;
    o.loops.positive_radius_m = frozen.positive_radius_m;
    o.verify = frozen.verify;
    o.registration = frozen.registration;
  }
  if (!o.thresholds_out.empty() && o.loops.target_precision < 0.0) o.loops.target_precision = 1.0;
  if (!o.edges.empty() && !o.verify)
    throw Error("--edges: the thresholds file has no verification; loop edges need it");
  NuScenesOptions opts;
  opts.dataroot = o.dataroot;
  const NuScenesDataset dataset = NuScenesDataset::load(opts);
  const std::vector<SampleRecord> drive = driveSamples(dataset, o);
  if (o.optimise) {
    // Open3D's GlobalOptimization solves a dense system of 6 unknowns a frame (a few copies of it).
    const auto unknowns = static_cast<std::uint64_t>(6 * drive.size());
    checkMemoryFits("--optimise", 4 * sizeof(double) * unknowns * unknowns,
                    "the pose graph of " + std::to_string(drive.size()) + " frames (a dense " +
                        std::to_string(unknowns) + " x " + std::to_string(unknowns) + " system)");
  }
  const LoadedModel m = loadModelOf(o.model);
  const std::string digest = weightsDigest(m.net);
  if (!o.thresholds_in.empty() && frozen.weights_digest != digest)
    throw Error::at(o.thresholds_in, "was chosen for other weights (digest " + frozen.weights_digest +
                                         ", the checkpoint's " + digest + ")");
  std::cout << "lcpr loops: " << drive.size() << " frames over "
            << fixed(1e-6 * static_cast<double>(drive.back().timestamp - drive.front().timestamp), 1)
            << " s; places of the last " << o.loops.exclude_recent_s << " s are not candidates\n";

  const DescriptorPipelineSettings ps = pipelineSettings(o.model);
  PlaceRecognizer recognizer(m.net, ps, PlaceDatabase(256, {}, modelSettingsJson(m, o.model)));
  std::vector<const SampleRecord*> ptrs;
  for (const SampleRecord& s : drive) ptrs.push_back(&s);
  ProgressPrinter printer(o.quiet);
  const auto d0 = std::chrono::steady_clock::now();
  const DescriptorSet set = recognizer.pipeline().describe(ptrs, {}, [&](const DescriptorProgress& p) {
    printer.update("frames", p.done, p.total, p.failed, p.seconds);
  });
  const double describe_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - d0).count();
  LoopClosureDetector detector(recognizer, o.loops);
  const torch::Tensor d = set.descriptors.contiguous();
  std::vector<std::size_t> drive_index;  // candidate -> drive frame
  std::map<std::string, std::size_t> index_of;
  for (std::size_t i = 0; i < drive.size(); ++i) index_of[drive[i].token] = i;
  const auto s0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < drive.size(); ++i) {
    if (!set.valid[i]) continue;
    const float* row = d.data_ptr<float>() + i * 256;
    detector.step(std::vector<float>(row, row + 256),
                  {drive[i].token, {drive[i].x, drive[i].y}, drive[i].timestamp});
    drive_index.push_back(i);
  }
  const double search_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s0).count();
  for (const FrameFailure& f : set.failures)
    std::cerr << "lcpr: skipped " << f.token << ": " << f.message << "\n";

  // Geometric verification: with a frozen threshold, of the candidates it accepts (as online);
  // when the threshold is chosen on this drive, of every candidate.
  double verify_ms = 0.0;
  std::size_t verified = 0;
  if (o.verify) {
    const SweepRegistration registration(o.registration);
    for (std::size_t k = 0; k < detector.candidates().size(); ++k) {
      const LoopCandidate& c = detector.candidates()[k];
      if (!c.has_candidate || (o.loops.threshold >= 0.0 && c.match.distance > o.loops.threshold)) continue;
      const SampleRecord& now = drive[drive_index[k]];
      const SampleRecord& then = drive[index_of.at(c.match.record.token)];
      // The earlier sweep onto the later: p_now = T p_then.
      RegistrationResult r;
      try {
        r = registration.align(PcdBin::read(then.lidar.path), PcdBin::read(now.lidar.path));
      } catch (const Error& e) {  // a sweep the describing substituted (missing or unreadable)
        std::cerr << "lcpr: warning: frame " << now.token << ": not verified: " << e.what() << "\n";
        detector.setVerification(k, r);  // a failed check: not accepted
        continue;
      }
      if (vehicleOffsetM(r.relative, now.lidar.calibration.sensor_to_ego,
                         then.lidar.calibration.sensor_to_ego) > o.loops.positive_radius_m)
        r.accepted = false;
      detector.setVerification(k, r);
      verify_ms += r.milliseconds;
      ++verified;
    }
  }
  const LoopClosureSummary s = detector.summary();
  printCandidates(detector.candidates(), o.all);
  const char* how = s.threshold_from_target_precision ? " (chosen on this drive for the target precision)"
                    : s.threshold_from_max_f1         ? " (max F1 on this drive: an oracle figure)"
                    : !o.thresholds_in.empty()        ? " (frozen, from the thresholds file)"
                                                      : "";
  std::cout << "threshold " << fixed(s.threshold, 4) << how << (o.verify ? ", verified by registration" : "")
            << ": " << s.tp << " true and " << s.fp << " false loop closures accepted, " << s.fn
            << " revisits missed; precision " << fixed(s.precision, 3) << ", recall " << fixed(s.recall, 3)
            << ", F1 " << fixed(s.f1, 3) << " (" << s.frames_with_revisit << " of " << s.frames
            << " frames could close a loop)\n";
  const double frames = static_cast<double>(std::max<std::size_t>(1, detector.candidates().size()));
  std::cout << "per frame: describe " << fixed(1e3 * describe_s / frames, 1) << " ms (batched), search "
            << fixed(search_ms / frames, 2) << " ms";
  if (verified)
    std::cout << "; per verified candidate " << fixed(verify_ms / static_cast<double>(verified), 1) << " ms";
  std::cout << "\n";

  // Loop edges: the accepted, verified candidates.
  std::vector<LoopEdge> edges;
  for (std::size_t k = 0; k < detector.candidates().size(); ++k) {
    const LoopCandidate& c = detector.candidates()[k];
    if (!c.accepted || c.verification != LoopVerification::Passed) continue;
    LoopEdge e;
    e.from = drive_index[k];
    e.to = index_of.at(c.match.record.token);
    e.from_token = c.record.token;
    e.to_token = c.match.record.token;
    e.from_timestamp_us = c.record.timestamp_us;
    e.to_timestamp_us = c.match.record.timestamp_us;
    e.relative = c.registration.relative;
    e.information = c.registration.information;
    e.descriptor_distance = c.match.distance;
    e.fitness = c.registration.fitness;
    e.rmse_m = c.registration.rmse_m;
    edges.push_back(e);
  }
  std::vector<Pose> truth;
  for (const SampleRecord& sample : drive) truth.push_back(sensorPose(sample));
  std::vector<Pose> odometry = truth;
  std::vector<std::array<double, 36>> odometry_info;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const Pose step = truth[i - 1].inverse() * truth[i];
    odometry_info.push_back(odometryInformation(
        o.drift_settings, std::hypot(step.translation[0], step.translation[1], step.translation[2])));
  }
  nlohmann::json drift_json;
  if (o.drift) {
    odometry = driftedTrajectory(truth, o.drift_settings);
    const TrajectoryError before = TrajectoryError::of(odometry, truth);
    drift_json = {{"ate_drifted_m", before.rmse_m}, {"max_error_drifted_m", before.max_m}};
    std::cout << "drifted odometry: ATE " << fixed(before.rmse_m, 2) << " m (max " << fixed(before.max_m, 2)
              << " m)";
    std::vector<Pose> optimised;
    if (o.optimise) {
      const PoseGraphResult g = optimisePoseGraph(odometry, odometry_info, edges);
      const TrajectoryError after = TrajectoryError::of(g.poses, truth);
      optimised = g.poses;
      drift_json["ate_optimised_m"] = after.rmse_m;
      drift_json["max_error_optimised_m"] = after.max_m;
      drift_json["loop_edges"] = edges.size();
      drift_json["loop_edges_kept"] = g.loop_edges_kept;
      drift_json["optimisation_ms"] = g.milliseconds;
      std::cout << "; optimised with " << edges.size() << " loop edges (" << g.loop_edges_kept
                << " kept): ATE " << fixed(after.rmse_m, 2) << " m (max " << fixed(after.max_m, 2) << " m), "
                << fixed(g.milliseconds, 0) << " ms";
    }
    std::cout << "\n";
    if (!o.plot.empty()) {
      TrajectoryPlot{truth, odometry, optimised, edges, "lcpr loops: " + driveText(o)}.write(o.plot);
      std::cout << "wrote " << o.plot << "\n";
    }
  }
  if (!o.edges.empty()) {
    writeLoopEdges(o.edges, odometry,
                   odometry_info.empty() ? std::array<double, 36>{} : odometry_info.front(), edges);
    std::cout << "wrote " << edges.size() << " loop edges to " << o.edges << "\n";
  }
  if (!o.thresholds_out.empty()) {
    if (s.threshold < 0.0)
      throw Error::at(o.thresholds_out, "not written: no threshold reaches precision " +
                                            fixed(o.loops.target_precision, 3) +
                                            " with a true loop on this drive");
    LoopThresholds t;
    t.threshold = s.threshold;
    t.verify = o.verify;
    t.registration = o.registration;
    t.exclude_recent_s = o.loops.exclude_recent_s;
    t.positive_radius_m = o.loops.positive_radius_m;
    t.weights_digest = digest;
    t.variant = variantName(m.net->config().variant);
    t.circular_padding = m.net->config().circular_padding;
    t.target_precision = o.loops.target_precision;
    t.precision = s.precision;
    t.recall = s.recall;
    t.true_loops = s.tp;
    t.false_loops = s.fp;
    t.chosen_on = driveText(o);
    t.write(o.thresholds_out);
    std::cout << "wrote " << o.thresholds_out << "\n";
  }
  if (!o.out.empty()) {
    nlohmann::json frames_json = nlohmann::json::array();
    for (const LoopCandidate& c : detector.candidates()) frames_json.push_back(candidateJson(c));
    nlohmann::json failures = nlohmann::json::array();
    for (const FrameFailure& f : set.failures)
      failures.push_back({{"token", f.token}, {"message", f.message}});
    nlohmann::json doc = {
        {"settings",
         {{"exclude_recent_s", o.loops.exclude_recent_s},
          {"positive_radius_m", o.loops.positive_radius_m},
          {"threshold", s.threshold},
          {"threshold_from_max_f1", s.threshold_from_max_f1},
          {"threshold_from_target_precision", s.threshold_from_target_precision},
          {"frozen_thresholds", o.thresholds_in},
          {"verify", o.verify},
          {"model", modelSettingsJson(m, o.model)}}},
        {"summary",
         {{"frames", s.frames},
          {"frames_with_candidate", s.frames_with_candidate},
          {"frames_with_revisit", s.frames_with_revisit},
          {"tp", s.tp},
          {"fp", s.fp},
          {"fn", s.fn},
          {"tn", s.tn},
          {"precision", s.precision},
          {"recall", s.recall},
          {"f1", s.f1},
          {"loop_edges", edges.size()}}},
        {"timing",
         {{"describe_ms_per_frame", 1e3 * describe_s / frames},
          {"search_ms_per_frame", search_ms / frames},
          {"verified_candidates", verified},
          {"verify_ms_per_candidate", verified ? verify_ms / static_cast<double>(verified) : 0.0}}},
        {"frames", frames_json},
        {"failures", failures}};
    if (o.drift) doc["drift"] = drift_json;
    writeFileAtomic(o.out, doc.dump(1) + "\n");
    std::cout << "wrote " << o.out << "\n";
  }
}

}  // namespace

void addLoopsCommand(CLI::App& app) {
  auto o = std::make_shared<LoopsOptions>();
  auto* cmd = app.add_subcommand("loops", "Loop-closure detection over a drive, with precision and recall");
  addModelOptions(cmd, o->model, false, true);
  cmd->add_option("--dataroot", o->dataroot, "nuScenes-format dataroot")->required();
  cmd->add_option("--scene", o->scenes, "scene name or token (repeat or comma-separate for a longer drive)")
      ->delimiter(',');
  cmd->add_option("--log", o->log, "every scene of this log (logfile name), in time order");
  cmd->add_option("--exclude-recent", o->loops.exclude_recent_s,
                  "seconds: places seen more recently are not candidates")
      ->capture_default_str();
  cmd->add_option("--radius", o->loops.positive_radius_m, "metres: a candidate this close is a true loop")
      ->capture_default_str();
  cmd->add_option("--threshold", o->loops.threshold,
                  "accept candidates with squared L2 distance <= this (default: the max-F1 threshold)");
  cmd->add_flag("--all", o->all, "print every frame's candidate, not only the accepted ones");
  cmd->add_option("--out", o->out, "JSON with every frame's candidate and the counts");
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->add_option("--target-precision", o->loops.target_precision,
                  "choose the threshold on this drive: the most recall at this precision (0..1; default with "
                  "--save-thresholds: 1)");
  cmd->add_flag("--verify", o->verify,
                "verify candidates by registering the two LiDAR sweeps (Generalized ICP)");
  cmd->add_option("--min-fitness", o->registration.min_fitness,
                  "registration: share of points with a match within 1 m needed to accept")
      ->capture_default_str();
  cmd->add_option(
      "--save-thresholds", o->thresholds_out,
      "write the threshold chosen here (and --verify) as a frozen operating point for other drives");
  cmd->add_option("--thresholds", o->thresholds_in,
                  "apply a frozen operating point (--save-thresholds) unchanged");
  cmd->add_option("--edges", o->edges,
                  "write the verified loop edges: .g2o (pose graph), .tum / .txt, .json");
  cmd->add_flag("--drift", o->drift, "corrupt the ground-truth poses with an odometry drift model");
  cmd->add_option("--yaw-drift", o->drift_settings.yaw_bias_deg_per_m,
                  "drift: heading bias, degrees per metre")
      ->capture_default_str();
  cmd->add_option("--drift-seed", o->drift_settings.seed, "drift: seed of the noise")->capture_default_str();
  cmd->add_flag("--optimise", o->optimise,
                "with --drift: correct it by pose-graph optimisation with the loop edges");
  cmd->add_option("--plot", o->plot, "with --drift: an SVG of the true, drifted and optimised trajectories");
  cmd->callback([o] { runLoops(*o); });
}

}  // namespace lcpr::cli
