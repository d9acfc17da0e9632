// lcpr loops: loop-closure detection over a drive (one or more scenes, or a whole log): each frame
// is searched among the places seen more than N seconds before, then inserted; candidates with
// their distance and whether they are true (within 9 m), precision and recall.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <set>
#include <sstream>

#include "cli/Commands.hpp"
#include "cli/ModelLoading.hpp"
#include "cli/ProgressPrinter.hpp"
#include "core/Error.hpp"
#include "data/FileBytes.hpp"
#include "data/NuScenesDataset.hpp"
#include "eval/LoopClosureDetector.hpp"

namespace lcpr::cli {
namespace {

struct LoopsOptions {
  ModelOptions model;
  std::string dataroot, out, log;
  std::vector<std::string> scenes;
  LoopClosureSettings loops;
  bool all = false, quiet = false;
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
         << " s earlier  " << (c.true_match ? "TRUE" : "false") << (c.accepted ? "" : " (rejected)");
    std::cout << line.str() << "\n";
  }
}

void runLoops(const LoopsOptions& o) {
  applyModelOptions(o.model);
  if (o.model.checkpoints.size() != 1) throw Error("--checkpoint: give exactly one");
  if (o.scenes.empty() == o.log.empty()) throw Error("lcpr loops: give --scene (one or more) or --log");
  NuScenesOptions opts;
  opts.dataroot = o.dataroot;
  const NuScenesDataset dataset = NuScenesDataset::load(opts);
  const std::vector<SampleRecord> drive =
      driveSamples(dataset, o);  // before the checkpoint: cheap errors first
  const LoadedModel m = loadModel(o.model.checkpoints[0], o.model.variants.empty() ? "" : o.model.variants[0],
                                  o.model.circular_padding, o.model.precision, o.model.calibration);
  std::cout << "lcpr loops: " << drive.size() << " frames over "
            << fixed(1e-6 * static_cast<double>(drive.back().timestamp - drive.front().timestamp), 1)
            << " s; places of the last " << o.loops.exclude_recent_s << " s are not candidates\n";

  const DescriptorPipelineSettings ps = pipelineSettings(o.model);
  PlaceRecognizer recognizer(m.net, ps, PlaceDatabase(256, {}, modelSettingsJson(m, o.model)));
  std::vector<const SampleRecord*> ptrs;
  for (const SampleRecord& s : drive) ptrs.push_back(&s);
  ProgressPrinter printer(o.quiet);
  const DescriptorSet set = recognizer.pipeline().describe(ptrs, {}, [&](const DescriptorProgress& p) {
    printer.update("frames", p.done, p.total, p.failed, p.seconds);
  });
  LoopClosureDetector detector(recognizer, o.loops);
  const torch::Tensor d = set.descriptors.contiguous();
  for (std::size_t i = 0; i < drive.size(); ++i) {
    if (!set.valid[i]) continue;
    const float* row = d.data_ptr<float>() + i * 256;
    detector.step(std::vector<float>(row, row + 256),
                  {drive[i].token, {drive[i].x, drive[i].y}, drive[i].timestamp});
  }
  for (const FrameFailure& f : set.failures)
    std::cerr << "lcpr: skipped " << f.token << ": " << f.message << "\n";
  const LoopClosureSummary s = detector.summary();
  printCandidates(detector.candidates(), o.all);
  std::cout << "threshold " << fixed(s.threshold, 4) << (s.threshold_from_max_f1 ? " (max F1)" : "") << ": "
            << s.tp << " true and " << s.fp << " false loop closures accepted, " << s.fn
            << " revisits missed; "
            << "precision " << fixed(s.precision, 3) << ", recall " << fixed(s.recall, 3) << ", F1 "
            << fixed(s.f1, 3) << " (" << s.frames_with_revisit << " of " << s.frames
            << " frames could close a loop)\n";
  if (!o.out.empty()) {
    nlohmann::json frames = nlohmann::json::array();
    for (const LoopCandidate& c : detector.candidates()) frames.push_back(candidateJson(c));
    nlohmann::json failures = nlohmann::json::array();
    for (const FrameFailure& f : set.failures)
      failures.push_back({{"token", f.token}, {"message", f.message}});
    const nlohmann::json doc = {{"settings",
                                 {{"exclude_recent_s", o.loops.exclude_recent_s},
                                  {"positive_radius_m", o.loops.positive_radius_m},
                                  {"threshold", s.threshold},
                                  {"threshold_from_max_f1", s.threshold_from_max_f1},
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
                                  {"f1", s.f1}}},
                                {"frames", frames},
                                {"failures", failures}};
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
  cmd->callback([o] { runLoops(*o); });
}

}  // namespace lcpr::cli
