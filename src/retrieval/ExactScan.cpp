#include "retrieval/ExactScan.hpp"

#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

#include "core/CpuFeatures.hpp"

namespace lcpr {
namespace {

using Kernel = float (*)(const float*, const float*, std::size_t);

float l2Generic(const float* a, const float* b, std::size_t dim) {
  // Four independent sums so the compiler can vectorise without reassociating.
  float s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  std::size_t j = 0;
  for (; j + 4 <= dim; j += 4) {
    const float d0 = a[j] - b[j], d1 = a[j + 1] - b[j + 1], d2 = a[j + 2] - b[j + 2],
                d3 = a[j + 3] - b[j + 3];
    s0 += d0 * d0;
    s1 += d1 * d1;
    s2 += d2 * d2;
    s3 += d3 * d3;
  }
  for (; j < dim; ++j) {
    const float d = a[j] - b[j];
    s0 += d * d;
  }
  return (s0 + s1) + (s2 + s3);
}

__attribute__((target("avx2,fma"))) float l2Avx2(const float* a, const float* b, std::size_t dim) {
  __m256 acc0 = _mm256_setzero_ps(), acc1 = _mm256_setzero_ps(), acc2 = _mm256_setzero_ps(),
         acc3 = _mm256_setzero_ps();
  std::size_t j = 0;
  for (; j + 32 <= dim; j += 32) {
    const __m256 d0 = _mm256_sub_ps(_mm256_loadu_ps(a + j), _mm256_loadu_ps(b + j));
    const __m256 d1 = _mm256_sub_ps(_mm256_loadu_ps(a + j + 8), _mm256_loadu_ps(b + j + 8));
    const __m256 d2 = _mm256_sub_ps(_mm256_loadu_ps(a + j + 16), _mm256_loadu_ps(b + j + 16));
    const __m256 d3 = _mm256_sub_ps(_mm256_loadu_ps(a + j + 24), _mm256_loadu_ps(b + j + 24));
    acc0 = _mm256_fmadd_ps(d0, d0, acc0);
    acc1 = _mm256_fmadd_ps(d1, d1, acc1);
    acc2 = _mm256_fmadd_ps(d2, d2, acc2);
    acc3 = _mm256_fmadd_ps(d3, d3, acc3);
  }
  for (; j + 8 <= dim; j += 8) {
    const __m256 d = _mm256_sub_ps(_mm256_loadu_ps(a + j), _mm256_loadu_ps(b + j));
    acc0 = _mm256_fmadd_ps(d, d, acc0);
  }
  const __m256 s = _mm256_add_ps(_mm256_add_ps(acc0, acc1), _mm256_add_ps(acc2, acc3));
  __m128 h = _mm_add_ps(_mm256_castps256_ps128(s), _mm256_extractf128_ps(s, 1));
  h = _mm_hadd_ps(h, h);
  h = _mm_hadd_ps(h, h);
  float total = _mm_cvtss_f32(h);
  for (; j < dim; ++j) {
    const float d = a[j] - b[j];
    total += d * d;
  }
  return total;
}

Kernel chooseKernel() {
  return CpuFeatures::current().avx2 ? l2Avx2 : l2Generic;
}

const Kernel kKernel = chooseKernel();

using Entry = std::pair<float, std::int64_t>;  // (distance, id): lexicographic order = our ranking

/// The k best (smallest) entries seen so far, as a max-heap on (distance, id).
class BoundedHeap {
 public:
  explicit BoundedHeap(std::size_t k) : k_(k) { heap_.reserve(k); }

  void push(float d, std::int64_t id) {
    if (heap_.size() < k_) {
      heap_.emplace_back(d, id);
      std::push_heap(heap_.begin(), heap_.end());
    } else if (Entry(d, id) < heap_.front()) {
      std::pop_heap(heap_.begin(), heap_.end());
      heap_.back() = Entry(d, id);
      std::push_heap(heap_.begin(), heap_.end());
    }
  }
  /// Distance an entry must beat to get in (+inf until full): the scan's cheap early test.
  float bound() const {
    return heap_.size() < k_ ? std::numeric_limits<float>::infinity() : heap_.front().first;
  }
  std::vector<Entry>& entries() { return heap_; }

 private:
  std::size_t k_;
  std::vector<Entry> heap_;
};

void scanRange(const float* db, std::size_t begin, std::size_t end, std::size_t dim, const float* q,
               BoundedHeap& heap) {
  const Kernel l2 = kKernel;
  float bound = heap.bound();
  for (std::size_t i = begin; i < end; ++i) {
    const float d = l2(db + i * dim, q, dim);
    if (d <= bound) {  // <=: an equal distance may still win on the smaller id
      heap.push(d, static_cast<std::int64_t>(i));
      bound = heap.bound();
    }
  }
}

}  // namespace

float squaredL2(const float* a, const float* b, std::size_t dim) {
  return kKernel(a, b, dim);
}

bool exactScanUsesAvx2() {
  return kKernel == l2Avx2;
}

void exactSearchOne(const float* database, std::size_t n, std::size_t dim, const float* query, std::size_t k,
                    std::int64_t* ids, float* distances) {
  if (k == 0) return;
  std::vector<Entry> best;
  // Below 32 MB of descriptors (32k at 256-D) one core does it in about 0.5 ms and a second
  // thread gains little; on a loaded machine a descheduled helper thread made a 10k query take
  // milliseconds.
  constexpr std::size_t kParallelFloats = std::size_t{1} << 23;
  const int threads = n * dim >= kParallelFloats && !omp_in_parallel() ? omp_get_max_threads() : 1;
  if (threads <= 1) {
    BoundedHeap heap(k);
    scanRange(database, 0, n, dim, query, heap);
    best = std::move(heap.entries());
  } else {
    std::vector<std::vector<Entry>> parts(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
    {
      const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
      BoundedHeap heap(k);
      scanRange(database, n * t / nt, n * (t + 1) / nt, dim, query, heap);
      parts[t] = std::move(heap.entries());
    }
    for (auto& p : parts) best.insert(best.end(), p.begin(), p.end());
  }
  const std::size_t found = std::min(k, best.size());
  std::partial_sort(best.begin(), best.begin() + static_cast<std::ptrdiff_t>(found), best.end());
  for (std::size_t j = 0; j < k; ++j) {
    ids[j] = j < found ? best[j].second : -1;
    distances[j] = j < found ? best[j].first : std::numeric_limits<float>::infinity();
  }
}

}  // namespace lcpr
