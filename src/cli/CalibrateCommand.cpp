// lcpr calibrate: records the activation ranges int8 inference quantises with (Precision::Int8)
// on frames of a splits role, measures int8 against float32 on other frames of that role and
// times each precision on this CPU; writes the calibration JSON that --precision int8|auto
// --calibration reads (docs/INT8.md).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <iostream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "cli/Commands.hpp"
#include "cli/ModelLoading.hpp"
#include "cli/SignalHandling.hpp"
#include "cli/SplitDescriptors.hpp"
#include "core/CpuFeatures.hpp"
#include "core/Error.hpp"
#include "core/StopRequest.hpp"
#include "data/FileBytes.hpp"
#include "runtime/Int8Calibration.hpp"
#include "runtime/ModelLoader.hpp"

namespace lcpr::cli {
namespace {

struct CalibrateOptions {
  ModelOptions model;
  std::string dataroot, splits, role = "database", out, ranges = "min-max";
  int frames = 32, held_out = 16;
  bool quiet = false;
};

/// `count` of `indices` (count <= indices.size()), spread evenly over them.
std::vector<std::size_t> spread(const std::vector<std::size_t>& indices, std::size_t count) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < count; ++i) out.push_back(indices[i * indices.size() / count]);
  return out;
}

/// Descriptors of `frames` one at a time (the network alone: the frames are prepared) and the
/// median milliseconds a frame.
std::pair<torch::Tensor, double> describeTimed(DescriptorPipeline& pipeline,
                                               const std::vector<PreparedFrame>& frames) {
  pipeline.prepareNetwork();
  pipeline.describeOne(frames.front());  // warm-up: oneDNN builds its kernels on the first call
  std::vector<torch::Tensor> rows;
  std::vector<double> ms;
  for (const PreparedFrame& f : frames) {
    const auto t0 = std::chrono::steady_clock::now();
    rows.push_back(pipeline.describeOne(f));
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    throwIfStopRequested("stopped while measuring the calibration; nothing was written");
  }
  std::sort(ms.begin(), ms.end());
  return {torch::cat(rows, 0), ms[ms.size() / 2]};
}

void runCalibrate(const CalibrateOptions& o) {
  applyModelOptions(o.model);
  if (o.model.checkpoints.size() != 1) throw Error("--checkpoint: give exactly one");
  const std::string variant = o.model.variants.empty() ? "" : o.model.variants[0];
  LoadedModel m = loadModel(o.model.checkpoints[0], variant, o.model.circular_padding, "fp32");
  const RoleSamples role = readRoleSamples(o.dataroot, o.splits, o.role);
  const std::size_t n = role.samples.size();
  if (n < 2)
    throw Error::at(o.splits,
                    "role '" + o.role + "' has " + std::to_string(n) + " sample: calibration needs two");
  const std::size_t cal_count = std::min<std::size_t>(static_cast<std::size_t>(o.frames), (n + 1) / 2);
  const std::size_t held_count = std::min<std::size_t>(static_cast<std::size_t>(o.held_out), n - cal_count);
  std::vector<std::size_t> all(n), rest;
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  const std::vector<std::size_t> cal_indices = spread(all, cal_count);
  std::vector<const SampleRecord*> cal;
  for (const std::size_t i : cal_indices) cal.push_back(&role.samples[i]);
  // Held out: frames of the role that calibrate nothing, spread over those.
  std::set_difference(all.begin(), all.end(), cal_indices.begin(), cal_indices.end(),
                      std::back_inserter(rest));

  const StopPoint stop_point;
  DescriptorPipeline pipeline(m.net, pipelineSettings(o.model));
  LcprNet net = m.net;
  pipeline.prepareNetwork();  // the folded float32 network, which calibration observes
  // Progress of a pass over the calibration frames, and the stop request's check.
  const auto progress = [&](const char* what) {
    return [&o, what](const DescriptorProgress& p) {
      if (!o.quiet)
        std::cerr << "\rlcpr calibrate: " << p.done << "/" << p.total << " " << what << std::flush;
      throwIfStopRequested("stopped while calibrating; nothing was written");
    };
  };
  net->setCalibrating(true);
  const DescriptorSet cal_set = pipeline.describe(cal, {}, progress("calibration frames"));
  net->setCalibrating(false);
  if (!o.quiet) std::cerr << "\n";
  for (const FrameFailure& f : cal_set.failures)
    std::cerr << "lcpr: skipped " << f.token << ": " << f.message << "\n";
  if (o.ranges == "least-squares") {
    // The second pass: the same frames again, into histograms over the ranges just recorded.
    net->setRefiningRanges(true);
    pipeline.describe(cal, {}, progress("frames into the histograms"));
    net->setRefiningRanges(false);
    if (!o.quiet) std::cerr << "\n";
  }
  Int8Calibration c;
  for (std::size_t k = 0; k < cal.size(); ++k)
    if (cal_set.valid[k]) c.frame_tokens.push_back(cal[k]->token);
  if (c.frame_tokens.empty()) throw Error::at(o.splits, "none of the calibration frames could be read");

  // The held-out frames, prepared once for every precision.
  std::vector<PreparedFrame> held;
  for (const std::size_t i : spread(rest, held_count)) {
    try {
      held.push_back(pipeline.preparer().prepare(pipeline.preparer().loader().load(role.samples[i])));
      c.held_out_tokens.push_back(role.samples[i].token);
    } catch (const Error& e) {
      if (o.model.strict) throw;
      std::cerr << "lcpr: skipped " << role.samples[i].token << ": " << e.what() << "\n";
    }
  }
  if (held.empty()) throw Error::at(o.splits, "no held-out frame could be read to measure int8 against fp32");

  c.weights_digest = weightsDigest(net);
  c.variant = variantName(net->config().variant);
  c.circular_padding = o.model.circular_padding;
  c.image_size = o.model.image_size;
  c.range_size = o.model.range_size;
  c.frames = static_cast<int>(c.frame_tokens.size());
  c.ranges = net->activationRanges();  // recorded in the blocks, where int8 quantises with them
  c.range_method = o.ranges;
  c.cpu = CpuFeatures::current().identity();
  // Each precision is timed in the layout --layout gives it (measured: per precision, as the
  // commands that run it will choose), so that --precision auto compares what they will run.
  std::vector<std::pair<std::string, std::string>> layouts;  // precision, layout, in timing order
  const auto timedAt = [&](Precision p) {
    net->setPrecision(p);
    applyLayout(m, o.model, /*forward_batch=*/1);
    layouts.emplace_back(precisionName(p), m.info["inference_layout"].get<std::string>());
    return describeTimed(pipeline, held);
  };
  const auto [fp32, fp32_ms] = timedAt(Precision::Fp32);
  c.ms_per_frame["fp32"] = fp32_ms;
  const auto [int8, int8_ms] = timedAt(Precision::Int8);
  c.ms_per_frame["int8"] = int8_ms;
  if (cpuHasAvx512Bf16()) c.ms_per_frame["bf16"] = timedAt(Precision::Bf16).second;
  const torch::Tensor cosine = (fp32.to(torch::kFloat64) * int8.to(torch::kFloat64)).sum(1);  // unit rows
  c.accuracy_frames = static_cast<int>(held.size());
  c.min_cosine = cosine.min().item<double>();
  c.mean_cosine = cosine.mean().item<double>();
  writeFileAtomic(o.out, c.toJsonText());
  std::cout << "lcpr calibrate: " << c.ranges.size() << " activation ranges (" << c.range_method << ") from "
            << c.frames << " frames of " << o.role << "; int8 against fp32 on " << held.size()
            << " other frames: cosine min " << c.min_cosine << ", mean " << c.mean_cosine
            << (c.min_cosine >= Int8Calibration::kAutoMinCosine
                    ? ""
                    : " (below 0.995: --precision auto keeps away from int8)")
            << "; ms a frame here: fp32 " << fp32_ms << ", int8 " << int8_ms;
  if (c.ms_per_frame.count("bf16")) std::cout << ", bf16 " << c.ms_per_frame["bf16"];
  if (o.model.layout == "measured") {
    std::cout << " (layouts measured:";
    for (std::size_t i = 0; i < layouts.size(); ++i)
      std::cout << (i ? ", " : " ") << layouts[i].first << " = " << layouts[i].second;
    std::cout << ")";
  }
  std::cout << " -> " << o.out << "\n";
}

}  // namespace

void addCalibrateCommand(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  auto* cmd = app.add_subcommand(
      "calibrate", "Calibrate a checkpoint for int8 inference (--precision int8 --calibration FILE)");
  addModelOptions(cmd, o->model, false, true);
  cmd->add_option("--dataroot", o->dataroot, "nuScenes-format dataroot")->required();
  cmd->add_option("--splits", o->splits, "splits file whose --role frames calibrate")->required();
  cmd->add_option("--role", o->role, "database, train, val, test, dropped or all")->capture_default_str();
  cmd->add_option("--frames", o->frames,
                  "frames the activation ranges are recorded on (spread over the role; at most half of it)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--held-out", o->held_out, "other frames int8 is measured against fp32 on")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option(
         "--ranges", o->ranges,
         "how the activation ranges are chosen: min-max (the span the values took) or "
         "least-squares (the least expected squared quantisation error, a second pass over the frames)")
      ->check(CLI::IsMember({"min-max", "least-squares"}))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "calibration JSON to write")->required();
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->callback([o] { runCalibrate(*o); });
}

}  // namespace lcpr::cli
