#include "core/PrCurve.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "core/Error.hpp"

namespace lcpr {
namespace {

/// Fills precision, recall and F1 from the counts. Where TP = 0 (and TP + FP > 0, TP + FN > 0)
/// precision and recall are both 0 and the reference computes F1 = 0 / 0 = NaN; Python's max() then
/// returns NaN if that point sorts first (as it does: its recall, 0, is the smallest). We define
/// F1 = 0 there, its limit, so max F1 stays a number. Everywhere else the values are the reference's.
PrPoint makePoint(double threshold, std::size_t tp, std::size_t fp, std::size_t fn, std::size_t tn) {
  PrPoint p;
  p.threshold = threshold;
  p.tp = tp;
  p.fp = fp;
  p.fn = fn;
  p.tn = tn;
  p.precision = static_cast<double>(tp) / static_cast<double>(tp + fp);
  p.recall = static_cast<double>(tp) / static_cast<double>(tp + fn);
  p.f1 = tp == 0 ? 0.0 : 2.0 * p.precision * p.recall / (p.precision + p.recall);
  return p;
}

void checkOutcomes(const Top1Outcomes& o) {
  if (o.distance.size() != o.correct.size()) {
    throw Error::at("top-1 outcomes", std::to_string(o.distance.size()) + " distances but " +
                                          std::to_string(o.correct.size()) + " correctness flags");
  }
  for (std::size_t i = 0; i < o.distance.size(); ++i) {
    if (!std::isfinite(o.distance[i])) {
      throw Error::at("top-1 outcomes", "distance " + std::to_string(i) + " is not finite");
    }
  }
}

}  // namespace

double PrCurve::maxF1() const {
  double best = 0.0;
  for (const PrPoint& p : points) best = std::max(best, p.f1);
  return best;
}

const PrPoint& PrCurve::best() const {
  if (points.empty()) throw Error::at("precision-recall curve", "has no points");
  std::size_t b = 0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (points[i].f1 > points[b].f1) b = i;
  }
  return points[b];
}

Top1Outcomes top1Outcomes(const TopK& results, const RetrievalMatches& matches, NoPositivePolicy policy) {
  if (results.num_queries != matches.num_queries || results.k != matches.k || results.k == 0) {
    throw Error::at("top-1 outcomes", "the search result and its matches differ in shape, or k is 0");
  }
  Top1Outcomes o;
  for (std::size_t q = 0; q < results.num_queries; ++q) {
    if (policy == NoPositivePolicy::Exclude && !matches.has_positive[q]) continue;
    const float d = results.distance(q, 0);
    if (results.id(q, 0) < 0 || !std::isfinite(d)) {
      throw Error::at("search result", "query " + std::to_string(q) + " has no finite top-1 distance");
    }
    o.distance.push_back(d);
    o.correct.push_back(matches.match(q, 0) ? 1 : 0);
    o.query.push_back(q);
  }
  return o;
}

PrCurve prCurveSweep(const Top1Outcomes& o, int num_thresholds) {
  checkOutcomes(o);
  if (num_thresholds < 2) throw Error::at("threshold sweep", "needs at least 2 thresholds");
  PrCurve curve;
  curve.inclusive = false;
  if (o.distance.empty()) return curve;
  // dists_min / dists_max are float32; "dists_min -= 0.1" and "dists_max + 0.1" promote to float64.
  const float dmin = *std::min_element(o.distance.begin(), o.distance.end());
  const float dmax = *std::max_element(o.distance.begin(), o.distance.end());
  double lo = static_cast<double>(dmin);
  if (static_cast<double>(dmin) - 0.1 > 0.0) lo = static_cast<double>(dmin) - 0.1;
  const double hi = static_cast<double>(dmax) + 0.1;
  // np.linspace(lo, hi, n): y[i] = i * step + lo with step = (hi - lo) / (n - 1), the last value set to hi.
  const double div = num_thresholds - 1;
  const double delta = hi - lo;
  const double step = delta / div;

  // Sort once, then walk the thresholds (ascending) with a pointer: the counts are the reference's
  // per-threshold loop, computed in O(n log n + thresholds).
  std::vector<std::size_t> order(o.distance.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return o.distance[a] < o.distance[b]; });
  const std::size_t total_correct =
      static_cast<std::size_t>(std::count(o.correct.begin(), o.correct.end(), 1));
  std::size_t accepted = 0, tp = 0;
  for (int i = 0; i < num_thresholds; ++i) {
    double th = step == 0.0 ? i / div * delta + lo : i * step + lo;
    if (i == num_thresholds - 1) th = hi;
    while (accepted < order.size() && static_cast<double>(o.distance[order[accepted]]) < th) {
      tp += o.correct[order[accepted]];
      ++accepted;
    }
    const std::size_t fp = accepted - tp;
    const std::size_t fn = total_correct - tp;
    const std::size_t tn = o.distance.size() - accepted - fn;
    if (tp + fn == 0 || tp + fp == 0) continue;
    curve.points.push_back(makePoint(th, tp, fp, fn, tn));
  }
  return curve;
}

PrCurve prCurveExact(const Top1Outcomes& o) {
  checkOutcomes(o);
  PrCurve curve;
  curve.inclusive = true;
  std::vector<std::size_t> order(o.distance.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return o.distance[a] < o.distance[b]; });
  const std::size_t total_correct =
      static_cast<std::size_t>(std::count(o.correct.begin(), o.correct.end(), 1));
  std::size_t accepted = 0, tp = 0;
  while (accepted < order.size()) {
    const float t = o.distance[order[accepted]];
    while (accepted < order.size() && o.distance[order[accepted]] == t) {  // all ties go together
      tp += o.correct[order[accepted]];
      ++accepted;
    }
    const std::size_t fp = accepted - tp;
    const std::size_t fn = total_correct - tp;
    const std::size_t tn = o.distance.size() - accepted - fn;
    if (tp + fn == 0 || tp + fp == 0) continue;
    curve.points.push_back(makePoint(static_cast<double>(t), tp, fp, fn, tn));
  }
  return curve;
}

}  // namespace lcpr
