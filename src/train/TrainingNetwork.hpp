#pragma once
// Applies the chosen training speed-ups (TrainingSpeedups) to a network and its optimiser.
#include <torch/torch.h>

#include <memory>
#include <vector>

#include "model/LcprNet.hpp"
#include "train/TrainingSpeedups.hpp"

namespace lcpr {

/// Channels-last (TrainingSpeedups::channels_last): the network's 2-D maps channels-last
/// (LcprNetImpl::setChannelsLast) and every 4-D parameter (the convolution weights) stored
/// channels-last, so that oneDNN's forward and backward convolutions reorder nothing. Call it
/// before the optimiser takes its first step (its moments take the parameters' layout). The
/// values, the state dict and the checkpoints' contents are unchanged (checkpoints record the
/// strides, which PyTorch and lcpr both read). The attention's products as oneDNN convolutions
/// where TrainingSpeedups::convAttentionRuns() (LcprNetImpl::setConvAttentionInTraining).
void prepareForTraining(LcprNetImpl& net, const TrainingSpeedups& speedups);

/// FusedAdam with `speedups.fused_adam`, else LibTorch's Adam, over `params`.
std::unique_ptr<torch::optim::Adam> makeAdam(const TrainingSpeedups& speedups,
                                             std::vector<torch::Tensor> params,
                                             const torch::optim::AdamOptions& options);

}  // namespace lcpr
