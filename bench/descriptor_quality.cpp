// bench_descriptor_quality: what the inference shortcuts (bf16, the fast image path) do to the descriptor.
//
//   --precision-dataroot DIR   every keyframe of a nuScenes-format dataroot (e.g. `lcpr synth`)
//                              described in fp32 and in bf16 by the same network: per-frame cosine,
//                              and Recall@1 of each (queries: frames of every log but the first;
//                              database: the first log's frames; positive within 9 m).
//   --keyframe DIR             the real nuScenes keyframe (six 1600 x 900 JPEGs + LIDAR_TOP): the
//                              fast image path (1/2 DCT decode) against the exact one, pixel
//                              differences and the descriptor cosine, fp32 (and bf16).
// Weights: LcprNet's initialisation (torchvision's for the ResNet parts) from --seed; no trained
// weights exist in this repository, so the recall figures compare the precisions, nothing more.
#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "GuardedMain.hpp"
#include "LoadAverage.hpp"
#include "core/AllocatorTuning.hpp"
#include "core/RecallAtN.hpp"
#include "data/NuScenesDataset.hpp"
#include "model/InputBatch.hpp"
#include "model/LcprNet.hpp"
#include "pipeline/DescriptorPipeline.hpp"

namespace fs = std::filesystem;

namespace {

using lcpr::bench::loadText;

/// Row-wise cosine of two N x D matrices, float64.
torch::Tensor cosines(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor a64 = a.to(torch::kFloat64), b64 = b.to(torch::kFloat64);
  return (a64 * b64).sum(1) / (a64.norm(2, 1) * b64.norm(2, 1));
}

/// Recall@1 of `d` (N x D): queries = rows not in log `db_log`, database = rows in it.
lcpr::RecallAtN recallAt1(const torch::Tensor& d, const std::vector<const lcpr::SampleRecord*>& samples,
                          const std::vector<int>& log_of) {
  std::vector<int64_t> db, q;
  for (std::size_t i = 0; i < samples.size(); ++i)
    (log_of[i] == 0 ? db : q).push_back(static_cast<int64_t>(i));
  const torch::Tensor dbd = d.index({torch::tensor(db)}), qd = d.index({torch::tensor(q)});
  const torch::Tensor dist = torch::cdist(qd, dbd);  // queries x database, L2
  const torch::Tensor nearest = std::get<1>(dist.min(1));
  lcpr::TopK top(q.size(), 1);
  for (std::size_t i = 0; i < q.size(); ++i) {
    const int64_t j = nearest[static_cast<int64_t>(i)].item<int64_t>();
    top.ids[i] = j;
    top.distances[i] =
        dist[static_cast<int64_t>(i)][j].item<float>() * dist[static_cast<int64_t>(i)][j].item<float>();
  }
  std::vector<lcpr::PlaceXY> qxy, dbxy;
  for (int64_t i : q) qxy.push_back({samples[i]->x, samples[i]->y});
  for (int64_t i : db) dbxy.push_back({samples[i]->x, samples[i]->y});
  return lcpr::computeRecallAtN(lcpr::matchRetrievals(top, qxy, dbxy, 9.0), {1});
}

int precisionRun(const std::string& dataroot, int seed) {
  lcpr::NuScenesOptions nopt;
  nopt.dataroot = dataroot;
  const lcpr::NuScenesDataset ds = lcpr::NuScenesDataset::load(nopt);
  std::vector<const lcpr::SampleRecord*> samples;
  std::map<std::string, int> log_index;  // scene name prefix is not the log: use the scene token's log
  std::vector<int> log_of;
  std::map<std::string, std::string> scene_log;
  for (const auto& sc : ds.scenes) scene_log[sc.token] = sc.log_token;
  for (const auto& s : ds.samples) {
    samples.push_back(&s);
    const std::string log = scene_log[s.scene_token];
    const auto it = log_index.emplace(log, static_cast<int>(log_index.size())).first;
    log_of.push_back(it->second);
  }
  std::printf("precision: %zu keyframes in %zu logs of %s; load average %s\n", samples.size(),
              log_index.size(), dataroot.c_str(), loadText().c_str());
  torch::manual_seed(seed);
  lcpr::LcprNet net;
  lcpr::DescriptorPipelineSettings ps;
  ps.loader_threads = 1;
  lcpr::DescriptorPipeline pipeline(net, ps);
  std::map<lcpr::Precision, torch::Tensor> d;
  for (lcpr::Precision p : {lcpr::Precision::Fp32, lcpr::Precision::Bf16}) {
    net->setPrecision(p);
    const lcpr::DescriptorSet set = pipeline.describe(samples);
    if (!set.failures.empty()) {
      std::fprintf(stderr, "precision: %s\n", set.failures.front().message.c_str());
      return 1;
    }
    d[p] = set.descriptors;
  }
  const torch::Tensor c = cosines(d[lcpr::Precision::Bf16], d[lcpr::Precision::Fp32]);
  std::printf(
      "  bf16 vs fp32 descriptor cosine over %zu frames: min %.7f (1 - min %.3g), mean %.7f, max abs "
      "difference %.3g\n",
      samples.size(), c.min().item<double>(), 1 - c.min().item<double>(), c.mean().item<double>(),
      (d[lcpr::Precision::Bf16] - d[lcpr::Precision::Fp32]).abs().max().item<float>());
  for (lcpr::Precision p : {lcpr::Precision::Fp32, lcpr::Precision::Bf16}) {
    const lcpr::RecallAtN r = recallAt1(d[p], samples, log_of);
    std::printf(
        "  %s: Recall@1 %.2f %% (%zu of %zu evaluated queries; %zu without a positive within 9 m excluded)\n",
        lcpr::precisionName(p).c_str(), 100.0 * r.at(1), r.correct[0], r.num_evaluated,
        r.num_without_positive);
  }
  // Do the two precisions retrieve the same database frame?
  const torch::Tensor& a = d[lcpr::Precision::Fp32];
  const torch::Tensor& b = d[lcpr::Precision::Bf16];
  std::vector<int64_t> db, q;
  for (std::size_t i = 0; i < samples.size(); ++i)
    (log_of[i] == 0 ? db : q).push_back(static_cast<int64_t>(i));
  const auto top1 = [&](const torch::Tensor& x) {
    return std::get<1>(torch::cdist(x.index({torch::tensor(q)}), x.index({torch::tensor(db)})).min(1));
  };
  const double same = (top1(a) == top1(b)).to(torch::kFloat64).mean().item<double>();
  // For scale: how different the frames' descriptors are from each other.
  const torch::Tensor gram = torch::mm(a.to(torch::kFloat64), a.to(torch::kFloat64).t());
  const torch::Tensor off = gram.masked_select(~torch::eye(a.size(0), torch::kBool));
  std::printf("  for scale, fp32 cosine between different frames: min %.5f, median %.5f\n",
              off.min().item<double>(), off.median().item<double>());
  std::printf("  queries whose top-1 database frame is the same in bf16 and fp32: %.2f %%\n", 100.0 * same);
  return 0;
}

int keyframeRun(const fs::path& dir, int seed) {
  fs::path lidar;
  std::array<fs::path, lcpr::kNumCameras> cams;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find("__LIDAR_TOP__") != std::string::npos) lidar = e.path();
    for (std::size_t c = 0; c < lcpr::kNumCameras; ++c)
      if (name.find("__" + std::string(lcpr::kCameraChannels[c]) + "__") != std::string::npos)
        cams[c] = e.path();
  }
  lcpr::FramePreparerSettings exact_s, fast_s;
  fast_s.loader.cameras.jpeg_scale_denom = 2;
  const auto prepare = [&](const lcpr::FramePreparerSettings& s) {
    const lcpr::FramePreparer preparer(s);
    return preparer.prepare(preparer.loader().loadFiles(lidar, cams));
  };
  const lcpr::PreparedFrame exact = prepare(exact_s), fast = prepare(fast_s);
  std::printf("keyframe %s: fast image path (1/2 DCT decode + resize) vs exact; load average %s\n",
              dir.string().c_str(), loadText().c_str());
  std::size_t total = 0, differing = 0;
  int max_all = 0;
  double sum_all = 0;
  for (std::size_t c = 0; c < lcpr::kNumCameras; ++c) {
    const auto& a = exact.cameras[c].data;
    const auto& b = fast.cameras[c].data;
    int mx = 0;
    double sum = 0;
    std::size_t diff = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const int d = std::abs(int(a[i]) - int(b[i]));
      mx = std::max(mx, d);
      sum += d;
      diff += d != 0;
    }
    std::printf("  %-16.*s max |diff| %3d, mean |diff| %.3f, values differing %.1f %%\n",
                static_cast<int>(lcpr::kCameraChannels[c].size()), lcpr::kCameraChannels[c].data(), mx,
                sum / a.size(), 100.0 * diff / a.size());
    total += a.size();
    differing += diff;
    max_all = std::max(max_all, mx);
    sum_all += sum;
  }
  std::printf(
      "  all six           max |diff| %3d, mean |diff| %.3f, values differing %.1f %% (of %zu u8 values)\n",
      max_all, sum_all / total, 100.0 * differing / total, total);
  const lcpr::InputBatch in_exact = lcpr::InputBatch::fromFrame(exact.cameras, exact.range);
  const lcpr::InputBatch in_fast = lcpr::InputBatch::fromFrame(fast.cameras, fast.range);
  for (int s = seed; s < seed + 3; ++s) {
    torch::manual_seed(s);
    lcpr::LcprNet net;
    net->eval();
    torch::InferenceMode guard;
    net->optimiseForInference(lcpr::Precision::Fp32);
    const torch::Tensor de = net->forward(in_exact.images, in_exact.lidar);
    const torch::Tensor df = net->forward(in_fast.images, in_fast.lidar);
    // For scale: the same frame with every camera mirrored left-right (another view, same content).
    const torch::Tensor mirrored = net->forward(in_exact.images.flip({4}), in_exact.lidar);
    std::printf(
        "  weights seed %d (fp32): 1 - cosine, fast vs exact images %.3g; for scale, mirrored vs exact "
        "images "
        "%.3g\n",
        s, 1 - cosines(df, de).item<double>(), 1 - cosines(mirrored, de).item<double>());
    if (lcpr::cpuRunsBf16()) {
      net->setPrecision(lcpr::Precision::Bf16);
      const torch::Tensor de16 = net->forward(in_exact.images, in_exact.lidar);
      const torch::Tensor df16 = net->forward(in_fast.images, in_fast.lidar);
      std::printf("  weights seed %d: 1 - cosine to fp32 exact, bf16 exact %.3g, bf16 fast %.3g\n", s,
                  1 - cosines(de16, de).item<double>(), 1 - cosines(df16, de).item<double>());
    }
  }
  return 0;
}

int run(int argc, char** argv) {
  lcpr::tuneAllocatorForTensors();
  CLI::App app{"bench_descriptor_quality: bf16 vs fp32 and fast vs exact images, on the descriptor"};
  std::string dataroot, keyframe;
  int seed = 0, threads = 2;
  app.add_option("--precision-dataroot", dataroot,
                 "nuScenes-format dataroot for the bf16 vs fp32 comparison");
  app.add_option("--keyframe", keyframe, "folder with one keyframe's six JPEGs and LIDAR_TOP .pcd.bin");
  app.add_option("--seed", seed, "weights seed");
  app.add_option("--threads", threads, "intra-op threads")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress lines as they come, also into a file
  at::set_num_threads(threads);
  try {
    int rc = 0;
    if (!keyframe.empty()) rc |= keyframeRun(keyframe, seed);
    if (!dataroot.empty()) rc |= precisionRun(dataroot, seed);
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_descriptor_quality: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  return lcpr::bench::guardedMain("bench_descriptor_quality", argc, argv, run);
}
