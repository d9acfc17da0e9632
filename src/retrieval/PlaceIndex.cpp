#include "retrieval/PlaceIndex.hpp"

#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <faiss/IndexIVF.h>
#include <faiss/IndexIVFPQ.h>
#include <faiss/IndexPQ.h>
#include <faiss/impl/io.h>
#include <faiss/index_factory.h>
#include <faiss/index_io.h>
#include <omp.h>

#include <cmath>
#include <exception>
#include <limits>

#include "core/Error.hpp"
#include "retrieval/ExactScan.hpp"
#include "retrieval/FastFlatL2.hpp"

namespace lcpr {
namespace {

/// Runs a FAISS call, turning its exceptions into lcpr::Error with context.
template <typename F>
auto faissCall(const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error::at(what, e.what());
  }
}

const faiss::IndexFlat* flatOf(const faiss::Index& index) {
  if (const auto* flat = dynamic_cast<const faiss::IndexFlat*>(&index)) return flat;
  if (const auto* hnsw = dynamic_cast<const faiss::IndexHNSWFlat*>(&index)) {
    return dynamic_cast<const faiss::IndexFlat*>(hnsw->storage);
  }
  return nullptr;
}

}  // namespace

PlaceIndex::Family familyOf(const faiss::Index& index) {
  if (index.metric_type != faiss::METRIC_L2) return PlaceIndex::Family::Other;
  const auto isFlatL2 = [](const faiss::Index* i) {
    return dynamic_cast<const faiss::IndexFlat*>(i) != nullptr && i->metric_type == faiss::METRIC_L2;
  };
  if (isFlatL2(&index)) return PlaceIndex::Family::Flat;
  if (const auto* hnsw = dynamic_cast<const faiss::IndexHNSWFlat*>(&index)) {
    return isFlatL2(hnsw->storage) ? PlaceIndex::Family::HnswFlat : PlaceIndex::Family::Other;
  }
  if (const auto* ivf = dynamic_cast<const faiss::IndexIVF*>(&index)) {
    return isFlatL2(ivf->quantizer) ? PlaceIndex::Family::Ivf : PlaceIndex::Family::Other;
  }
  return PlaceIndex::Family::Other;
}

PlaceIndex::PlaceIndex(int dim, PlaceIndexSettings settings) : dim_(dim), settings_(std::move(settings)) {
  if (dim < 1) throw Error::at("place index", "dimension " + std::to_string(dim) + " must be at least 1");
  index_.reset(faissCall("index factory '" + settings_.factory + "'", [&] {
    return faiss::index_factory(dim, settings_.factory.c_str(), faiss::METRIC_L2);
  }));
  family_ = familyOf(*index_);
  if (auto* hnsw = dynamic_cast<faiss::IndexHNSW*>(index_.get()))
    hnsw->hnsw.efConstruction = settings_.hnsw_ef_construction;
  if (family_ == Family::HnswFlat) useFastStorage(static_cast<faiss::IndexHNSWFlat&>(*index_));
  // Polysemous training (a simulated-annealing reordering of the PQ codebooks for Hamming
  // filtering, which lcpr never uses) is on by default in the factory and took minutes for 3000
  // descriptors here.
  if (auto* ivfpq = dynamic_cast<faiss::IndexIVFPQ*>(index_.get())) ivfpq->do_polysemous_training = false;
  if (auto* pq = dynamic_cast<faiss::IndexPQ*>(index_.get())) pq->do_polysemous_training = false;
  applySearchSettings();
}

PlaceIndex::PlaceIndex(std::unique_ptr<faiss::Index> index, PlaceIndexSettings settings,
                       std::vector<float> raw)
    : dim_(index ? index->d : 0),
      settings_(std::move(settings)),
      index_(std::move(index)),
      raw_(std::move(raw)) {
  if (!index_) throw Error::at("place index", "no FAISS index given");
  family_ = familyOf(*index_);
  applySearchSettings();
}

PlaceIndex::~PlaceIndex() = default;
PlaceIndex::PlaceIndex(PlaceIndex&&) noexcept = default;
PlaceIndex& PlaceIndex::operator=(PlaceIndex&&) noexcept = default;

void PlaceIndex::applySearchSettings() {
  if (auto* hnsw = dynamic_cast<faiss::IndexHNSW*>(index_.get()))
    hnsw->hnsw.efSearch = settings_.hnsw_ef_search;
  if (auto* ivf = dynamic_cast<faiss::IndexIVF*>(index_.get())) {
    ivf->nprobe = static_cast<std::size_t>(std::max(1, settings_.ivf_nprobe));
  }
}

void PlaceIndex::setSearchParameters(int hnsw_ef_search, int ivf_nprobe) {
  if (hnsw_ef_search >= 1) settings_.hnsw_ef_search = hnsw_ef_search;
  if (ivf_nprobe >= 1) settings_.ivf_nprobe = ivf_nprobe;
  applySearchSettings();
}

std::size_t PlaceIndex::size() const {
  return static_cast<std::size_t>(index_->ntotal);
}

bool PlaceIndex::isTrained() const {
  return index_->is_trained;
}

void PlaceIndex::checkFinite(const float* x, std::size_t n, const char* what) const {
  const std::size_t d = static_cast<std::size_t>(dim_);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < d; ++j) {
      if (!std::isfinite(x[i * d + j])) {
        throw Error::at(std::string(what) + " " + std::to_string(i),
                        "value " + std::to_string(j) + " is not finite");
      }
    }
  }
}

void PlaceIndex::train(const float* descriptors, std::size_t n) {
  if (index_->is_trained) return;
  checkFinite(descriptors, n, "training descriptor");
  if (const auto* ivf = dynamic_cast<const faiss::IndexIVF*>(index_.get()); ivf && n < ivf->nlist) {
    throw Error::at(
        "index '" + settings_.factory + "'",
        "needs at least " + std::to_string(ivf->nlist) + " descriptors to train, got " + std::to_string(n));
  }
  // FAISS's k-means runs many short parallel regions; on small training sets a second thread
  // costs more than it brings, and on a loaded machine (ctest -j2) spinning OpenMP threads made
  // training a 3000-descriptor IVF-PQ take 12 s instead of 0.8 s.
  const int threads = omp_get_max_threads();
  if (n < 50000) omp_set_num_threads(1);
  try {
    faissCall("training index '" + settings_.factory + "'",
              [&] { index_->train(static_cast<faiss::Index::idx_t>(n), descriptors); });
  } catch (...) {
    omp_set_num_threads(threads);
    throw;
  }
  omp_set_num_threads(threads);
}

void PlaceIndex::add(const float* descriptors, std::size_t n) {
  if (n == 0) return;
  checkFinite(descriptors, n, "descriptor");
  if (!index_->is_trained) train(descriptors, n);
  faissCall("adding to index '" + settings_.factory + "'",
            [&] { index_->add(static_cast<faiss::Index::idx_t>(n), descriptors); });
  if (!flatOf(*index_))
    raw_.insert(raw_.end(), descriptors, descriptors + n * static_cast<std::size_t>(dim_));
}

TopK PlaceIndex::search(const float* queries, std::size_t n, std::size_t k) const {
  if (k == 0) throw Error::at("search", "k must be at least 1");
  checkFinite(queries, n, "query descriptor");
  TopK out(n, k);
  if (n == 0 || size() == 0) return out;
  const std::size_t d = static_cast<std::size_t>(dim_);
  if (family_ == Family::Flat && n < settings_.exact_blas_min_batch) {
    const float* db = descriptorData();
    const std::size_t ndb = size();
    const int threads = n > 1 ? std::min<int>(static_cast<int>(n), omp_get_max_threads()) : 1;
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1)
    for (std::size_t q = 0; q < n; ++q) {
      exactSearchOne(db, ndb, d, queries + q * d, k, out.ids.data() + q * k, out.distances.data() + q * k);
    }
    return out;
  }
  faissCall("search in index '" + settings_.factory + "'", [&] {
    // One parallel region here, FAISS running single-threaded inside it on a share of the queries.
    // FAISS opens its own regions instead: for exact search one per 1024-entry block of the
    // database, for HNSW one per call even for a single query (a second thread woken to do
    // nothing); on a loaded machine each of their barriers cost milliseconds (measured: 4 ms a
    // query of a batch instead of 0.05).
    const std::size_t min_chunk =
        family_ == Family::Flat ? std::max<std::size_t>(settings_.exact_blas_min_batch, 1) : 1;
    const int threads = static_cast<int>(
        std::max<std::size_t>(1, std::min<std::size_t>(omp_get_max_threads(), n / min_chunk)));
    std::exception_ptr error;
#pragma omp parallel num_threads(threads)
    {
      const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
      const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
      try {
        if (end > begin) {
          index_->search(static_cast<faiss::Index::idx_t>(end - begin), queries + begin * d,
                         static_cast<faiss::Index::idx_t>(k), out.distances.data() + begin * k,
                         out.ids.data() + begin * k);
        }
      } catch (...) {
#pragma omp critical
        error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);
  });
  for (std::size_t i = 0; i < out.ids.size(); ++i) {
    if (out.ids[i] < 0) out.distances[i] = std::numeric_limits<float>::infinity();
  }
  return out;
}

const float* PlaceIndex::descriptorData() const {
  if (const faiss::IndexFlat* flat = flatOf(*index_)) return flat->get_xb();
  return raw_.data();
}

std::size_t PlaceIndex::indexBytes() const {
  faiss::VectorIOWriter writer;
  faissCall("measuring index '" + settings_.factory + "'",
            [&] { faiss::write_index(index_.get(), &writer); });
  return writer.data.size();
}

}  // namespace lcpr
