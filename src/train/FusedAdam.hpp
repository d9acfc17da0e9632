#pragma once
// Adam in one pass over memory. LibTorch's Adam runs each parameter's update as eight separate
// tensor operations (two of them allocating temporaries), so every step streams the parameters,
// gradients and both moments through memory about twenty times; for LCPR's 31 M parameters that is
// about 2.5 GB a step. This one reads the parameter, gradient and both moments once and writes
// the three back (about 0.9 GB), element by element in the same arithmetic order as LibTorch's
// Adam (mul, add, addcmul, sqrt, div, add, addcdiv in float32), so the two agree to float
// rounding (they may differ in the last bit where one contracts a multiply-add and the other not).
//
// It is a torch::optim::Adam: the same options, the same per-parameter state (step, exp_avg,
// exp_avg_sq), hence the same checkpoint entries (AdamStateDict). Parameters it cannot stream
// (not float32, or gradient and moments in another memory layout than the parameter) and the
// options it does not implement (weight decay, AMSGrad) take LibTorch's step unchanged.
#include <torch/torch.h>

#include <vector>

namespace lcpr {

class FusedAdam : public torch::optim::Adam {
 public:
  FusedAdam(std::vector<torch::Tensor> params, torch::optim::AdamOptions options);

  /// One Adam step over every parameter with a gradient (as torch::optim::Adam::step); a closure
  /// is not supported (lcpr::Error).
  torch::Tensor step(LossClosure closure = nullptr) override;
};

}  // namespace lcpr
