#include "train/TripletLoss.hpp"

namespace lcpr {

namespace F = torch::nn::functional;

torch::Tensor tripletLoss(const torch::Tensor& descriptors, double margin) {
  const int64_t negs = descriptors.size(0) - 2;
  const torch::Tensor neg = descriptors.narrow(0, 0, negs);
  const torch::Tensor pos = descriptors.narrow(0, negs, 1).expand({negs, -1});
  const torch::Tensor query = descriptors.narrow(0, negs + 1, 1).expand({negs, -1});
  return F::triplet_margin_loss(query, pos, neg, F::TripletMarginLossFuncOptions().margin(margin));
}

}  // namespace lcpr
