// The training step's speed-ups change rounding, not results: the one-pass Adam against
// LibTorch's, channels-last weights against the default layout, bf16 autocast against float32
// (where the CPU runs bf16; elsewhere its refusal), and the per-CPU choice.
#include <ATen/autocast_mode.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "core/Error.hpp"
#include "model/LcprNet.hpp"
#include "model/Precision.hpp"
#include "train/Bf16Autocast.hpp"
#include "train/FusedAdam.hpp"
#include "train/TrainSettings.hpp"
#include "train/TrainingNetwork.hpp"
#include "train/TrainingSpeedups.hpp"
#include "train/TripletLoss.hpp"

namespace lcpr {
namespace {

/// Parameters of every kind the network has (a 4-D weight channels-last and in the default
/// layout, a matrix, a vector, a scalar-like one) plus one float64 (LibTorch's arithmetic path).
std::vector<torch::Tensor> adamTestParams() {
  torch::manual_seed(5);
  std::vector<torch::Tensor> ps = {torch::randn({64, 32, 3, 3}).contiguous(at::MemoryFormat::ChannelsLast),
                                   torch::randn({64, 32, 3, 3}),
                                   torch::randn({300, 257}),
                                   torch::randn({100003}),
                                   torch::randn({1}),
                                   torch::randn({17, 5}, torch::kFloat64)};
  for (auto& p : ps) p.requires_grad_(true);
  return ps;
}

std::vector<torch::Tensor> cloneParams(const std::vector<torch::Tensor>& ps) {
  std::vector<torch::Tensor> out;
  for (const auto& p : ps) out.push_back(p.detach().clone(at::MemoryFormat::Preserve).requires_grad_(true));
  return out;
}

TEST(TrainingSpeedups, FusedAdamFollowsLibTorchAdamToFloatRounding) {
  const std::vector<torch::Tensor> fused_ps = adamTestParams();
  const std::vector<torch::Tensor> torch_ps = cloneParams(fused_ps);
  const auto options = torch::optim::AdamOptions(1e-3).betas({0.9, 0.999}).eps(1e-8);
  FusedAdam fused(fused_ps, options);
  torch::optim::Adam reference(torch_ps, options);
  torch::manual_seed(6);
  for (int step = 0; step < 6; ++step) {
    for (std::size_t i = 0; i < fused_ps.size(); ++i) {
      // Gradients of very different sizes, as a network has (a zero gradient included).
      const double scale = step == 2 && i == 3 ? 0.0 : (i % 2 ? 1e-4 : 3.0);
      const torch::Tensor g = torch::randn_like(fused_ps[i]) * scale;
      fused_ps[i].mutable_grad() = g.clone(at::MemoryFormat::Preserve);
      torch_ps[i].mutable_grad() = g.clone(at::MemoryFormat::Preserve);
    }
    fused.step();
    reference.step();
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < fused_ps.size(); ++i) {
    const torch::Tensor moved = (torch_ps[i] - adamTestParams()[i]).abs().max();
    const double diff = (fused_ps[i] - torch_ps[i]).abs().max().item<double>();
    worst = std::max(worst, diff / moved.item<double>());
    // 6 steps of lr 1e-3 move a weight by up to 6e-3; rounding differences are ~1e-7 of a weight.
    EXPECT_LT(diff, 2e-6) << "parameter " << i;
    const auto& fs = static_cast<const torch::optim::AdamParamState&>(
        *fused.state().at(c10::guts::to_string(fused_ps[i].unsafeGetTensorImpl())));
    const auto& ts = static_cast<const torch::optim::AdamParamState&>(
        *reference.state().at(c10::guts::to_string(torch_ps[i].unsafeGetTensorImpl())));
    EXPECT_EQ(fs.step(), ts.step());
    // The moments to a few float32 ulps of their largest element.
    for (const auto& [f, t] :
         {std::pair{fs.exp_avg(), ts.exp_avg()}, std::pair{fs.exp_avg_sq(), ts.exp_avg_sq()}})
      EXPECT_LE((f - t).abs().max().item<double>(), 1e-6 * t.abs().max().item<double>()) << "parameter " << i;
    EXPECT_EQ(fs.exp_avg().strides(), fused_ps[i].strides()) << "the moments take the parameter's layout";
  }
  std::printf(
      "[fused adam] largest difference to LibTorch's Adam after 6 steps: %.3g of the distance moved\n",
      worst);
}

TEST(TrainingSpeedups, FusedAdamTakesLibTorchsStepForOptionsItDoesNotStream) {
  const std::vector<torch::Tensor> a = adamTestParams();
  const std::vector<torch::Tensor> b = cloneParams(a);
  const auto options = torch::optim::AdamOptions(1e-3).weight_decay(0.01);
  FusedAdam fused(a, options);
  torch::optim::Adam reference(b, options);
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i].mutable_grad() = torch::ones_like(a[i]);
    b[i].mutable_grad() = torch::ones_like(b[i]);
  }
  fused.step();
  reference.step();
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i])) << "parameter " << i;
}

TEST(TrainingSpeedups, ChoiceFollowsTheCpu) {
  const TrainingSpeedups zen5 = TrainingSpeedups::forCpu(true, true, TrainPrecision::Auto);
  EXPECT_TRUE(zen5.channels_last && zen5.bf16_autocast && zen5.fused_adam) << zen5.name();
  EXPECT_EQ(zen5.name(), "channels-last + bf16 autocast + fused Adam");
  const TrainingSpeedups zen5_fp32 = TrainingSpeedups::forCpu(true, true, TrainPrecision::Fp32);
  EXPECT_FALSE(zen5_fp32.bf16_autocast);
  EXPECT_EQ(zen5_fp32.name(), "channels-last + oneDNN attention + fused Adam");
  EXPECT_FALSE(zen5.conv_attention) << "under autocast the attention runs LibTorch's bf16 products";
  TrainingSpeedups both = TrainingSpeedups::none();
  both.conv_attention = both.bf16_autocast = true;
  EXPECT_EQ(both.name(), "bf16 autocast") << "the name says what runs";
  EXPECT_FALSE(both.convAttentionRuns()) << "and so does the network's switch";
  EXPECT_TRUE(zen5_fp32.convAttentionRuns());
  const TrainingSpeedups zen3 = TrainingSpeedups::forCpu(false, false, TrainPrecision::Auto);
  EXPECT_EQ(zen3.name(), "fused Adam");
  EXPECT_NE(zen3.reason.find("no AVX-512"), std::string::npos) << zen3.reason;
  try {
    TrainingSpeedups::forCpu(false, false, TrainPrecision::Bf16);
    ADD_FAILURE() << "bf16 without AVX-512 was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lacks AVX-512"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parseTrainPrecision("auto"), TrainPrecision::Auto);
  EXPECT_THROW(parseTrainPrecision("int8"), Error);
  TrainSettings s;
  s.channels_last = false;
  s.fused_adam = false;
  s.conv_attention = false;
  EXPECT_EQ(s.speedups().name(), "none") << "what the settings ask for wins over the CPU's choice";
}

/// 8 frames at 32x64 / 8x96: one training batch.
std::pair<torch::Tensor, torch::Tensor> speedupBatch() {
  torch::manual_seed(12);
  return {torch::randn({8, 6, 3, 32, 64}), torch::rand({8, 1, 8, 96}) * 40};
}

// At random initialisation, train mode's BatchNorm over 8 nearly alike frames amplifies float
// rounding: PyTorch's own gradients in its two layouts differ by 1-2 % of their largest element
// there. The layouts are compared in eval mode, where the gradient is well conditioned; train mode
// is checked on its loss.
/// The step's loss in train mode (within 1e-4) and its gradients in eval mode (each within 5e-3
/// of the network's largest gradient element, the whole vector within 1e-3 in L2) of `other`
/// against `plain` (same weights) on speedupBatch(); prints the differences under `label`.
/// Returns the largest gradient difference (relative to the largest element).
double expectTheSameStep(LcprNet& plain, LcprNet& other, const char* label) {
  const auto [images, lidar] = speedupBatch();
  plain->train();
  other->train();
  EXPECT_NEAR(tripletLoss(plain->forward(images, lidar), 1.0).item<double>(),
              tripletLoss(other->forward(images, lidar), 1.0).item<double>(), 1e-4);
  plain->eval();
  other->eval();
  tripletLoss(plain->forward(images, lidar), 1.0).backward();
  tripletLoss(other->forward(images, lidar), 1.0).backward();
  const auto a = plain->named_parameters(), b = other->named_parameters();
  // Per parameter against the largest gradient element of the network (some gradients are zero
  // in exact arithmetic, e.g. the attention's key bias, which the softmax cancels: rounding noise
  // there), and the whole gradient vector in L2.
  double largest = 0.0, diff2 = 0.0, norm2 = 0.0, worst = 0.0;
  for (const auto& p : a)
    if (p.value().grad().defined()) largest = std::max(largest, p.value().grad().abs().max().item<double>());
  int compared = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(torch::equal(a[i].value(), b[i].value())) << a[i].key() << ": the values are unchanged";
    const torch::Tensor ga = a[i].value().grad(), gb = b[i].value().grad();
    EXPECT_EQ(ga.defined(), gb.defined()) << a[i].key();
    if (!ga.defined() || !gb.defined()) continue;  // netvlad_*.bn2: unused, as in the reference
    ++compared;
    const double d = (ga - gb).abs().max().item<double>() / largest;
    EXPECT_LT(d, 5e-3) << a[i].key();
    worst = std::max(worst, d);
    diff2 += (ga - gb).pow(2).sum().item<double>();
    norm2 += ga.pow(2).sum().item<double>();
  }
  EXPECT_GT(compared, 300);
  const double relative = std::sqrt(diff2 / norm2);
  std::printf(
      "[%s training] %d gradients (eval mode): largest difference %.3g of the largest element, whole "
      "gradient %.3g (L2, relative)\n",
      label, compared, worst, relative);
  EXPECT_LT(relative, 1e-3);
  return worst;
}

TEST(TrainingSpeedups, ChannelsLastWeightsGiveTheSameStepAndStateDict) {
  torch::manual_seed(3);
  LcprNet plain;
  torch::manual_seed(3);
  LcprNet nhwc;
  TrainingSpeedups cl = TrainingSpeedups::none();
  cl.channels_last = true;
  prepareForTraining(*nhwc, cl);
  int four_d = 0;
  for (const auto& p : nhwc->parameters())
    if (p.dim() == 4) {
      ++four_d;
      EXPECT_TRUE(p.is_contiguous(at::MemoryFormat::ChannelsLast));
    }
  EXPECT_GT(four_d, 40);
  expectTheSameStep(plain, nhwc, "channels-last");
}

// The attention's products as oneDNN convolutions, in both layouts of the maps.
TEST(TrainingSpeedups, ConvolutionAttentionGivesTheSameStep) {
  for (const bool channels_last : {false, true}) {
    TrainingSpeedups layout = TrainingSpeedups::none();
    layout.channels_last = channels_last;
    TrainingSpeedups conv = layout;
    conv.conv_attention = true;
    torch::manual_seed(3);
    LcprNet plain;
    torch::manual_seed(3);
    LcprNet other;
    prepareForTraining(*plain, layout);
    prepareForTraining(*other, conv);
    const double worst = expectTheSameStep(
        plain, other, channels_last ? "oneDNN attention, channels-last" : "oneDNN attention");
    EXPECT_GT(worst, 0.0) << "the same bits: the attention did not run as convolutions";
  }
}

TEST(TrainingSpeedups, Bf16AutocastStepStaysCloseToFloat32OrIsRefused) {
  TrainSettings s;
  s.precision = TrainPrecision::Bf16;
  if (!cpuRunsBf16()) {
    std::printf("[bf16 training] this CPU has no AVX-512: checking the refusal instead\n");
    try {
      s.speedups();
      ADD_FAILURE() << "bf16 training accepted on a CPU without AVX-512";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("lacks AVX-512"), std::string::npos) << e.what();
    }
    return;
  }
  EXPECT_TRUE(s.speedups().bf16_autocast);
  const auto [images, lidar] = speedupBatch();
  torch::manual_seed(3);
  LcprNet net;
  net->eval();  // well conditioned (see above)
  const torch::Tensor d32 = net->forward(images, lidar);
  torch::Tensor d16;
  {
    const Bf16Autocast autocast(true);
    EXPECT_TRUE(at::autocast::is_cpu_enabled());
    d16 = net->forward(images, lidar).to(torch::kFloat32);
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled()) << "autocast ends with its scope";
  const double cosine = torch::cosine_similarity(d32, d16, 1).min().item<double>();
  std::printf("[bf16 training] (%s) descriptor cosine to float32: min %.5f\n",
              cpuHasAvx512Bf16() ? "AVX512_BF16" : "bf16 emulated", cosine);
  EXPECT_GT(cosine, 0.999);
  net->train();
  torch::Tensor d;
  {
    const Bf16Autocast autocast(true);
    d = net->forward(images, lidar).to(torch::kFloat32);
  }
  const torch::Tensor loss = tripletLoss(d, 1.0);
  EXPECT_TRUE(std::isfinite(loss.item<double>()));
  loss.backward();
  int with_grad = 0;
  for (const auto& p : net->named_parameters()) {
    if (!p.value().grad().defined()) continue;  // netvlad_*.bn2, unused
    ++with_grad;
    EXPECT_EQ(p.value().grad().scalar_type(), torch::kFloat32) << p.key() << ": gradients stay float32";
    EXPECT_TRUE(torch::isfinite(p.value().grad()).all().item<bool>()) << p.key();
  }
  EXPECT_GT(with_grad, 300);
}

}  // namespace
}  // namespace lcpr
