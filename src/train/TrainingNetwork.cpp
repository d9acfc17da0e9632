#include "train/TrainingNetwork.hpp"

#include <utility>

#include "train/FusedAdam.hpp"

namespace lcpr {

void prepareForTraining(LcprNetImpl& net, const TrainingSpeedups& speedups) {
  net.setChannelsLast(speedups.channels_last);
  net.setConvAttentionInTraining(speedups.convAttentionRuns());
  torch::NoGradGuard no_grad;
  const at::MemoryFormat format =
      speedups.channels_last ? at::MemoryFormat::ChannelsLast : at::MemoryFormat::Contiguous;
  for (torch::Tensor& p : net.parameters())
    if (p.dim() == 4 && !p.is_contiguous(format)) p.set_data(p.contiguous(format));
}

std::unique_ptr<torch::optim::Adam> makeAdam(const TrainingSpeedups& speedups,
                                             std::vector<torch::Tensor> params,
                                             const torch::optim::AdamOptions& options) {
  if (speedups.fused_adam) return std::make_unique<FusedAdam>(std::move(params), options);
  return std::make_unique<torch::optim::Adam>(std::move(params), options);
}

}  // namespace lcpr
