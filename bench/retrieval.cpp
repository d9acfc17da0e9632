// Retrieval benchmark runner: exact and approximate top-k search over synthetic clustered place
// descriptors (unit-norm 256-D, about ten visits per place), single queries and batches, top-1
// agreement of approximate indexes with exact search, build time and bytes per descriptor.
// Results and commands: BENCHMARKS.md, "## Retrieval".
//
//   bench_retrieval --sizes 10000,1000000 --indexes HNSW32,IVF1024,PQ32 --ef-search 32,64,128
#include <faiss/IndexFlat.h>
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>

#include "GuardedMain.hpp"
#include "retrieval/ExactScan.hpp"
#include "retrieval/PlaceIndex.hpp"
#include "retrieval/PlaceIndexState.hpp"
#include "retrieval/SyntheticDescriptors.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using lcpr::PlaceIndex;
using lcpr::TopK;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

struct Latency {
  double mean_us = 0, p50_us = 0, p99_us = 0;
};

Latency summarise(std::vector<double> us) {
  std::sort(us.begin(), us.end());
  Latency l;
  l.mean_us = std::accumulate(us.begin(), us.end(), 0.0) / double(us.size());
  l.p50_us = us[us.size() / 2];
  l.p99_us = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  return l;
}

/// One query at a time, each timed on its own.
template <typename F>
Latency singleQueries(std::size_t nq, F&& search_one) {
  std::vector<double> us;
  for (std::size_t q = 0; q < nq; ++q) {
    const auto t0 = Clock::now();
    search_one(q);
    us.push_back(1e6 * seconds(t0, Clock::now()));
  }
  return summarise(us);
}

/// Per-query time of batches of `batch` queries.
double batchedPerQueryUs(const PlaceIndex& index, const std::vector<float>& qs, std::size_t nq,
                         std::size_t batch, std::size_t k) {
  const std::size_t d = static_cast<std::size_t>(index.dim());
  const auto t0 = Clock::now();
  std::size_t done = 0;
  for (std::size_t q = 0; q + batch <= nq; q += batch, done += batch)
    index.search(qs.data() + q * d, batch, k);
  return 1e6 * seconds(t0, Clock::now()) / double(done);
}

double top1Agreement(const TopK& approx, const TopK& exact) {
  std::size_t agree = 0;
  for (std::size_t q = 0; q < exact.num_queries; ++q) {
    agree +=
        approx.id(q, 0) == exact.id(q, 0) || std::abs(approx.distance(q, 0) - exact.distance(q, 0)) <= 1e-6f;
  }
  return 100.0 * double(agree) / double(exact.num_queries);
}

double overlapAtK(const TopK& approx, const TopK& exact) {
  std::size_t hit = 0;
  for (std::size_t q = 0; q < exact.num_queries; ++q) {
    for (std::size_t j = 0; j < exact.k; ++j) {
      for (std::size_t i = 0; i < approx.k; ++i) hit += approx.id(q, i) == exact.id(q, j);
    }
  }
  return 100.0 * double(hit) / double(exact.num_queries * exact.k);
}

void row(std::size_t n, const std::string& index, const std::string& knob, double build_s, const Latency& one,
         double batched_us, double agreement, double overlap, double index_bytes, double file_bytes) {
  std::printf("| %zu | %s | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %s | %s | %.0f | %.0f |\n", n,
              index.c_str(), knob.c_str(), build_s, one.mean_us, one.p50_us, one.p99_us, batched_us,
              agreement < 0 ? "exact" : (std::to_string(agreement).substr(0, 5) + " %").c_str(),
              overlap < 0 ? "exact" : (std::to_string(overlap).substr(0, 5) + " %").c_str(), index_bytes,
              file_bytes);
  std::fflush(stdout);
}

double fileBytesPerDescriptor(const PlaceIndex& index) {
  // Database file: descriptors (4 dim) + position (16) + timestamp (8) + a 32-character token (36)
  // per entry, plus the index state.
  const double per_entry = 4.0 * index.dim() + 16 + 8 + 36;
  return per_entry + double(lcpr::PlaceIndexState::encode(index).size()) / double(index.size());
}

struct Options {
  std::vector<std::size_t> sizes{10000};
  std::vector<std::string> indexes{"HNSW32"};
  std::vector<int> ef_search{64};
  std::vector<int> nprobe{32};
  std::size_t queries = 1000, batch = 100, k = 20, train = 100000, faiss_single = 100;
  int latent_dim = 0;
  std::size_t exact_blas_min_batch = lcpr::PlaceIndexSettings{}.exact_blas_min_batch;
};

void benchSize(const Options& o, std::size_t n) {
  lcpr::SyntheticDescriptorSettings s;
  s.num_centres = std::max<std::size_t>(1, n / 10);
  s.latent_dim = o.latent_dim;
  const lcpr::SyntheticDescriptors gen(s);
  const std::vector<float> db = gen.draw(n, 0);
  const std::vector<float> qs = gen.draw(o.queries, 1);
  const std::size_t d = 256;

  auto t0 = Clock::now();
  lcpr::PlaceIndexSettings exact_settings;
  exact_settings.exact_blas_min_batch = o.exact_blas_min_batch;
  PlaceIndex exact(256, exact_settings);
  exact.add(db.data(), n);
  const double exact_build = seconds(t0, Clock::now());
  const TopK truth = exact.search(qs.data(), o.queries, o.k);
  const Latency one =
      singleQueries(o.queries, [&](std::size_t q) { exact.searchOne(qs.data() + q * d, o.k); });
  row(n, "Flat (lcpr)", "-", exact_build, one, batchedPerQueryUs(exact, qs, o.queries, o.batch, o.k), -1, -1,
      double(exact.indexBytes()) / double(n), fileBytesPerDescriptor(exact));
  {  // FAISS's own single-query path, the baseline the issue names.
    const faiss::IndexFlat& flat = dynamic_cast<const faiss::IndexFlat&>(exact.faissIndex());
    std::vector<float> dist(o.k);
    std::vector<faiss::Index::idx_t> ids(o.k);
    const std::size_t nq = std::min(o.faiss_single, o.queries);
    const Latency f = singleQueries(nq, [&](std::size_t q) {
      flat.search(1, qs.data() + q * d, static_cast<faiss::Index::idx_t>(o.k), dist.data(), ids.data());
    });
    row(n, "Flat (FAISS single-query path)", "-", exact_build, f, 0.0, -1, -1,
        double(exact.indexBytes()) / double(n), 0);
  }

  for (const std::string& factory : o.indexes) {
    lcpr::PlaceIndexSettings settings;
    settings.factory = factory;
    PlaceIndex index(256, settings);
    t0 = Clock::now();
    index.train(db.data(), std::min(n, o.train));
    index.add(db.data(), n);
    const double build = seconds(t0, Clock::now());
    const bool hnsw = index.family() == PlaceIndex::Family::HnswFlat;
    const std::vector<int>& knobs = hnsw ? o.ef_search : o.nprobe;
    const double bytes = double(index.indexBytes()) / double(n);
    const double file = index.family() == PlaceIndex::Family::Other ? 0.0 : fileBytesPerDescriptor(index);
    for (int knob : knobs) {
      index.setSearchParameters(hnsw ? knob : 0, hnsw ? 0 : knob);
      const TopK approx = index.search(qs.data(), o.queries, o.k);
      const Latency l =
          singleQueries(o.queries, [&](std::size_t q) { index.searchOne(qs.data() + q * d, o.k); });
      row(n, factory, (hnsw ? "efSearch " : "nprobe ") + std::to_string(knob), build, l,
          batchedPerQueryUs(index, qs, o.queries, o.batch, o.k), top1Agreement(approx, truth),
          overlapAtK(approx, truth), bytes, file);
    }
  }
}

template <typename T>
std::vector<T> parseList(const std::string& s) {
  std::vector<T> v;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = std::min(s.find(';', start), s.size());
    const std::string item = s.substr(start, end - start);
    if (!item.empty()) {
      if constexpr (std::is_same_v<T, std::string>)
        v.push_back(item);
      else
        v.push_back(static_cast<T>(std::stoll(item)));
    }
    start = end + 1;
  }
  return v;
}

int run(int argc, char** argv) {
  CLI::App app{"lcpr retrieval benchmark"};
  std::string sizes = "10000", indexes = "HNSW32", ef = "64", nprobe = "32";
  Options o;
  app.add_option("--sizes", sizes, "database sizes, ';'-separated");
  app.add_option("--indexes", indexes, "approximate index factories, ';'-separated (their own commas stay)");
  app.add_option("--ef-search", ef, "HNSW efSearch values, ';'-separated");
  app.add_option("--nprobe", nprobe, "IVF nprobe values, ';'-separated");
  app.add_option("--queries", o.queries, "queries (timed one by one, then in batches)");
  app.add_option("--batch", o.batch, "batch size of the batched timing");
  app.add_option("-k", o.k, "neighbours per query");
  app.add_option("--train", o.train, "training descriptors for IVF/PQ (the first ones)");
  app.add_option("--exact-blas-min-batch", o.exact_blas_min_batch,
                 "exact batches from this size use FAISS's BLAS path");
  app.add_option("--latent-dim", o.latent_dim,
                 "place centres in a random subspace of this size (0: whole sphere)");
  CLI11_PARSE(app, argc, argv);
  o.sizes = parseList<std::size_t>(sizes);
  o.indexes = parseList<std::string>(indexes);
  o.ef_search = parseList<int>(ef);
  o.nprobe = parseList<int>(nprobe);

  std::printf("threads %d, exact-scan kernel %s, %zu queries, top-%zu, batches of %zu\n\n",
              omp_get_max_threads(), lcpr::exactScanUsesAvx2() ? "AVX2+FMA" : "generic", o.queries, o.k,
              o.batch);
  std::printf(
      "| N | index | knob | build s | single mean us | single p50 us | single p99 us | batched us/query | "
      "top-1 agreement | top-%zu overlap | index B/descr | db file B/descr |\n",
      o.k);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t n : o.sizes) benchSize(o, n);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return lcpr::bench::guardedMain("bench_retrieval", argc, argv, run);
}
