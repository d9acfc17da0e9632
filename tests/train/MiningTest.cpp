// The triplet mining of docs/PROTOCOL.md "Training" on hand-built descriptor sets: the positive
// choice, the negative filtering (closest candidates, the margin, at most max_negatives), the
// previous epoch's negatives, the skip rule, and the epoch plan built on them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "core/Error.hpp"
#include "train/EpochPlan.hpp"
#include "train/QueryNeighbourhoods.hpp"
#include "train/StepLrSchedule.hpp"
#include "train/TrainRng.hpp"
#include "train/TripletMiner.hpp"

namespace lcpr {
namespace {

/// Database descriptors on a line: row i is (x_i, 0) in 2-D, so d(q, i) = |q - x_i| for a
/// query (q, 0).
struct LineDescriptors {
  std::vector<float> data;
  std::vector<std::uint8_t> valid;
  explicit LineDescriptors(const std::vector<float>& xs) {
    for (float x : xs) {
      data.push_back(x);
      data.push_back(0.0f);
    }
    valid.assign(xs.size(), 1);
  }
  DescriptorRows rows() const { return {data.data(), valid.size(), 2, valid.data()}; }
};

TripletMiningSettings settings(int closest = 60, int max_negatives = 6, double margin = 0.5) {
  TripletMiningSettings s;
  s.closest_negatives = closest;
  s.max_negatives = max_negatives;
  s.margin = margin;
  return s;
}

TEST(TripletMiner, PositiveIsTheClosestInDescriptorSpaceAmongThoseWithinTheRadius) {
  //                      0     1     2     3     4
  const LineDescriptors db({0.9f, 0.3f, 0.5f, 0.05f, 2.0f});
  const float query[2] = {0.0f, 0.0f};
  // Index 3 is closest in descriptor space but not a geographic positive: it is not a candidate.
  const MinedTriplet t = mineTriplet(query, db.rows(), {0, 1, 2}, {4}, {}, settings());
  EXPECT_EQ(t.positive, 1);
  EXPECT_FLOAT_EQ(t.positive_distance, 0.3f);
  // An invalid (failed) row is never the positive.
  LineDescriptors db2 = db;
  db2.valid[1] = 0;
  EXPECT_EQ(mineTriplet(query, db2.rows(), {0, 1, 2}, {4}, {}, settings()).positive, 2);
  // Ties: the smaller index.
  const LineDescriptors tie({0.4f, 0.4f, 3.0f});
  EXPECT_EQ(mineTriplet(query, tie.rows(), {1, 0}, {2}, {}, settings()).positive, 0);
}

TEST(TripletMiner, KeepsViolatingNegativesClosestFirstAtMostMax) {
  // d(q, p) = 0.2, margin 0.5: negatives must lie below 0.7.
  //                      p     n1    n2    n3    n4    n5    n6    n7    far   far
  const LineDescriptors db({0.2f, 0.65f, 0.1f, 0.3f, 0.69f, 0.5f, 0.4f, 0.6f, 0.71f, 5.0f});
  const float query[2] = {0.0f, 0.0f};
  const std::vector<std::uint32_t> drawn = {9, 8, 7, 6, 5, 4, 3, 2, 1, 7, 7};  // with repeats
  const MinedTriplet t = mineTriplet(query, db.rows(), {0}, drawn, {}, settings(60, 6, 0.5));
  ASSERT_TRUE(t.used());
  EXPECT_EQ(t.positive, 0);
  // All 7 violate (< 0.7); the 6 closest, ascending; no repeats.
  EXPECT_EQ(t.negatives, (std::vector<std::uint32_t>{2, 3, 6, 5, 7, 1}));
  ASSERT_EQ(t.negative_distances.size(), 6u);
  EXPECT_TRUE(std::is_sorted(t.negative_distances.begin(), t.negative_distances.end()));
  // A negative harder than the positive is kept too (d(q,n) < d(q,p)).
  EXPECT_LT(t.negative_distances.front(), t.positive_distance);

  // A smaller margin (0.45: below 0.65) keeps fewer: 0.65f is just inside, 0.69 out.
  const MinedTriplet strict = mineTriplet(query, db.rows(), {0}, {4, 1}, {}, settings(60, 6, 0.45));
  EXPECT_EQ(strict.negatives, (std::vector<std::uint32_t>{1}));
  // Only the `closest_negatives` closest candidates are considered: with 2, the candidates are
  // 2 and 3 whatever else was drawn.
  const MinedTriplet top2 = mineTriplet(query, db.rows(), {0}, drawn, {}, settings(2, 6, 0.5));
  EXPECT_EQ(top2.negatives, (std::vector<std::uint32_t>{2, 3}));
  // Candidates beyond d(q,p) + m are never kept, even when fewer than max remain.
  const MinedTriplet few = mineTriplet(query, db.rows(), {0}, {8, 9, 1}, {}, settings());
  EXPECT_EQ(few.negatives, (std::vector<std::uint32_t>{1}));
}

TEST(TripletMiner, PreviousEpochNegativesJoinTheCandidates) {
  const LineDescriptors db({0.2f, 0.3f, 1.5f, 2.0f});
  const float query[2] = {0.0f, 0.0f};
  // The draw alone holds no violating negative: skipped.
  EXPECT_EQ(mineTriplet(query, db.rows(), {0}, {2, 3}, {}, settings()).outcome,
            MiningOutcome::NoViolatingNegative);
  // The previous epoch's negative 1 makes the query usable.
  const MinedTriplet t = mineTriplet(query, db.rows(), {0}, {2, 3}, {1}, settings());
  ASSERT_TRUE(t.used());
  EXPECT_EQ(t.negatives, (std::vector<std::uint32_t>{1}));
  // A cached negative that was drawn again counts once.
  EXPECT_EQ(mineTriplet(query, db.rows(), {0}, {1, 1, 2}, {1}, settings()).negatives,
            (std::vector<std::uint32_t>{1}));
}

TEST(TripletMiner, SkipRules) {
  const LineDescriptors db({0.2f, 0.3f, 2.0f});
  const float query[2] = {0.0f, 0.0f};
  EXPECT_EQ(mineTriplet(query, db.rows(), {}, {1, 2}, {}, settings()).outcome, MiningOutcome::NoPositive);
  EXPECT_EQ(mineTriplet(query, db.rows(), {0}, {2}, {}, settings()).outcome,
            MiningOutcome::NoViolatingNegative);
  EXPECT_TRUE(mineTriplet(query, db.rows(), {0}, {2}, {}, settings()).negatives.empty());
  // No candidates at all.
  EXPECT_EQ(mineTriplet(query, db.rows(), {0}, {}, {}, settings()).outcome,
            MiningOutcome::NoViolatingNegative);
  // An invalid candidate is ignored.
  LineDescriptors bad = db;
  bad.valid[1] = 0;
  EXPECT_EQ(mineTriplet(query, bad.rows(), {0}, {1}, {}, settings()).outcome,
            MiningOutcome::NoViolatingNegative);
  // Indices outside the database are an error, not garbage.
  EXPECT_THROW(mineTriplet(query, db.rows(), {0}, {7}, {}, settings()), Error);
}

TEST(QueryNeighbourhoods, RadiiAndTheImplicitNegativeList) {
  std::vector<PlaceXY> db;
  for (int i = 0; i < 40; ++i) db.push_back({1.0 * i, 0.0});
  const std::vector<PlaceXY> queries = {{0.0, 0.0}, {20.0, 0.5}, {100.0, 0.0}};
  const QueryNeighbourhoods h = QueryNeighbourhoods::build(db, queries, 9.0, 18.0);
  EXPECT_EQ(h.positives(0), (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));  // 9 m included
  for (std::size_t q = 0; q < queries.size(); ++q) {
    std::vector<std::uint32_t> brute;
    for (std::uint32_t i = 0; i < db.size(); ++i)
      if (std::hypot(db[i].x - queries[q].x, db[i].y - queries[q].y) > 18.0) brute.push_back(i);
    ASSERT_EQ(h.numNegatives(q), brute.size()) << q;
    for (std::size_t k = 0; k < brute.size(); ++k) EXPECT_EQ(h.negative(q, k), brute[k]) << q << " " << k;
  }
  EXPECT_TRUE(h.positives(2).empty());
  EXPECT_THROW(QueryNeighbourhoods::build(db, queries, 9.0, 5.0), Error);
}

/// Database on a line 1 m apart, descriptor (x / 10, 0): descriptor distance tracks geography,
/// so near places look alike.
struct LineWorld {
  std::vector<PlaceXY> db_xy, q_xy;
  std::vector<float> db, q;
  LineWorld() {
    for (int i = 0; i < 60; ++i) {
      db_xy.push_back({1.0 * i, 0.0});
      db.insert(db.end(), {0.1f * i, 0.0f});
    }
    for (double x : {5.5, 30.5, 50.5}) {
      q_xy.push_back({x, 0.0});
      q.insert(q.end(), {static_cast<float>(0.1 * x), 0.0f});
    }
  }
  DescriptorRows dbRows() const { return {db.data(), db_xy.size(), 2, nullptr}; }
  DescriptorRows qRows(const std::uint8_t* valid = nullptr) const {
    return {q.data(), q_xy.size(), 2, valid};
  }
};

TEST(EpochPlan, MinesEveryQueryUpdatesTheCacheAndSkips) {
  const LineWorld w;
  const QueryNeighbourhoods h = QueryNeighbourhoods::build(w.db_xy, w.q_xy, 9.0, 18.0);
  // Places beyond 18 m are >= 1.85 away in descriptor space; margin 1.92 lets the nearest ones in.
  TripletMiningSettings s = settings(60, 6, 1.92);
  NegativeCache cache(w.q_xy.size());
  TrainRng rng(7);
  const std::uint8_t valid[3] = {1, 0, 1};  // query 1's own frame failed
  const EpochPlan plan = planEpoch(w.dbRows(), w.qRows(valid), h, cache, rng, s);
  EXPECT_EQ(std::set<std::uint32_t>(plan.order.begin(), plan.order.end()),
            (std::set<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(plan.skipped_invalid_query, 1u);
  ASSERT_EQ(plan.triplets.size(), 2u);
  for (const PlannedTriplet& t : plan.triplets) {
    const PlaceXY& qx = w.q_xy[t.query];
    // The positive: within 9 m and the closest in descriptor space (here: the nearest place).
    EXPECT_LE(std::abs(w.db_xy[t.positive].x - qx.x), 9.0);
    EXPECT_EQ(std::abs(w.db_xy[t.positive].x - qx.x), 0.5);
    ASSERT_FALSE(t.negatives.empty());
    EXPECT_LE(t.negatives.size(), 6u);
    for (std::uint32_t n : t.negatives) EXPECT_GT(std::abs(w.db_xy[n].x - qx.x), 18.0);
    EXPECT_EQ(cache[t.query], t.negatives);  // the cache holds this epoch's negatives
  }
  EXPECT_TRUE(cache[1].empty());
  // The same seed plans the same epoch.
  NegativeCache cache2(w.q_xy.size());
  TrainRng rng2(7);
  const EpochPlan again = planEpoch(w.dbRows(), w.qRows(valid), h, cache2, rng2, s);
  EXPECT_EQ(again.order, plan.order);
  EXPECT_EQ(cache2, cache);
  EXPECT_EQ(rng2.state(), rng.state());
}

TEST(EpochPlan, OnlyTheCacheWithoutADraw) {
  const LineWorld w;
  const QueryNeighbourhoods h = QueryNeighbourhoods::build(w.db_xy, w.q_xy, 9.0, 18.0);
  TripletMiningSettings s = settings(60, 6, 1.92);
  s.negative_samples = 0;  // candidates come from the previous epoch alone
  NegativeCache cache(w.q_xy.size());
  TrainRng rng(1);
  EpochPlan plan = planEpoch(w.dbRows(), w.qRows(), h, cache, rng, s);
  EXPECT_TRUE(plan.triplets.empty());  // the skip rule: nothing to violate the margin
  EXPECT_EQ(plan.skipped_no_violation, 3u);
  cache[2] = {10, 32};  // query 2 at 50.5 m: 32 (d = 1.85 < 0.05 + 1.92) violates, 10 (d = 4.05) not
  plan = planEpoch(w.dbRows(), w.qRows(), h, cache, rng, s);
  ASSERT_EQ(plan.triplets.size(), 1u);
  EXPECT_EQ(plan.triplets[0].query, 2u);
  EXPECT_EQ(plan.triplets[0].negatives, (std::vector<std::uint32_t>{32}));
  EXPECT_EQ(cache[2], (std::vector<std::uint32_t>{32}));
  // A cache of the wrong size is an error.
  NegativeCache wrong(1);
  EXPECT_THROW(planEpoch(w.dbRows(), w.qRows(), h, wrong, rng, s), Error);
}

TEST(TrainRng, BoundedDrawsPermutationAndStateRoundTrip) {
  TrainRng a(3);
  std::vector<int> hist(5, 0);
  for (int i = 0; i < 5000; ++i) ++hist[a.below(5)];
  for (int c : hist) EXPECT_NEAR(c, 1000, 150);
  const std::string saved = a.state();
  const std::vector<std::size_t> p = a.permutation(50);
  EXPECT_EQ(std::set<std::size_t>(p.begin(), p.end()).size(), 50u);
  TrainRng b(99);
  b.setState(saved, "test");
  EXPECT_EQ(b.permutation(50), p);
  EXPECT_THROW(b.setState("not a state", "test"), Error);
  EXPECT_THROW(a.below(0), Error);
}

TEST(StepLrSchedule, HalvesEveryEpochLikePyTorch) {
  StepLrSchedule s(1e-5, 1, 0.5);
  EXPECT_EQ(s.lr(), 1e-5);
  s.step();
  EXPECT_EQ(s.lr(), 1e-5 * 0.5);
  s.step();
  EXPECT_EQ(s.lr(), 1e-5 * 0.5 * 0.5);
  StepLrSchedule t(1e-3, 2, 0.8);
  t.step();
  EXPECT_EQ(t.lr(), 1e-3);
  t.step();
  EXPECT_EQ(t.lr(), 1e-3 * 0.8);
  const StepLrSchedule u = StepLrSchedule::fromValue(t.toValue(), "test");
  EXPECT_EQ(u.lr(), t.lr());
  EXPECT_EQ(u.lastEpoch(), 2);
}

}  // namespace
}  // namespace lcpr
