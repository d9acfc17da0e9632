#include "retrieval/FastFlatL2.hpp"

#include "core/Error.hpp"
#include "retrieval/ExactScan.hpp"

namespace lcpr {
namespace {

struct FastL2Computer : faiss::FlatCodesDistanceComputer {
  FastL2Computer(const FastFlatL2& index)
      : faiss::FlatCodesDistanceComputer(index.codes.data(), index.code_size),
        d(static_cast<std::size_t>(index.d)) {}

  void set_query(const float* x) override { q = x; }
  float distance_to_code(const std::uint8_t* code) override {
    return squaredL2(reinterpret_cast<const float*>(code), q, d);
  }
  float symmetric_dis(idx_t i, idx_t j) override {
    return squaredL2(reinterpret_cast<const float*>(codes + i * code_size),
                     reinterpret_cast<const float*>(codes + j * code_size), d);
  }

  std::size_t d;
  const float* q = nullptr;
};

}  // namespace

faiss::FlatCodesDistanceComputer* FastFlatL2::get_FlatCodesDistanceComputer() const {
  return new FastL2Computer(*this);
}

void useFastStorage(faiss::IndexHNSWFlat& index) {
  if (index.storage == nullptr || index.storage->ntotal != 0 || !index.own_fields) {
    throw Error::at("HNSW index", "storage can only be replaced while empty and owned");
  }
  delete index.storage;
  index.storage = new FastFlatL2(index.d);
}

}  // namespace lcpr
