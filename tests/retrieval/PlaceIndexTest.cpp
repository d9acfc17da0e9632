// The exact single-query scan and PlaceIndex's search paths against FAISS itself and against a
// brute-force sort; HNSW top-1 agreement with exact search on clustered descriptors.
#include <faiss/IndexFlat.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <random>

#include "core/Error.hpp"
#include "retrieval/ExactScan.hpp"
#include "retrieval/PlaceIndex.hpp"
#include "retrieval/SyntheticDescriptors.hpp"

namespace lcpr {
namespace {

std::vector<float> randomRows(std::size_t n, std::size_t d, unsigned seed) {
  std::mt19937 g(seed);
  std::normal_distribution<float> nd;
  std::vector<float> x(n * d);
  for (float& v : x) v = nd(g);
  return x;
}

/// Brute force: every distance in double, full sort by (distance, id).
std::vector<std::int64_t> bruteForceIds(const std::vector<float>& db, std::size_t d, const float* q,
                                        std::size_t k) {
  const std::size_t n = db.size() / d;
  std::vector<std::pair<double, std::int64_t>> all;
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0;
    for (std::size_t j = 0; j < d; ++j) s += (double(db[i * d + j]) - q[j]) * (double(db[i * d + j]) - q[j]);
    all.emplace_back(s, static_cast<std::int64_t>(i));
  }
  std::sort(all.begin(), all.end());
  std::vector<std::int64_t> ids;
  for (std::size_t j = 0; j < std::min(k, n); ++j) ids.push_back(all[j].second);
  return ids;
}

/// exactSearchOne against FAISS's IndexFlatL2, one query at a time (its single-query path).
void expectScanEqualsFaiss(std::size_t n, std::size_t d, std::size_t k) {
  const std::vector<float> db = randomRows(n, d, 11);
  const std::vector<float> qs = randomRows(8, d, 12);
  faiss::IndexFlatL2 ref(static_cast<int>(d));
  ref.add(static_cast<faiss::Index::idx_t>(n), db.data());
  for (std::size_t q = 0; q < 8; ++q) {
    std::vector<float> fd(k), od(k);
    std::vector<faiss::Index::idx_t> fi(k);
    std::vector<std::int64_t> oi(k);
    ref.search(1, qs.data() + q * d, static_cast<faiss::Index::idx_t>(k), fd.data(), fi.data());
    exactSearchOne(db.data(), n, d, qs.data() + q * d, k, oi.data(), od.data());
    for (std::size_t j = 0; j < k; ++j) {
      ASSERT_EQ(oi[j], fi[j]) << "n " << n << " d " << d << " query " << q << " rank " << j;
      if (oi[j] >= 0) {
        EXPECT_NEAR(od[j], fd[j], 1e-5f * std::max(1.0f, fd[j]));
      } else {
        EXPECT_TRUE(std::isinf(od[j]));
      }
    }
  }
}

TEST(ExactScan, EqualsFaissSingleQuery) {
  std::printf("exact scan kernel: %s\n", exactScanUsesAvx2() ? "AVX2+FMA" : "generic");
  expectScanEqualsFaiss(3000, 256, 20);   // one thread
  expectScanEqualsFaiss(33000, 256, 20);  // split over the OpenMP threads
  expectScanEqualsFaiss(500, 37, 5);      // a dimension that is no multiple of 8
  expectScanEqualsFaiss(7, 256, 20);      // fewer entries than k: -1 / +inf tail
}

TEST(ExactScan, TiesGoToTheSmallerId) {
  const std::size_t d = 16;
  std::vector<float> db = randomRows(50, d, 3);
  for (std::size_t j = 0; j < d; ++j) db[40 * d + j] = db[7 * d + j] = db[30 * d + j];  // 7, 30, 40 identical
  std::vector<std::int64_t> ids(3);
  std::vector<float> dist(3);
  exactSearchOne(db.data(), 50, d, db.data() + 30 * d, 3, ids.data(), dist.data());
  EXPECT_EQ(ids, (std::vector<std::int64_t>{7, 30, 40}));
  EXPECT_EQ(dist[0], 0.0f);
}

TEST(PlaceIndex, ExactPathsAgreeWithBruteForce) {
  const std::size_t d = 256, n = 4000, k = 20;
  const std::vector<float> db = randomRows(n, d, 21);
  const std::vector<float> qs = randomRows(40, d, 22);
  PlaceIndex index(static_cast<int>(d));
  EXPECT_TRUE(index.isExact());
  index.add(db.data(), n / 2);
  index.add(db.data() + n / 2 * d, n - n / 2);  // incremental add continues the ids
  ASSERT_EQ(index.size(), n);
  EXPECT_EQ(0, std::memcmp(index.descriptorData(), db.data(), db.size() * sizeof(float)));
  const TopK batch = index.search(qs.data(), 40, k);  // >= 20 queries: FAISS's BLAS path
  const TopK small = index.search(qs.data(), 5, k);   // < 20: our scan, one query per thread
  for (std::size_t q = 0; q < 40; ++q) {
    const auto want = bruteForceIds(db, d, qs.data() + q * d, k);
    const TopK one = index.searchOne(qs.data() + q * d, k);
    for (std::size_t j = 0; j < k; ++j) {
      EXPECT_EQ(one.id(0, j), want[j]);
      EXPECT_EQ(batch.id(q, j), want[j]);
      EXPECT_NEAR(batch.distance(q, j), one.distance(0, j), 1e-4f);
      if (q < 5) {
        EXPECT_EQ(small.id(q, j), want[j]);
      }
    }
  }
}

TEST(PlaceIndex, BadInputIsAnError) {
  EXPECT_THROW(PlaceIndex(256, PlaceIndexSettings{"NoSuchIndex"}), Error);
  EXPECT_THROW(PlaceIndex(0), Error);
  PlaceIndex index(4);
  std::vector<float> x{1, 2, 3, NAN};
  EXPECT_THROW(index.add(x.data(), 1), Error);
  EXPECT_EQ(index.size(), 0u);
  x[3] = 4;
  index.add(x.data(), 1);
  EXPECT_THROW(index.search(x.data(), 1, 0), Error);
  std::vector<float> bad{INFINITY, 0, 0, 0};
  EXPECT_THROW(index.search(bad.data(), 1, 1), Error);
  PlaceIndex ivf(4, PlaceIndexSettings{"IVF16,Flat"});
  EXPECT_THROW(ivf.add(x.data(), 1), Error);  // 1 descriptor cannot train 16 lists
  // An empty index answers with -1 rows.
  PlaceIndex empty(4, PlaceIndexSettings{"HNSW16"});
  const TopK r = empty.search(x.data() + 0, 1, 3);
  EXPECT_EQ(r.id(0, 0), -1);
}

/// Fraction of queries whose approximate top-1 is the exact top-1 (or ties with it).
double top1Agreement(const PlaceIndex& approx, const PlaceIndex& exact, const std::vector<float>& qs,
                     std::size_t nq) {
  const TopK a = approx.search(qs.data(), nq, 1);
  const TopK e = exact.search(qs.data(), nq, 1);
  std::size_t agree = 0;
  for (std::size_t q = 0; q < nq; ++q) {
    agree += a.id(q, 0) == e.id(q, 0) || std::abs(a.distance(q, 0) - e.distance(q, 0)) <= 1e-6f;
  }
  return static_cast<double>(agree) / static_cast<double>(nq);
}

TEST(PlaceIndex, HnswAgreesWithExactSearchOnRevisitedPlaces) {
  // 20k unit-norm 256-D descriptors around 2k places (10 visits each), 2000 queries: new visits.
  const SyntheticDescriptors gen;
  const std::size_t n = 20000, nq = 2000;
  const std::vector<float> db = gen.draw(n, 0);
  const std::vector<float> qs = gen.draw(nq, 1);
  PlaceIndex exact(256);
  exact.add(db.data(), n);
  PlaceIndex hnsw(256, PlaceIndexSettings{"HNSW32"});  // the default knobs
  ASSERT_EQ(hnsw.family(), PlaceIndex::Family::HnswFlat);
  hnsw.add(db.data(), n);
  const double agreement = top1Agreement(hnsw, exact, qs, nq);
  std::printf("HNSW32 (efConstruction %d, efSearch %d) top-1 agreement with exact search, 20k: %.2f %%\n",
              hnsw.settings().hnsw_ef_construction, hnsw.settings().hnsw_ef_search, 100.0 * agreement);
  EXPECT_GE(agreement, 0.99);
}

}  // namespace
}  // namespace lcpr
