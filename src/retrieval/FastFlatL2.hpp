#pragma once
#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>

namespace lcpr {

/// FAISS's IndexFlatL2 with the distance computer HNSW uses (one query against one stored vector
/// at a time) running our AVX2/FMA kernel (retrieval/ExactScan.hpp) instead of the generic SSE
/// build's fvec_L2sqr. Graph search and graph building spend nearly all their time there.
/// Storage, layout and results are IndexFlatL2's; only the summation order of each distance differs.
struct FastFlatL2 : faiss::IndexFlatL2 {
  explicit FastFlatL2(faiss::Index::idx_t dim) : faiss::IndexFlatL2(dim) {}
  faiss::FlatCodesDistanceComputer* get_FlatCodesDistanceComputer() const override;
};

/// Replaces the (empty) flat storage of an HNSW-Flat index by a FastFlatL2 of the same size.
void useFastStorage(faiss::IndexHNSWFlat& index);

}  // namespace lcpr
