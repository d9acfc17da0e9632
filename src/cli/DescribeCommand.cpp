// lcpr describe: the descriptor of one frame (a dataset sample or seven files) as JSON, or of
// every sample of a splits role as an N x 256 float32 .npy with its tokens and positions.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <map>

#include "cli/Commands.hpp"
#include "cli/ModelLoading.hpp"
#include "cli/SplitDescriptors.hpp"
#include "core/Error.hpp"
#include "data/FileBytes.hpp"
#include "data/NpyArray.hpp"
#include "data/NuScenesDataset.hpp"

namespace lcpr::cli {
namespace {

struct DescribeOptions {
  ModelOptions model;
  std::string dataroot, sample, lidar, splits, role = "database", out;
  std::vector<std::string> cameras;  ///< CHANNEL=FILE
  bool quiet = false;
};

std::array<std::filesystem::path, kNumCameras> cameraFiles(const std::vector<std::string>& specs) {
  std::array<std::filesystem::path, kNumCameras> files;
  for (const std::string& spec : specs) {
    const auto eq = spec.find('=');
    const int c = eq == std::string::npos ? -1 : cameraIndex(spec.substr(0, eq));
    if (c < 0)
      throw Error("--camera: expected CHANNEL=FILE with CHANNEL one of CAM_FRONT, ..., got '" + spec + "'");
    if (!files[static_cast<std::size_t>(c)].empty())
      throw Error("--camera: " + spec.substr(0, eq) + " given twice");
    files[static_cast<std::size_t>(c)] = spec.substr(eq + 1);
  }
  for (std::size_t c = 0; c < kNumCameras; ++c) {
    if (files[c].empty())
      throw Error("--camera: " + std::string(kCameraChannels[c]) + "=FILE is missing (all six are needed)");
  }
  return files;
}

Frame loadFrame(const DescribeOptions& o, const DescriptorPipeline& pipeline) {
  if (!o.sample.empty()) {
    if (o.dataroot.empty()) throw Error("--sample needs --dataroot");
    NuScenesOptions opts;
    opts.dataroot = o.dataroot;
    const NuScenesDataset dataset = NuScenesDataset::load(opts);
    const auto index = dataset.indexByToken();
    const auto it = index.find(o.sample);
    if (it == index.end()) throw Error::at(o.dataroot, "no sample with token " + o.sample);
    return pipeline.preparer().loader().load(dataset.samples[it->second]);
  }
  if (o.lidar.empty()) throw Error("give --dataroot and --sample, --lidar and six --camera, or --splits");
  return pipeline.preparer().loader().loadFiles(o.lidar, cameraFiles(o.cameras));
}

void describeOne(const DescribeOptions& o, const LoadedModel& m) {
  DescriptorPipeline pipeline(m.net, pipelineSettings(o.model));
  const PreparedFrame frame = pipeline.preparer().prepare(loadFrame(o, pipeline));
  const torch::Tensor d = pipeline.describeOne(frame).contiguous();
  std::vector<float> values(d.data_ptr<float>(), d.data_ptr<float>() + d.numel());
  nlohmann::json out = {{"descriptor", values},
                        {"dim", values.size()},
                        {"model", modelSettingsJson(m, o.model)},
                        {"dropped_non_finite_points", frame.dropped_non_finite}};
  if (!o.sample.empty()) out["token"] = o.sample;
  if (!o.lidar.empty()) out["lidar"] = o.lidar;
  writeFileAtomic(o.out, out.dump(1) + "\n");
  std::cout << "lcpr describe: " << values.size() << "-D descriptor -> " << o.out << "\n";
}

std::filesystem::path besideOut(const std::string& out, const std::string& suffix) {
  std::filesystem::path p(out);
  return p.parent_path() / (p.stem().string() + suffix);
}

void describeSplitToNpy(const DescribeOptions& o, const LoadedModel& m) {
  if (o.dataroot.empty()) throw Error("--splits needs --dataroot");
  const SplitDescriptors s = describeSplit(m, o.model, o.dataroot, o.splits, o.role, o.quiet);
  const std::uint64_t n = s.samples.size();
  writeNpy(o.out, s.descriptors, {n, static_cast<std::uint64_t>(s.dim)});
  nlohmann::json tokens = nlohmann::json::array();
  std::vector<double> xy;
  std::vector<std::int64_t> stamps;
  for (std::size_t i = 0; i < s.samples.size(); ++i) {
    tokens.push_back(s.samples[i].token);
    xy.push_back(s.xy[i].x);
    xy.push_back(s.xy[i].y);
    stamps.push_back(s.samples[i].timestamp);
  }
  writeFileAtomic(besideOut(o.out, ".tokens.json"), tokens.dump() + "\n");
  writeNpy(besideOut(o.out, ".positions.npy"), xy, {n, 2});
  writeNpy(besideOut(o.out, ".timestamps.npy"), stamps, {n});
  std::cout << "lcpr describe: " << n << " x " << s.dim << " descriptors of " << s.location << " " << o.role
            << " -> " << o.out << " (+ " << besideOut(o.out, ".tokens.json").filename().string()
            << ", .positions.npy, .timestamps.npy)";
  if (!s.failures.empty()) std::cout << "; " << s.failures.size() << " unreadable frames skipped";
  std::cout << "\n";
}

/// The combinations of inputs, checked before the checkpoint is read.
void checkInputs(const DescribeOptions& o) {
  if (!o.splits.empty()) {
    if (!o.sample.empty() || !o.lidar.empty())
      throw Error("--splits describes a whole role: drop --sample / --lidar");
    if (o.dataroot.empty()) throw Error("--splits needs --dataroot");
  } else if (!o.sample.empty()) {
    if (o.dataroot.empty()) throw Error("--sample needs --dataroot");
    if (!o.lidar.empty() || !o.cameras.empty())
      throw Error("give --sample or --lidar and --camera, not both");
  } else if (!o.lidar.empty()) {
    cameraFiles(o.cameras);
  } else {
    throw Error("give --dataroot and --sample, --lidar and six --camera, or --dataroot and --splits");
  }
}

void runDescribe(const DescribeOptions& o) {
  applyModelOptions(o.model);
  if (o.model.checkpoints.size() != 1) throw Error("--checkpoint: give exactly one");
  checkInputs(o);
  const LoadedModel m = loadModelOf(o.model);
  if (!o.splits.empty()) {
    describeSplitToNpy(o, m);
  } else {
    describeOne(o, m);
  }
}

}  // namespace

void addDescribeCommand(CLI::App& app) {
  auto o = std::make_shared<DescribeOptions>();
  auto* cmd =
      app.add_subcommand("describe", "Compute LCPR descriptors: one frame to JSON, or a splits role to .npy");
  addModelOptions(cmd, o->model, false, true);
  cmd->add_option("--dataroot", o->dataroot, "nuScenes-format dataroot");
  cmd->add_option("--sample", o->sample, "sample token of one frame (with --dataroot)");
  cmd->add_option("--lidar", o->lidar, "LIDAR_TOP .pcd.bin of one frame (with six --camera)");
  cmd->add_option("--camera", o->cameras, "CHANNEL=FILE, one for each of the six cameras")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--splits", o->splits, "describe every sample of --role of this splits file (writes .npy)");
  cmd->add_option("--role", o->role, "database, train, val, test, dropped or all")->capture_default_str();
  cmd->add_option("--out", o->out, "OUT.json (one frame) or OUT.npy (--splits)")->required();
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->callback([o] { runDescribe(*o); });
}

}  // namespace lcpr::cli
