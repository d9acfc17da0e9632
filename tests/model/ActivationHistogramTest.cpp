// ActivationHistogram: the range of least expected squared quantisation error that int8
// calibration refines each activation's min/max range to.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/Error.hpp"
#include "model/ActivationHistogram.hpp"
#include "support/ErrorMatchers.hpp"

namespace lcpr {
namespace {

ActivationRange rangeOf(const torch::Tensor& x) {
  ActivationRange r;
  r.include(x.min().item<double>(), x.max().item<double>());
  return r;
}

ActivationHistogram histogramOf(const torch::Tensor& x) {
  ActivationHistogram h(rangeOf(x), "x");
  h.add(x);
  return h;
}

/// The best of every range whose ends are a multiple of 1/64 of the histogram's span either side of
/// zero: what the search must not lose to.
double bruteForceBest(const ActivationHistogram& h) {
  double best = h.expectedSquaredError(h.lo(), h.hi());
  for (int i = 0; i <= 64; ++i)
    for (int j = 1; j <= 64; ++j)
      best = std::min(best, h.expectedSquaredError(h.lo() * i / 64, h.hi() * j / 64));
  return best;
}

TEST(ActivationHistogram, UniformValuesKeepAlmostTheWholeRange) {
  torch::manual_seed(3);
  const torch::Tensor x = torch::rand({200000}) * 10;
  const ActivationHistogram h = histogramOf(x);
  const ActivationRange r = h.leastSquaredErrorRange();
  EXPECT_EQ(r.min, 0.0);
  // Clipping uniform values pays off by about half a step at most (the error's derivative).
  EXPECT_GT(r.max, 0.99 * h.hi());
  EXPECT_LE(r.max, h.hi());
}

TEST(ActivationHistogram, ALongThinTailIsClippedForFinerSteps) {
  // Exponential values (ReLU'd, half exact zeros): the tail's rare largest values cost less
  // clipped than the coarser steps their span gives every other value. The least error clips
  // where e^-c = c / (6 x 255^2) (about 11.1 for this scale).
  torch::manual_seed(4);
  const torch::Tensor e = -torch::log(torch::rand({1 << 21}));
  const torch::Tensor x = torch::where(torch::rand({1 << 21}) < 0.5, e, torch::zeros_like(e));
  const ActivationHistogram h = histogramOf(x);
  EXPECT_NEAR(h.zeros(), (x == 0).sum().item<double>(), 0.5);
  const ActivationRange r = h.leastSquaredErrorRange();
  EXPECT_EQ(r.min, 0.0);
  EXPECT_GT(r.max, 9.5);
  EXPECT_LT(r.max, 12.5);
  EXPECT_LT(r.max, 0.9 * h.hi());
  EXPECT_LT(h.expectedSquaredError(r.min, r.max), 0.9 * h.expectedSquaredError(h.lo(), h.hi()));
  EXPECT_LE(h.expectedSquaredError(r.min, r.max), bruteForceBest(h) * (1 + 1e-9));
}

TEST(ActivationHistogram, AFarValueIsKeptWhereClippingItCostsMore) {
  // One value far out among half a million: clipping it costs its whole distance squared, more
  // than the coarser steps cost every other value; the squared error keeps it.
  torch::manual_seed(4);
  torch::Tensor x = torch::randn({8, 64, 32, 32}).relu();
  x.view({-1})[17] = 200.0;
  const ActivationHistogram h = histogramOf(x);
  const ActivationRange r = h.leastSquaredErrorRange();
  EXPECT_GT(r.max, 100.0);
  EXPECT_LE(h.expectedSquaredError(r.min, r.max), h.expectedSquaredError(h.lo(), h.hi()));
  EXPECT_LE(h.expectedSquaredError(r.min, r.max), bruteForceBest(h) * (1 + 1e-9));
}

TEST(ActivationHistogram, SignedValuesAreClippedOnBothSides) {
  // Laplace values, wider on the positive side: both ends clipped, each in proportion.
  torch::manual_seed(5);
  const torch::Tensor e = -torch::log(torch::rand({1 << 21}));
  const torch::Tensor x = torch::where(torch::rand({1 << 21}) < 0.5, 2 * e, -e);
  const ActivationHistogram h = histogramOf(x);
  const ActivationRange r = h.leastSquaredErrorRange();
  EXPECT_LT(r.min, 0.0);
  EXPECT_GT(r.min, 0.95 * h.lo());
  EXPECT_GT(r.max, 0.0);
  EXPECT_LT(r.max, 0.95 * h.hi());
  EXPECT_GT(r.max, 1.5 * -r.min);
  EXPECT_LT(h.expectedSquaredError(r.min, r.max), 0.9 * h.expectedSquaredError(h.lo(), h.hi()));
  EXPECT_LE(h.expectedSquaredError(r.min, r.max), bruteForceBest(h) * (1 + 1e-9));
}

TEST(ActivationHistogram, ZerosAloneAndEmptyHistogramsKeepTheRange) {
  ActivationRange span;
  span.include(-1.0, 3.0);
  ActivationHistogram h(span, "zeros");
  h.add(torch::zeros({1000}));
  EXPECT_EQ(h.zeros(), 1000.0);
  ActivationRange r = h.leastSquaredErrorRange();
  EXPECT_EQ(r.min, -1.0);
  EXPECT_EQ(r.max, 3.0);
  // A range that does not contain zero is widened to contain it.
  ActivationRange positive;
  positive.include(2.0, 5.0);
  const ActivationHistogram p(positive, "positive");
  EXPECT_EQ(p.lo(), 0.0);
  r = p.leastSquaredErrorRange();
  EXPECT_EQ(r.min, 0.0);
  EXPECT_EQ(r.max, 5.0);
}

TEST(ActivationHistogram, ValuesOutsideTheRangeCountAtItsEnds) {
  ActivationRange span;
  span.include(0.0, 1.0);
  ActivationHistogram h(span, "three");
  h.add(torch::tensor({-5.0f, 0.5f, 7.0f}));
  EXPECT_EQ(h.counts().front(), 1.0);
  EXPECT_EQ(h.counts().back(), 1.0);
  EXPECT_EQ(h.counts()[ActivationHistogram::kBins / 2], 1.0);
}

TEST(ActivationHistogram, AnEmptyOrNonFiniteRangeIsAnError) {
  test::expectError([] { ActivationHistogram(ActivationRange{}, "layer1_i.0.conv1"); },
                    {"activation range layer1_i.0.conv1", "missing or not finite"});
  ActivationRange inf;
  inf.include(0.0, std::numeric_limits<double>::infinity());
  test::expectError([&] { ActivationHistogram(inf, "layer4_l.1.output"); },
                    {"layer4_l.1.output", "not finite"});
}

}  // namespace
}  // namespace lcpr
