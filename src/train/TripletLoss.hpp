#pragma once
#include <torch/torch.h>

namespace lcpr {

/// The reference's triplet loss of one training step. `descriptors`: (n + 2) x D, the forward
/// pass of one batch in the reference's layout: n negatives, then the positive, then the query.
/// Returns the mean over the negatives of max(0, |q - p| - |q - n_i| + margin) (Euclidean
/// distances, torch's triplet_margin_loss with eps 1e-6), a scalar.
torch::Tensor tripletLoss(const torch::Tensor& descriptors, double margin);

}  // namespace lcpr
