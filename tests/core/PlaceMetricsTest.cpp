// Recall@N, the PR curve and max F1 against brute-force implementations written the way the
// reference (tools/runner.py) computes them, on hand-made cases with known answers and on random
// ones; and the sweep against the reference's own NumPy code, run by /usr/bin/python3.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "core/Error.hpp"
#include "core/PlaceMetrics.hpp"
#include "support/TestEnv.hpp"

namespace lcpr {
namespace {

// ---- brute force, transcribed from the reference -------------------------------------------

/// gt[q]: every database index within the radius (sklearn radius_neighbors, boundary included).
std::vector<std::vector<std::int64_t>> bruteForcePositives(const std::vector<PlaceXY>& q,
                                                           const std::vector<PlaceXY>& db, double r) {
  std::vector<std::vector<std::int64_t>> gt(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    for (std::size_t j = 0; j < db.size(); ++j) {
      const double dx = q[i].x - db[j].x, dy = q[i].y - db[j].y;
      if (dx * dx + dy * dy <= r * r) gt[i].push_back(static_cast<std::int64_t>(j));
    }
  }
  return gt;
}

bool in(const std::vector<std::int64_t>& v, std::int64_t x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

/// The reference's loop: for n in n_values, if any(in1d(pred[:n], gt)) count it (Exclude drops
/// queries with empty gt from the denominator).
std::vector<double> bruteForceRecall(const TopK& r, const std::vector<std::vector<std::int64_t>>& gt,
                                     const std::vector<int>& ns, bool exclude) {
  std::vector<double> correct(ns.size(), 0.0);
  double denom = 0;
  for (std::size_t q = 0; q < r.num_queries; ++q) {
    if (exclude && gt[q].empty()) continue;
    denom += 1;
    for (std::size_t i = 0; i < ns.size(); ++i) {
      bool hit = false;
      for (int j = 0; j < ns[i]; ++j) hit = hit || in(gt[q], r.id(q, j));
      if (hit) correct[i] += 1;
    }
  }
  for (double& c : correct) c = denom == 0 ? 0.0 : c / denom;
  return correct;
}

double f1Of(std::size_t tp, std::size_t fp, std::size_t fn) {
  if (tp == 0) return 0.0;
  const double p = double(tp) / double(tp + fp), rc = double(tp) / double(tp + fn);
  return 2 * p * rc / (p + rc);
}

/// The reference's get_pr + get_f1score: every threshold counted from scratch.
double bruteForceSweepF1(const std::vector<float>& d, const std::vector<std::uint8_t>& ok, int n,
                         std::size_t* points) {
  double lo = *std::min_element(d.begin(), d.end());
  const double hi = double(*std::max_element(d.begin(), d.end())) + 0.1;
  if (lo - 0.1 > 0) lo -= 0.1;
  double best = 0.0;
  *points = 0;
  for (int i = 0; i < n; ++i) {
    const double th = i == n - 1 ? hi : i * ((hi - lo) / (n - 1)) + lo;
    std::size_t tp = 0, fp = 0, fn = 0;
    for (std::size_t q = 0; q < d.size(); ++q) {
      if (d[q] < th)
        (ok[q] ? tp : fp)++;
      else if (ok[q])
        fn++;
    }
    if (tp + fn == 0 || tp + fp == 0) continue;
    ++*points;
    best = std::max(best, f1Of(tp, fp, fn));
  }
  return best;
}

/// Max F1 over every threshold: try each distinct value as "accept d <= t".
double bruteForceExactF1(const std::vector<float>& d, const std::vector<std::uint8_t>& ok) {
  double best = 0.0;
  for (float t : d) {
    std::size_t tp = 0, fp = 0, fn = 0;
    for (std::size_t q = 0; q < d.size(); ++q) {
      if (d[q] <= t)
        (ok[q] ? tp : fp)++;
      else if (ok[q])
        fn++;
    }
    if (tp + fp > 0 && tp + fn > 0) best = std::max(best, f1Of(tp, fp, fn));
  }
  return best;
}

TopK makeTopK(std::size_t nq, std::size_t k, const std::vector<std::int64_t>& ids,
              const std::vector<float>& dist) {
  TopK r(nq, k);
  r.ids = ids;
  r.distances = dist;
  return r;
}

// ---- hand-made cases ---------------------------------------------------------------------

TEST(RecallAtN, SingleDatabaseEntryAndAQueryWithoutPositive) {
  const std::vector<PlaceXY> db{{0.0, 0.0}};
  const std::vector<PlaceXY> q{{9.0, 0.0}, {20.0, 0.0}};  // 9 m exactly is a match; 20 m has no positive
  const TopK r = makeTopK(2, 1, {0, 0}, {0.3f, 0.1f});
  const RetrievalMatches m = matchRetrievals(r, q, db, 9.0);
  EXPECT_TRUE(m.match(0, 0));
  EXPECT_FALSE(m.match(1, 0));
  EXPECT_EQ(m.numWithoutPositive(), 1u);

  const RecallAtN ex = computeRecallAtN(m, {1}, NoPositivePolicy::Exclude);
  EXPECT_EQ(ex.num_evaluated, 1u);
  EXPECT_DOUBLE_EQ(ex.at(1), 1.0);
  const RecallAtN miss = computeRecallAtN(m, {1}, NoPositivePolicy::CountAsMiss);
  EXPECT_EQ(miss.num_evaluated, 2u);
  EXPECT_DOUBLE_EQ(miss.at(1), 0.5);

  // Exclude: one correct query, one point (P = R = 1). CountAsMiss: the no-positive query has the
  // smaller distance, so accepting the true one also accepts it: best F1 = 2/3.
  PlaceMetricsSettings s;
  s.recall_ns = {1};
  EXPECT_DOUBLE_EQ(evaluatePlaceRecognition(r, q, db, s).max_f1_exact, 1.0);
  s.no_positive = NoPositivePolicy::CountAsMiss;
  const PlaceMetrics pm = evaluatePlaceRecognition(r, q, db, s);
  EXPECT_NEAR(pm.max_f1_exact, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(pm.max_f1_sweep, 2.0 / 3.0, 1e-12);
}

TEST(RecallAtN, CorrectAtLaterRanksCountsForLargerN) {
  const std::vector<PlaceXY> db{{0, 0}, {100, 0}, {200, 0}, {300, 0}, {400, 0}};
  const std::vector<PlaceXY> q{{1, 0}, {201, 0}, {401, 0}, {1000, 0}};
  // q0 right at rank 0; q1 right at rank 2; q2 never in the top 3; q3 has no positive.
  const TopK r = makeTopK(4, 3, {0, 1, 2, 3, 4, 2, 0, 1, 3, 0, 1, 2},
                          {.1f, .2f, .3f, .1f, .2f, .3f, .1f, .2f, .3f, .1f, .2f, .3f});
  const RecallAtN rec = computeRecallAtN(matchRetrievals(r, q, db), {1, 2, 3});
  EXPECT_EQ(rec.correct, (std::vector<std::size_t>{1, 1, 2}));
  EXPECT_EQ(rec.num_evaluated, 3u);
  EXPECT_EQ(rec.num_without_positive, 1u);
  EXPECT_DOUBLE_EQ(rec.at(3), 2.0 / 3.0);
}

TEST(RecallAtN, DatabaseSmallerThanNAndErrors) {
  const std::vector<PlaceXY> db{{0, 0}};
  const std::vector<PlaceXY> q{{3, 4}};
  TopK r(1, 5);  // a one-entry database searched for k = 5: ranks 1..4 are -1
  r.ids[0] = 0;
  r.distances[0] = 0.5f;
  const RetrievalMatches m = matchRetrievals(r, q, db);
  const RecallAtN rec = computeRecallAtN(m, {1, 5});
  EXPECT_DOUBLE_EQ(rec.at(1), 1.0);
  EXPECT_DOUBLE_EQ(rec.at(5), 1.0);
  EXPECT_THROW(computeRecallAtN(m, {1, 10}), Error);  // needs k >= 10
  EXPECT_THROW(computeRecallAtN(m, {0}), Error);
  EXPECT_THROW(rec.at(20), Error);
  TopK bad = r;
  bad.ids[0] = 7;  // not a database entry
  EXPECT_THROW(matchRetrievals(bad, q, db), Error);
  EXPECT_THROW(matchRetrievals(r, {{NAN, 0}}, db), Error);
  EXPECT_THROW(matchRetrievals(r, q, db, 0.0), Error);
}

TEST(PrCurve, TiedDistancesAreAcceptedTogether) {
  Top1Outcomes o;
  o.distance = {0.5f, 0.5f, 1.0f};
  o.correct = {1, 0, 1};
  const PrCurve exact = prCurveExact(o);
  ASSERT_EQ(exact.points.size(), 2u);  // thresholds 0.5 and 1.0: the tie cannot be split
  EXPECT_EQ(exact.points[0].tp, 1u);
  EXPECT_EQ(exact.points[0].fp, 1u);
  EXPECT_DOUBLE_EQ(exact.points[0].f1, 0.5);
  EXPECT_NEAR(exact.maxF1(), 0.8, 1e-12);  // accept all: P = 2/3, R = 1
  EXPECT_NEAR(prCurveSweep(o).maxF1(), 0.8, 1e-12);
}

TEST(PrCurve, KnownSweepAnswerAndReferenceStart) {
  Top1Outcomes o;
  o.distance = {0.2f, 0.4f};
  o.correct = {1, 0};
  const PrCurve sweep = prCurveSweep(o);
  // min(d) - 0.1 > 0, so the sweep starts at 0.2f - 0.1 and ends at 0.4f + 0.1.
  EXPECT_DOUBLE_EQ(sweep.points.back().threshold, double(0.4f) + 0.1);
  EXPECT_GT(sweep.points.front().threshold, double(0.2f));  // thresholds <= 0.2 accept nothing: left out
  EXPECT_DOUBLE_EQ(sweep.maxF1(), 1.0);
  EXPECT_DOUBLE_EQ(sweep.best().precision, 1.0);
  // When min(d) <= 0.1 the sweep starts at min(d) itself.
  o.distance = {0.05f, 0.4f};
  const PrCurve s2 = prCurveSweep(o);
  std::size_t pts = 0;
  EXPECT_DOUBLE_EQ(s2.maxF1(), bruteForceSweepF1(o.distance, o.correct, 1000, &pts));
  EXPECT_EQ(s2.points.size(), pts);
}

TEST(PrCurve, WrongNearestMatchGivesZeroNotNaN) {
  // The closest top-1 is wrong: the first thresholds have TP = 0 (the reference: F1 = NaN, and
  // max() returns NaN). lcpr: F1 = 0 there, and max F1 = 2/3 from accepting both.
  Top1Outcomes o;
  o.distance = {0.1f, 0.3f};
  o.correct = {0, 1};
  const PrCurve sweep = prCurveSweep(o);
  ASSERT_FALSE(sweep.points.empty());
  EXPECT_EQ(sweep.points.front().tp, 0u);
  EXPECT_EQ(sweep.points.front().f1, 0.0);
  EXPECT_NEAR(sweep.maxF1(), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(prCurveExact(o).maxF1(), 2.0 / 3.0, 1e-12);
}

TEST(PrCurve, NoCorrectTop1GivesAnEmptyCurve) {
  Top1Outcomes o;
  o.distance = {0.1f, 0.3f};
  o.correct = {0, 0};
  EXPECT_TRUE(prCurveSweep(o).points.empty());  // TP + FN = 0 everywhere: the reference skips every point
  EXPECT_TRUE(prCurveExact(o).points.empty());
  EXPECT_EQ(prCurveSweep(o).maxF1(), 0.0);
  EXPECT_THROW(prCurveSweep(o).best(), Error);
  o.distance[0] = NAN;
  EXPECT_THROW(prCurveExact(o), Error);
}

// ---- random cases against brute force ------------------------------------------------------

struct RandomCase {
  std::vector<PlaceXY> db, q;
  TopK r;
};

RandomCase randomCase(unsigned seed, std::size_t ndb, std::size_t nq, std::size_t k) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> pos(0.0, 100.0);
  std::uniform_int_distribution<std::int64_t> pick(0, static_cast<std::int64_t>(ndb) - 1);
  std::uniform_int_distribution<int> coarse(0, 30);  // coarse distances: plenty of ties
  RandomCase c;
  for (std::size_t i = 0; i < ndb; ++i) c.db.push_back({pos(g), pos(g)});
  for (std::size_t i = 0; i < nq; ++i) c.q.push_back({pos(g), pos(g)});
  c.r = TopK(nq, k);
  for (std::size_t i = 0; i < nq; ++i) {
    float d = 0.0f;
    for (std::size_t j = 0; j < k; ++j) {
      d += coarse(g) * 0.05f;
      c.r.ids[i * k + j] = pick(g);
      c.r.distances[i * k + j] = d;
    }
  }
  return c;
}

TEST(PlaceMetrics, MatchesBruteForceOnRandomCases) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const RandomCase c = randomCase(seed, 60, 80, 20);
    const auto gt = bruteForcePositives(c.q, c.db, 9.0);
    for (NoPositivePolicy policy : {NoPositivePolicy::Exclude, NoPositivePolicy::CountAsMiss}) {
      const bool exclude = policy == NoPositivePolicy::Exclude;
      PlaceMetricsSettings s;
      s.no_positive = policy;
      const PlaceMetrics m = evaluatePlaceRecognition(c.r, c.q, c.db, s);
      const auto want = bruteForceRecall(c.r, gt, s.recall_ns, exclude);
      for (std::size_t i = 0; i < want.size(); ++i) EXPECT_DOUBLE_EQ(m.recall.recall[i], want[i]) << seed;

      std::vector<float> d;
      std::vector<std::uint8_t> ok;
      for (std::size_t qi = 0; qi < c.r.num_queries; ++qi) {
        if (exclude && gt[qi].empty()) continue;
        d.push_back(c.r.distance(qi, 0));
        ok.push_back(in(gt[qi], c.r.id(qi, 0)) ? 1 : 0);
      }
      std::size_t points = 0;
      EXPECT_DOUBLE_EQ(m.max_f1_sweep, bruteForceSweepF1(d, ok, 1000, &points)) << seed;
      EXPECT_EQ(m.pr_sweep.points.size(), points) << seed;
      EXPECT_DOUBLE_EQ(m.max_f1_exact, bruteForceExactF1(d, ok)) << seed;
      EXPECT_GE(m.max_f1_exact, m.max_f1_sweep);
    }
  }
}

// ---- the sweep against the reference's NumPy code ----------------------------------------

TEST(PrCurve, SweepEqualsTheReferenceNumpyCode) {
  const RandomCase c = randomCase(77, 200, 300, 1);
  const RetrievalMatches m = matchRetrievals(c.r, c.q, c.db);
  const Top1Outcomes o = top1Outcomes(c.r, m, NoPositivePolicy::CountAsMiss);
  test::TempDir tmp;
  std::ostringstream csv;
  csv.precision(9);
  for (std::size_t i = 0; i < o.distance.size(); ++i)
    csv << o.distance[i] << " " << int(o.correct[i]) << "\n";
  test::writeText(tmp / "outcomes.txt", csv.str());
  // tools/runner.py get_pr / get_f1score, with the counting loop vectorised; F1 NaN -> skipped.
  const std::string script = R"PY(
import sys, numpy as np
a = np.loadtxt(sys.argv[1])
d = a[:, 0].astype(np.float32); ok = a[:, 1] > 0
dists_max = d.max(); dists_min = d.min()
if dists_min - 0.1 > 0:
    dists_min -= 0.1
recalls, precisions = [], []
for th in np.linspace(dists_min, dists_max + 0.1, 1000):
    pos = d < th
    tp = int(np.sum(pos & ok)); fp = int(np.sum(pos & ~ok)); fn = int(np.sum(~pos & ok))
    if tp + fn == 0 or tp + fp == 0:
        continue
    recalls.append(tp / (tp + fn)); precisions.append(tp / (tp + fp))
r = np.array(recalls); p = np.array(precisions)
with np.errstate(invalid='ignore'):
    f1 = 2 * p * r / (p + r)
print(len(r), repr(float(np.nanmax(f1))))
)PY";
  const test::CommandResult res = test::runPython(script, {(tmp / "outcomes.txt").string()});
  ASSERT_EQ(res.exit_code, 0) << res.output;
  std::istringstream in(res.output);
  std::size_t npoints = 0;
  double f1 = 0;
  in >> npoints >> f1;
  const PrCurve sweep = prCurveSweep(o);
  EXPECT_EQ(sweep.points.size(), npoints);
  EXPECT_DOUBLE_EQ(sweep.maxF1(), f1);
}

}  // namespace
}  // namespace lcpr
