#pragma once
#include <cstddef>
#include <cstdint>

namespace lcpr {

/// Exact k-nearest-neighbour search of ONE query by a direct scan: squared L2 distances computed
/// as sum((x - q)^2) with AVX2/FMA where the CPU has it (chosen at run time; the build itself is
/// generic x86-64), then a bounded max-heap keeps the k best. Ties are broken by the smaller id.
///
/// Why our own: FAISS's IndexFlatL2 answers fewer than 20 queries with a scalar-ish loop and no
/// BLAS (1350 us for one query over 10k x 256, docs/PLATFORM.md "Speed"); this scan is memory-bound
/// instead (about 0.15 ms for the same query, BENCHMARKS.md). Large databases are split over the
/// OpenMP threads.
///
/// database: n x dim float32, row-major. query: dim floats. ids / distances: k each, nearest
/// first; where n < k the tail is id -1, distance +inf (FAISS's convention).
void exactSearchOne(const float* database, std::size_t n, std::size_t dim, const float* query, std::size_t k,
                    std::int64_t* ids, float* distances);

/// Squared L2 distance of two dim-vectors with the same kernel exactSearchOne uses.
float squaredL2(const float* a, const float* b, std::size_t dim);

/// True where the AVX2 + FMA kernel is in use on this CPU.
bool exactScanUsesAvx2();

}  // namespace lcpr
