#include "model/ActivationHistogram.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "core/Error.hpp"

namespace lcpr {

namespace {

/// At most this many candidate edges on each side of zero: 256 x 256 candidate ranges, each
/// evaluated in constant time from prefix sums.
constexpr int kMaxCandidatesPerSide = 256;

/// Edge indices first..last (first <= last) thinned to at most kMaxCandidatesPerSide, both ends kept.
std::vector<int> candidateEdges(int first, int last) {
  std::vector<int> edges;
  const int span = last - first;
  const int stride = std::max(1, (span + kMaxCandidatesPerSide - 1) / kMaxCandidatesPerSide);
  for (int k = first; k < last; k += stride) edges.push_back(k);
  edges.push_back(last);
  return edges;
}

}  // namespace

ActivationHistogram::ActivationHistogram(const ActivationRange& range, const std::string& what)
    : counts_(kBins, 0.0) {
  if (range.empty() || !std::isfinite(range.min) || !std::isfinite(range.max))
    throw Error::at("activation range " + what,
                    "missing or not finite: no histogram over it (the min/max calibration pass first)");
  lo_ = std::min(range.min, 0.0);
  hi_ = std::max(range.max, 0.0);
}

void ActivationHistogram::add(const at::Tensor& x) {
  torch::NoGradGuard no_grad;
  const torch::Tensor v = x.detach().to(torch::kFloat32).reshape({-1});
  const torch::Tensor nonzero = v.masked_select(v != 0);
  zeros_ += static_cast<double>(v.numel() - nonzero.numel());
  if (nonzero.numel() == 0 || !(hi_ > lo_)) return;
  const torch::Tensor h = torch::histc(nonzero.clamp(lo_, hi_), kBins, lo_, hi_).to(torch::kFloat64);
  const auto a = h.accessor<double, 1>();
  for (int i = 0; i < kBins; ++i) counts_[static_cast<std::size_t>(i)] += a[i];
}

double ActivationHistogram::expectedSquaredError(double a, double b) const {
  const double step = (b - a) / 255.0;
  double sum = 0, total = zeros_;
  for (int i = 0; i < kBins; ++i) {
    const double n = counts_[static_cast<std::size_t>(i)], c = centre(i);
    total += n;
    if (c < a)
      sum += n * (a - c) * (a - c);
    else if (c > b)
      sum += n * (c - b) * (c - b);
    else
      sum += n * step * step / 12.0;
  }
  return total > 0 ? sum / total : 0.0;
}

ActivationRange ActivationHistogram::leastSquaredErrorRange() const {
  ActivationRange whole;
  whole.include(lo_, hi_);
  if (!(hi_ > lo_)) return whole;
  // Prefix sums over the bins of the count, count x centre and count x centre^2: the squared
  // distance of every value left of edge k to a, sum_(i<k) n_i (a - c_i)^2, is then
  // a^2 P0[k] - 2a P1[k] + P2[k], and likewise on the right.
  const double width = (hi_ - lo_) / kBins;
  std::vector<double> p0(kBins + 1, 0.0), p1(kBins + 1, 0.0), p2(kBins + 1, 0.0);
  for (int i = 0; i < kBins; ++i) {
    const double n = counts_[static_cast<std::size_t>(i)], c = centre(i);
    p0[i + 1] = p0[i] + n;
    p1[i + 1] = p1[i] + n * c;
    p2[i + 1] = p2[i] + n * c * c;
  }
  if (p0[kBins] <= 0) return whole;
  const auto edge = [&](int k) { return k == kBins ? hi_ : lo_ + k * width; };
  const auto error = [&](int ka, int kb) {
    const double a = edge(ka), b = edge(kb), step = (b - a) / 255.0;
    const double left = std::max(0.0, a * a * p0[ka] - 2 * a * p1[ka] + p2[ka]);
    const double right =
        std::max(0.0, (p2[kBins] - p2[kb]) - 2 * b * (p1[kBins] - p1[kb]) + b * b * (p0[kBins] - p0[kb]));
    return left + right + (p0[kb] - p0[ka]) * step * step / 12.0;
  };
  // Zero lies at edge position -lo / width: a is an edge at or below it, b one at or above.
  const double zero_at = -lo_ / width;
  const int last_a = std::clamp(static_cast<int>(std::floor(zero_at)), 0, kBins);
  const int first_b = std::clamp(static_cast<int>(std::ceil(zero_at)), 0, kBins);
  int best_a = 0, best_b = kBins;
  double best = error(best_a, best_b);
  for (const int ka : candidateEdges(0, last_a))
    for (const int kb : candidateEdges(first_b, kBins)) {
      if (kb <= ka) continue;
      const double e = error(ka, kb);
      if (e < best * (1 - 1e-12)) {
        best = e;
        best_a = ka;
        best_b = kb;
      }
    }
  ActivationRange r;
  r.include(best_a == 0 ? lo_ : std::min(edge(best_a), 0.0),
            best_b == kBins ? hi_ : std::max(edge(best_b), 0.0));
  return r;
}

}  // namespace lcpr
