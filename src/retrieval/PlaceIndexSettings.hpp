#pragma once
#include <cstddef>
#include <string>

namespace lcpr {

/// Which nearest-neighbour index a PlaceIndex builds, and its search-time knobs. The metric is
/// always L2 and every distance is squared L2 (FAISS's METRIC_L2 convention, see core/TopK.hpp).
struct PlaceIndexSettings {
  /// A FAISS index_factory description. "Flat": exact search (the default, as the reference);
  /// "HNSW32" (= "HNSW32,Flat"): graph search; "IVF1024,Flat", "IVF1024,PQ32", "IVF4096,PQ64x4":
  /// inverted files (trained on the first descriptors added, or by PlaceIndex::train). Any other
  /// description FAISS knows can be built and searched; only these families can be saved in a
  /// place database (see PlaceIndexState.hpp).
  std::string factory = "Flat";
  /// HNSW: neighbours explored while inserting (FAISS's default).
  int hnsw_ef_construction = 40;
  /// HNSW: candidate list size at search time. On 20k clustered descriptors (2k places, the
  /// test) FAISS's default 16 gave 98.6 % top-1 agreement with exact search, 32 gave 99.9 %, 64
  /// 100 %; on 1M with places in a 16-D subspace 16 gave 99.6 %, 32 and 64 100 % (BENCHMARKS.md).
  /// Places spread uniformly over the whole 256-D sphere are far harder (1M: 70 % at 64, 89 % at
  /// 256): raise it, or efConstruction, for such data.
  int hnsw_ef_search = 64;
  /// IVF: inverted lists scanned per query.
  int ivf_nprobe = 32;
  /// Exact search: batches of at least this many queries go to FAISS's BLAS path (norms plus one
  /// matrix product); smaller ones to our direct scan, one query per thread.
  std::size_t exact_blas_min_batch = 20;
};

}  // namespace lcpr
