#include "model/LcprNet.hpp"

#include <string>

#include "core/CameraOrder.hpp"
#include "core/CpuFeatures.hpp"
#include "core/Error.hpp"
#include "model/BasicBlock.hpp"
#include "model/Panorama.hpp"

namespace lcpr {

namespace {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

constexpr int64_t kCameras = static_cast<int64_t>(kNumCameras);
constexpr int64_t kHeads = 4;
constexpr int64_t kClusters = 32;

std::string shapeText(const torch::Tensor& t) {
  std::string s;
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? "x" : "") + std::to_string(t.size(i));
  return s.empty() ? "a scalar" : s;
}

void checkTensor(const torch::Tensor& t, const char* name, int64_t rank, const char* layout) {
  if (!t.defined())
    throw Error::at(std::string("network input ") + name, "missing (expected " + std::string(layout) + ")");
  if (t.dim() != rank || t.numel() == 0)
    throw Error::at(std::string("network input ") + name, "shape " + shapeText(t) + ", expected " + layout);
  if (t.scalar_type() != torch::kFloat32)
    throw Error::at(std::string("network input ") + name,
                    std::string("dtype ") + c10::toString(t.scalar_type()) + ", expected float32");
}

}  // namespace

LcprNetImpl::LcprNetImpl(const ModelConfig& config) : config_(config) {
  const bool image = config.variant != Variant::LcprL;
  const bool lidar = config.variant != Variant::LcprI;
  const bool full = config.variant == Variant::Lcpr;
  const bool circ = config.circular_padding;
  // Registration order = the reference's state-dict order.
  if (image) {
    conv1_i =
        register_module("conv1_i", nn::Conv2d(nn::Conv2dOptions(3, 64, 7).stride(2).padding(3).bias(false)));
    bn1_i = register_module("bn1_i", nn::BatchNorm2d(64));
  }
  if (lidar) conv_l = register_module("conv_l", nn::Conv2d(nn::Conv2dOptions(1, 64, 1).bias(true)));
  // The image branch pads each camera on its own (zeros at the camera borders even with circular
  // padding: a rotation by whole camera slots only permutes the cameras).
  if (image) layer1_i = register_module("layer1_i", makeResNetLayer(64, 64, 1, false));
  if (image) layer2_i = register_module("layer2_i", makeResNetLayer(64, 128, 2, false));
  if (lidar) layer2_l = register_module("layer2_l", makeResNetLayer(64, 128, 2, circ));
  if (image) layer3_i = register_module("layer3_i", makeResNetLayer(128, 256, 2, false));
  if (lidar) layer3_l = register_module("layer3_l", makeResNetLayer(128, 256, 2, circ));
  if (image) layer4_i = register_module("layer4_i", makeResNetLayer(256, 512, 2, false));
  if (lidar) layer4_l = register_module("layer4_l", makeResNetLayer(256, 512, 2, circ));
  if (full) {
    fusion1 = register_module("fusion1", FusionBlock(64, kCameras, kHeads, circ));
    fusion2 = register_module("fusion2", FusionBlock(128, kCameras, kHeads, circ));
    fusion3 = register_module("fusion3", FusionBlock(256, kCameras, kHeads, circ));
    fusion4 = register_module("fusion4", FusionBlock(512, kCameras, kHeads, circ));
  }
  if (image) v_conv_i = register_module("v_conv_i", VertConv(512, 256, 256, circ));
  if (lidar) v_conv_l = register_module("v_conv_l", VertConv(512, 256, 256, circ));
  // Full model: two 128-D sub-descriptors; ablations: one NetVLAD widened to 256 (paper IV-C).
  const int64_t vlad_out = full ? int64_t{kDescriptorDim} / 2 : int64_t{kDescriptorDim};
  if (image) netvlad_i = register_module("netvlad_i", NetVLADLoupe(256, kClusters, vlad_out));
  if (lidar) netvlad_l = register_module("netvlad_l", NetVLADLoupe(256, kClusters, vlad_out));
  eca = register_module("eca", EcaLayer(3));
  initialiseLikeReference();
}

void LcprNetImpl::initialiseLikeReference() {
  // torchvision's resnet18() initialisation for the ResNet parts: Kaiming normal (fan_out, ReLU)
  // for their convolutions; BatchNorm weight 1, bias 0 is LibTorch's default already. Everything
  // else keeps PyTorch's default initialisation (also LibTorch's) or the reference's own.
  torch::NoGradGuard no_grad;
  for (const auto& item : named_modules(/*name_prefix=*/"", /*include_self=*/false)) {
    const std::string& name = item.key();
    const bool resnet = name == "conv1_i" || name.rfind("layer", 0) == 0;
    if (!resnet) continue;
    if (auto* conv = item.value()->as<nn::Conv2d>())
      nn::init::kaiming_normal_(conv->weight, 0.0, torch::kFanOut, torch::kReLU);
  }
}

int64_t LcprNetImpl::checkInputs(const torch::Tensor& images, const torch::Tensor& lidar) const {
  const Variant variant = config_.variant;
  InputResolution res;
  int64_t batch = 0;
  if (variant != Variant::LcprL) {
    checkTensor(images, "images", 5, "B x 6 x 3 x H x W");
    if (images.size(1) != kCameras || images.size(2) != 3)
      throw Error::at("network input images", "shape " + shapeText(images) + ", expected B x 6 x 3 x H x W");
    batch = images.size(0);
    res.image_height = images.size(3);
    res.image_width = images.size(4);
  }
  if (variant != Variant::LcprI) {
    checkTensor(lidar, "lidar", 4, "B x 1 x h x w");
    if (lidar.size(1) != 1)
      throw Error::at("network input lidar", "shape " + shapeText(lidar) + ", expected B x 1 x h x w");
    if (batch != 0 && lidar.size(0) != batch)
      throw Error::at("network inputs", "batch sizes differ: images " + std::to_string(batch) + ", lidar " +
                                            std::to_string(lidar.size(0)));
    batch = lidar.size(0);
    res.range_height = lidar.size(2);
    res.range_width = lidar.size(3);
  }
  res.validate(variant);
  if (is_training() && batch < 2)
    throw Error::at("network inputs",
                    "train mode needs a batch of at least 2 (BatchNorm over the descriptors)");
  return batch;
}

void LcprNetImpl::foldBatchNorm(bool on) {
  // The heads (v_conv_i/l, NetVLADs) stay float32 at every precision.
  const torch::ScalarType backbone = precision_ == Precision::Bf16 ? torch::kBFloat16 : torch::kFloat32;
  const at::MemoryFormat weights =
      channels_last_ ? at::MemoryFormat::ChannelsLast : at::MemoryFormat::Contiguous;
  const bool int8 = on && precision_ == Precision::Int8;
  for (const auto& item : named_modules(/*name_prefix=*/"", /*include_self=*/false)) {
    const auto& m = item.value();
    if (auto* block = m->as<BasicBlock>()) {
      block->foldBatchNorm(on, backbone, weights);
      block->quantize(int8 && runsStageInInt8(item.key()), item.key());
    }
    if (auto* fusion = m->as<FusionBlock>()) fusion->foldBatchNorm(on, backbone);
    if (auto* vlad = m->as<NetVLADLoupe>()) vlad->foldBatchNorm(on);
  }
  if (v_conv_i) v_conv_i->foldBatchNorm(on);
  if (v_conv_l) v_conv_l->foldBatchNorm(on);
  folded_stem_ = on && conv1_i ? FoldedConv::fold(conv1_i, bn1_i).to(backbone, weights) : FoldedConv{};
  folded_ = on;
}

void LcprNetImpl::requireFoldedFp32ForCalibration() const {
  if (!folded_ || precision_ != Precision::Fp32)
    throw Error::at("int8 calibration", "needs the folded float32 network (optimiseForInference at fp32)");
}

void LcprNetImpl::setCalibrating(bool on) {
  if (on) requireFoldedFp32ForCalibration();
  for (const auto& m : modules(/*include_self=*/false))
    if (auto* block = m->as<BasicBlock>()) block->setCalibrating(on);
}

void LcprNetImpl::setRefiningRanges(bool on) {
  if (on) requireFoldedFp32ForCalibration();
  const auto blocks = named_modules(/*name_prefix=*/"", /*include_self=*/false);
  for (const auto& item : blocks)
    if (const auto* block = item.value()->as<BasicBlock>(); on && block && block->ranges().empty())
      throw Error::at("int8 calibration of " + item.key(),
                      "no recorded ranges to refine (setCalibrating first)");
  for (const auto& item : blocks)
    if (auto* block = item.value()->as<BasicBlock>()) block->setRefiningRanges(on);
}

ActivationRanges LcprNetImpl::activationRanges() const {
  ActivationRanges all;
  for (const auto& item : named_modules(/*name_prefix=*/"", /*include_self=*/false))
    if (const auto* block = item.value()->as<BasicBlock>())
      for (const auto& [point, range] : block->ranges()) all[item.key() + "." + point] = range;
  return all;
}

void LcprNetImpl::setActivationRanges(const ActivationRanges& ranges) {
  std::map<std::string, ActivationRanges> by_block;
  for (const auto& item : named_modules(/*name_prefix=*/"", /*include_self=*/false))
    if (item.value()->as<BasicBlock>()) by_block[item.key()];
  for (const auto& [name, range] : ranges) {
    const auto dot = name.rfind('.');
    const auto block = dot == std::string::npos ? by_block.end() : by_block.find(name.substr(0, dot));
    if (block == by_block.end())
      throw Error::at("activation range " + name,
                      "names no residual block of this " + variantName(config_.variant) + " network");
    block->second[name.substr(dot + 1)] = range;
  }
  for (const auto& item : named_modules(/*name_prefix=*/"", /*include_self=*/false))
    if (auto* block = item.value()->as<BasicBlock>()) block->setRanges(by_block[item.key()]);
  if (folded_ && precision_ == Precision::Int8) foldBatchNorm(true);  // requantised with them
}

void LcprNetImpl::setChannelsLast(bool on) {
  const bool changed = on != channels_last_;
  channels_last_ = on;
  if (changed && folded_) foldBatchNorm(true);  // the folded weights in the new layout
}

void LcprNetImpl::setFastAttention(bool on) {
  for (const auto& m : modules(/*include_self=*/false))
    if (auto* fusion = m->as<FusionBlock>()) fusion->setFastAttention(on);
  fast_attention_ = on;
}

void LcprNetImpl::setConvAttentionInTraining(bool on) {
  for (const auto& m : modules(/*include_self=*/false))
    if (auto* fusion = m->as<FusionBlock>()) fusion->setConvAttentionInTraining(on);
}

namespace {

/// The precision `precision` resolves to on this CPU; throws lcpr::Error where it cannot run.
Precision runnablePrecision(Precision precision) {
  const Precision resolved = resolvePrecision(precision);
  if (resolved == Precision::Bf16 && !cpuRunsBf16())
    throw Error::at("precision bf16", "this CPU lacks AVX-512 (BW, VL, DQ), which bfloat16 inference needs" +
                                          CpuFeatures::current().capNote());
  return resolved;
}

}  // namespace

void LcprNetImpl::setPrecision(Precision precision) {
  const Precision before = precision_;
  precision_ = runnablePrecision(precision);
  if (!folded_) return;
  try {
    foldBatchNorm(true);
  } catch (...) {  // e.g. int8 without a calibration: the network stays as it was
    precision_ = before;
    foldBatchNorm(true);
    throw;
  }
}

void LcprNetImpl::optimiseForInference() {
  optimiseForInference(inferenceLayout());
}

InferenceLayout LcprNetImpl::inferenceLayout() const {
  return chosen_layout_ ? *chosen_layout_ : InferenceLayout::forThisCpu();
}

void LcprNetImpl::optimiseForInference(const InferenceLayout& layout) {
  if (folded_ && layout.channels_last != channels_last_) foldBatchNorm(false);
  setChannelsLast(layout.channels_last);  // first: the folded weights are laid out for it
  foldBatchNorm(layout.fold_batchnorm);
  setFastAttention(layout.fast_attention);
}

void LcprNetImpl::optimiseForInference(Precision precision) {
  const Precision resolved = runnablePrecision(precision);  // a refusal leaves the network as it was
  const Precision before = precision_;
  if (folded_) foldBatchNorm(false);  // fold once, below
  precision_ = resolved;
  try {
    optimiseForInference();  // bf16 runs only with AVX-512
  } catch (...) {            // e.g. int8 without a calibration
    precision_ = before;
    optimiseForInference();
    throw;
  }
}

torch::ScalarType LcprNetImpl::computeType() const {
  const bool reduced =
      precision_ == Precision::Bf16 && folded_ && !is_training() && !torch::GradMode::is_enabled();
  return reduced ? torch::kBFloat16 : torch::kFloat32;
}

void LcprNetImpl::train(bool on) {
  if (on && folded_) foldBatchNorm(false);
  torch::nn::Module::train(on);
}

bool LcprNetImpl::runsStageInInt8(const std::string& block) {
  // The LiDAR branch's first stage stays float32: its input is the range image in metres through
  // one 1x1 convolution (conv_l), and 256 steps over its span of about +-80 m lose the fine range
  // differences that tell places apart. It is the stage whose int8 costs the most agreement with
  // float32, for about 7.5 % of the arithmetic (docs/INT8.md has the measurements).
  return block.rfind("layer2_l.", 0) != 0;
}

bool LcprNetImpl::runsInt8() const {
  return precision_ == Precision::Int8 && folded_ && !is_training() && !torch::GradMode::is_enabled();
}

torch::Tensor LcprNetImpl::stage(torch::nn::Sequential& layer, const torch::Tensor& x) {
  const auto* first = layer->children().front()->as<BasicBlock>();
  if (!runsInt8() || !first->quantized()) return layer->forward(x);
  torch::Tensor q;
  for (const auto& module : layer->children()) {
    const auto* block = module->as<BasicBlock>();
    q = q.defined() ? block->forwardInt8(q) : block->forwardInt8(block->inputParams().quantize(x));
  }
  // oneDNN's int8 output is channels-last; the float32 parts after it get this CPU's layout.
  return QuantParams::dequantize(q).contiguous(channels_last_ ? at::MemoryFormat::ChannelsLast
                                                              : at::MemoryFormat::Contiguous);
}

torch::Tensor LcprNetImpl::toMapLayout(const torch::Tensor& x) const {
  return channels_last_ ? x.contiguous(at::MemoryFormat::ChannelsLast) : x;
}

torch::Tensor LcprNetImpl::imageStem(const torch::Tensor& images) {
  // Cameras folded into the batch: B x 6 x 3 x H x W -> 6B x 3 x H x W.
  const torch::Tensor cams = images.reshape({-1, images.size(2), images.size(3), images.size(4)});
  // One pass: the compute type and the map layout together.
  const torch::Tensor x =
      cams.to(computeType(), /*non_blocking=*/false, /*copy=*/false,
              channels_last_ ? at::MemoryFormat::ChannelsLast : at::MemoryFormat::Contiguous);
  const bool folded = folded_stem_.defined() && !is_training() && !torch::GradMode::is_enabled();
  torch::Tensor y = (folded ? folded_stem_.forward(x) : bn1_i->forward(conv1_i->forward(x))).relu_();
  y = F::max_pool2d(y, F::MaxPool2dFuncOptions(3).stride(2).padding(1));
  return stage(layer1_i, y);
}

torch::Tensor LcprNetImpl::imageHead(const torch::Tensor& features) {
  const torch::Tensor x = features.to(torch::kFloat32);  // the heads run in float32 (no-op if it is)
  const torch::Tensor seq = v_conv_i->mix(panoramaFromCameras(v_conv_i->compress(x), kCameras));
  return netvlad_i->forward(seq);
}

torch::Tensor LcprNetImpl::lidarStem(const torch::Tensor& lidar) {
  if (channels_last_ && !torch::GradMode::is_enabled()) {
    // conv_l has one input channel: y[n, c, h, w] = w[c] x[n, h, w] + b[c], written straight into
    // channels-last memory (N x H x W x C) in one pass.
    // In float32, rounded once to the compute type.
    const torch::Tensor w = conv_l->weight.view({-1}), b = conv_l->bias;
    return torch::addcmul(b, lidar.permute({0, 2, 3, 1}), w).permute({0, 3, 1, 2}).to(computeType());
  }
  return toMapLayout(conv_l->forward(lidar)).to(computeType());
}

torch::Tensor LcprNetImpl::forwardFull(const torch::Tensor& images, const torch::Tensor& lidar) {
  torch::Tensor x_i = imageStem(images);
  torch::Tensor x_l = lidarStem(lidar);
  std::tie(x_i, x_l) = fusion1->forward(x_i, x_l);
  std::tie(x_i, x_l) = fusion2->forward(stage(layer2_i, x_i), stage(layer2_l, x_l));
  std::tie(x_i, x_l) = fusion3->forward(stage(layer3_i, x_i), stage(layer3_l, x_l));
  std::tie(x_i, x_l) = fusion4->forward(stage(layer4_i, x_i), stage(layer4_l, x_l));
  const torch::Tensor d_i = imageHead(x_i);                                                  // B x 128
  const torch::Tensor d_l = netvlad_l->forward(v_conv_l->forward(x_l.to(torch::kFloat32)));  // B x 128
  return torch::cat({d_i, d_l}, 1);
}

torch::Tensor LcprNetImpl::forwardImageOnly(const torch::Tensor& images) {
  torch::Tensor x = imageStem(images);
  x = stage(layer4_i, stage(layer3_i, stage(layer2_i, x)));
  return imageHead(x);
}

torch::Tensor LcprNetImpl::forwardLidarOnly(const torch::Tensor& lidar) {
  torch::Tensor x = lidarStem(lidar);
  x = stage(layer4_l, stage(layer3_l, stage(layer2_l, x)));
  return netvlad_l->forward(v_conv_l->forward(x.to(torch::kFloat32)));
}

torch::Tensor LcprNetImpl::forward(const torch::Tensor& images, const torch::Tensor& lidar) {
  checkInputs(images, lidar);
  torch::Tensor d;
  switch (config_.variant) {
    case Variant::Lcpr:
      d = forwardFull(images, lidar);
      break;
    case Variant::LcprI:
      d = forwardImageOnly(images);
      break;
    case Variant::LcprL:
      d = forwardLidarOnly(lidar);
      break;
  }
  d = eca->forward(d);
  return F::normalize(d, F::NormalizeFuncOptions().p(2).dim(-1));
}

}  // namespace lcpr
