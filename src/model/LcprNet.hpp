#pragma once
#include <torch/torch.h>

#include <optional>

#include "model/ActivationRange.hpp"
#include "model/EcaLayer.hpp"
#include "model/FusionBlock.hpp"
#include "model/InferenceLayout.hpp"
#include "model/InputResolution.hpp"
#include "model/ModelConfig.hpp"
#include "model/NetVLADLoupe.hpp"
#include "model/Precision.hpp"
#include "model/VertConv.hpp"

namespace lcpr {

/// The LCPR network (docs/PROTOCOL.md "Network"): six cameras and a LiDAR range image -> one 256-D,
/// L2-normalised descriptor. Module names equal the reference's state-dict keys
/// (573 entries, 31,139,651 parameters for Variant::Lcpr; docs/PROTOCOL.md "Network").
///
/// The ablations keep the names of the branch they use and drop the rest:
///   lcpr-i: conv1_i, bn1_i, layer1_i..layer4_i, v_conv_i, netvlad_i (output 256), eca
///   lcpr-l: conv_l, layer2_l..layer4_l, v_conv_l, netvlad_l (output 256), eca
/// (netvlad_*.hidden1_weights 8192 x 256, context_gating 256 x 256, bn2 256.)
///
/// Eval and train modes behave as PyTorch's: in train mode every BatchNorm normalises with the
/// batch statistics and updates its running statistics (momentum 0.1, num_batches_tracked).
struct LcprNetImpl : torch::nn::Module {
  explicit LcprNetImpl(const ModelConfig& config = {});

  /// images: B x 6 x 3 x H x W float32, ImageNet-normalised, cameras in kCameraChannels order
  ///         (ignored, and may be undefined, for lcpr-l);
  /// lidar:  B x 1 x h x w float32 range image in metres, -1 where empty (ignored, and may be
  ///         undefined, for lcpr-i).
  /// The sizes must satisfy InputResolution::validate. Returns B x 256 float32, each row of unit
  /// L2 norm. Wrong ranks, sizes, dtypes or batch sizes throw lcpr::Error.
  torch::Tensor forward(const torch::Tensor& images, const torch::Tensor& lidar);

  const ModelConfig& config() const { return config_; }

  /// Inference speed-up: folds every BatchNorm into the convolution or matrix product
  /// before it, from the current weights and running statistics. Used only in eval mode without
  /// gradients; within 1e-4 of the unfolded network (the parity tests check it). Call it again
  /// after changing weights; train() drops the folded copies, and `false` does too. The state
  /// dict is unchanged.
  void foldBatchNorm(bool on = true);
  bool batchNormFolded() const { return folded_; }

  /// Inference and training speed-up: keep the 2-D feature maps channels-last (NHWC), where
  /// oneDNN's convolutions and the stem's max pooling are faster. Same results within float
  /// rounding (the parity tests check it); parameters keep their layout, the folded copies
  /// (foldBatchNorm) follow it. Off by default.
  void setChannelsLast(bool on);
  bool channelsLast() const { return channels_last_; }

  /// Inference only (no gradients): every fusion block's attention through oneDNN 1x1
  /// convolutions (MultiHeadAttention::forwardChannelMajor). Within float rounding. Off by default.
  void setFastAttention(bool on);
  bool fastAttention() const { return fast_attention_; }

  /// Training (with gradients, float32): every fusion block's attention products as oneDNN 1x1
  /// convolutions, forward and backward (MultiHeadAttention::forwardChannelMajorTrainable),
  /// instead of LibTorch's matrix products. Within float rounding. Off by default.
  void setConvAttentionInTraining(bool on);

  /// Inference precision. Bf16 runs the stems, the ResNet stages and the four fusion
  /// blocks in bfloat16 (oneDNN bf16 convolutions, float32 accumulation) and the heads
  /// (v_conv_i/l, NetVLADs, ECA, normalisation) in float32; it takes effect on the folded path
  /// (foldBatchNorm, in eval mode without gradients) and leaves every other path float32. Auto is
  /// resolved here (resolvePrecision: Bf16 where the CPU has AVX512_BF16, else Fp32). Re-folds if
  /// folded. The descriptor stays float32, within cosine 0.999 of the float32 one (tests). The
  /// state dict is unchanged; train mode always runs float32.
  void setPrecision(Precision precision);
  /// Int8 runs every convolution of the ResNet stages (layer1_i..layer4_i, layer3_l, layer4_l; the
  /// LiDAR branch's first stage layer2_l stays float32, see runsStageInInt8) in int8
  /// (QuantizedConv, oneDNN), quantising at each stage's entry and dequantising at its exit;
  /// the stems, fusion blocks and heads stay float32. It needs activation ranges
  /// (setActivationRanges, or recorded with setCalibrating) and takes effect on the folded path;
  /// without ranges setPrecision(Int8) is an lcpr::Error and the network stays as it was.
  /// The resolved precision (Fp32, Bf16 or Int8).
  Precision precision() const { return precision_; }

  /// Int8 calibration: while on, every forward of the folded float32 network (optimiseForInference
  /// at Fp32) widens the ranges of the quantised activations; on clears them. Needs that network
  /// (else lcpr::Error).
  void setCalibrating(bool on);
  /// The second, optional calibration pass (after setCalibrating recorded the ranges): while on,
  /// every forward of the folded float32 network adds the quantised activations to histograms
  /// over those ranges; off replaces each range by the one of least expected squared
  /// quantisation error (ActivationHistogram::leastSquaredErrorRange: clipping the rare largest
  /// values for finer steps over the rest). Needs that network and recorded ranges (else
  /// lcpr::Error).
  void setRefiningRanges(bool on);
  /// The ranges recorded or set, named "<block>.<point>" (BasicBlock::setCalibrating).
  ActivationRanges activationRanges() const;
  /// Sets the ranges Int8 quantises with (re-quantising when it runs Int8). A name that is no
  /// block of this network is an lcpr::Error naming it; missing ones are reported by setPrecision.
  void setActivationRanges(const ActivationRanges& ranges);

  /// The inference speed-ups of inferenceLayout(), at precision().
  void optimiseForInference();
  /// The layout the argument-less optimiseForInference() applies: the one set here (a measured
  /// choice, runtime/InferenceLayoutChoice.hpp), else InferenceLayout::forThisCpu().
  void setInferenceLayout(const InferenceLayout& layout) { chosen_layout_ = layout; }
  InferenceLayout inferenceLayout() const;
  /// The speed-ups of `layout`, at precision(): foldBatchNorm, setChannelsLast, setFastAttention.
  void optimiseForInference(const InferenceLayout& layout);
  /// setPrecision(precision), then optimiseForInference().
  void optimiseForInference(Precision precision);

  /// Module::train, dropping folded BatchNorms when switching to train mode.
  void train(bool on = true) override;

  // Image branch.
  torch::nn::Conv2d conv1_i{nullptr};
  torch::nn::BatchNorm2d bn1_i{nullptr};
  torch::nn::Sequential layer1_i{nullptr}, layer2_i{nullptr}, layer3_i{nullptr}, layer4_i{nullptr};
  // LiDAR branch.
  torch::nn::Conv2d conv_l{nullptr};
  torch::nn::Sequential layer2_l{nullptr}, layer3_l{nullptr}, layer4_l{nullptr};
  // Fusion (full model only).
  FusionBlock fusion1{nullptr}, fusion2{nullptr}, fusion3{nullptr}, fusion4{nullptr};
  // Head.
  VertConv v_conv_i{nullptr}, v_conv_l{nullptr};
  NetVLADLoupe netvlad_i{nullptr}, netvlad_l{nullptr};
  EcaLayer eca{nullptr};

 private:
  /// Checks ranks, sizes, dtypes, batch sizes; returns the batch size.
  int64_t checkInputs(const torch::Tensor& images, const torch::Tensor& lidar) const;
  torch::Tensor imageStem(const torch::Tensor& images);
  torch::Tensor imageHead(const torch::Tensor& features);
  torch::Tensor lidarStem(const torch::Tensor& lidar);
  torch::Tensor forwardFull(const torch::Tensor& images, const torch::Tensor& lidar);
  torch::Tensor forwardImageOnly(const torch::Tensor& images);
  torch::Tensor forwardLidarOnly(const torch::Tensor& lidar);
  void initialiseLikeReference();

  /// The int8 path runs (Precision::Int8, folded, eval mode, no gradients).
  bool runsInt8() const;
  /// Whether Int8 quantises the residual block of this module path (every stage but layer2_l).
  static bool runsStageInInt8(const std::string& block);
  /// A ResNet stage: its blocks' forward, or in int8 x quantised, the blocks, dequantised.
  torch::Tensor stage(torch::nn::Sequential& layer, const torch::Tensor& x);

  ModelConfig config_;
  /// x in channels-last layout when channels_last_ is set, else x.
  torch::Tensor toMapLayout(const torch::Tensor& x) const;

  std::optional<InferenceLayout> chosen_layout_;
  bool folded_ = false;
  bool channels_last_ = false;
  bool fast_attention_ = false;
  Precision precision_ = Precision::Fp32;
  /// The dtype of the stems, stages and fusion blocks in this forward: bfloat16 on the folded
  /// inference path at Precision::Bf16, else float32.
  torch::ScalarType computeType() const;
  /// Both calibration passes observe the folded float32 network: lcpr::Error otherwise.
  void requireFoldedFp32ForCalibration() const;
  FoldedConv folded_stem_;  ///< conv1_i with bn1_i
};
TORCH_MODULE(LcprNet);

}  // namespace lcpr
