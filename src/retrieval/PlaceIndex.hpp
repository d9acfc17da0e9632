#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/TopK.hpp"
#include "retrieval/PlaceIndexSettings.hpp"

namespace faiss {
struct Index;
}

namespace lcpr {

/// A nearest-neighbour index over place descriptors (n x dim float32), on FAISS 1.7.3.
/// Entries get ids 0, 1, 2, ... in the order they are added. Every distance is squared L2.
///
/// Exact search ("Flat") answers single queries and small batches with our own direct scan
/// (retrieval/ExactScan.hpp) because FAISS's own single-query path skips BLAS and is ~10x slower;
/// batches of exact_blas_min_batch queries or more go to FAISS's BLAS path. The two compute the
/// same exact neighbours; their distances differ in the last bits (sum of squared differences
/// against |x|^2 + |q|^2 - 2 x.q), which can swap two entries whose distances tie to ~1e-6.
/// Approximate indexes (HNSW, IVF) search through FAISS for any batch size.
///
/// Thread safety: const methods may run concurrently; add/train need exclusive access.
class PlaceIndex {
 public:
  /// The index families lcpr knows how to save (PlaceIndexState) and tune.
  enum class Family { Flat, HnswFlat, Ivf, Other };

  /// Builds an empty index from settings.factory. Throws lcpr::Error naming the description if
  /// FAISS rejects it, or if dim < 1.
  explicit PlaceIndex(int dim = 256, PlaceIndexSettings settings = {});
  /// Takes over a FAISS index built elsewhere (PlaceIndexState::decode). `raw` holds the
  /// descriptors when the index does not store them itself (IVF, Other), else is empty.
  PlaceIndex(std::unique_ptr<faiss::Index> index, PlaceIndexSettings settings, std::vector<float> raw);
  ~PlaceIndex();
  PlaceIndex(PlaceIndex&&) noexcept;
  PlaceIndex& operator=(PlaceIndex&&) noexcept;

  int dim() const { return dim_; }
  std::size_t size() const;
  const PlaceIndexSettings& settings() const { return settings_; }
  Family family() const { return family_; }
  bool isExact() const { return family_ == Family::Flat; }
  /// False for an IVF/PQ index that has not been trained yet.
  bool isTrained() const;

  /// Changes the search-time knobs (HNSW efSearch, IVF nprobe; values < 1 are kept as they were).
  void setSearchParameters(int hnsw_ef_search, int ivf_nprobe);

  /// Trains an index that needs it (IVF, PQ) on n x dim descriptors; a no-op otherwise. Throws
  /// lcpr::Error if n is too small for the index (IVF needs >= nlist) or a value is not finite.
  void train(const float* descriptors, std::size_t n);
  /// Adds n x dim descriptors with ids size() .. size() + n - 1. An untrained index is first
  /// trained on them. Throws lcpr::Error for non-finite values.
  void add(const float* descriptors, std::size_t n);

  /// The k nearest entries of each of n queries (n x dim), nearest first; rows are padded with
  /// id -1 / +inf where the index holds fewer than k entries. Throws lcpr::Error for k = 0 or a
  /// non-finite query value.
  TopK search(const float* queries, std::size_t n, std::size_t k) const;
  /// One query (dim floats): for exact search, the fast direct scan.
  TopK searchOne(const float* query, std::size_t k) const { return search(query, 1, k); }

  /// The descriptors as added, size() x dim, row-major (FAISS's own storage where it keeps raw
  /// floats, else our copy). Valid until the next add.
  const float* descriptorData() const;

  /// Bytes FAISS needs to store this index (its serialised size: codes, graph, lists, trained
  /// tables), not counting our raw copy; divided by size() for "bytes per descriptor".
  std::size_t indexBytes() const;

  /// The FAISS index itself, for PlaceIndexState and for tuning beyond the settings.
  const faiss::Index& faissIndex() const { return *index_; }

 private:
  void applySearchSettings();
  void checkFinite(const float* x, std::size_t n, const char* what) const;

  int dim_ = 0;
  PlaceIndexSettings settings_;
  Family family_ = Family::Other;
  std::unique_ptr<faiss::Index> index_;
  std::vector<float> raw_;  ///< the descriptors, for families whose FAISS storage is lossy or not row-major
};

/// The family of a FAISS index object (dynamic type of the index and its storage).
PlaceIndex::Family familyOf(const faiss::Index& index);

}  // namespace lcpr
