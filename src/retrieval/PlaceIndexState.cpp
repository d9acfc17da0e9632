#include "retrieval/PlaceIndexState.hpp"

#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <faiss/IndexIVF.h>
#include <faiss/IndexIVFFlat.h>
#include <faiss/IndexIVFPQ.h>
#include <faiss/index_factory.h>

#include <cmath>
#include <regex>

#include "core/Error.hpp"
#include "retrieval/ByteReader.hpp"
#include "retrieval/ByteWriter.hpp"
#include "retrieval/FastFlatL2.hpp"

namespace lcpr {
namespace {

enum : std::uint32_t { kTagFlat = 1, kTagHnsw = 2, kTagIvf = 3 };
enum : std::uint32_t { kIvfFlat = 0, kIvfPq = 1 };

/// A savable factory description, parsed and bounded by us.
struct FactorySpec {
  std::uint32_t tag = kTagFlat;
  int hnsw_m = 0;
  std::size_t nlist = 0;
  std::uint32_t ivf_codes = kIvfFlat;
  int pq_m = 0;
  int pq_nbits = 8;
};

FactorySpec parseFactory(const std::string& factory, int dim) {
  static const std::regex flat("Flat"), hnsw("HNSW([0-9]{1,4})(,Flat)?"), ivf_flat("IVF([0-9]{1,9}),Flat"),
      ivf_pq("IVF([0-9]{1,9}),PQ([0-9]{1,4})(x([0-9]{1,2}))?");
  const std::string where = "index factory '" + factory + "'";
  FactorySpec s;
  std::smatch m;
  if (std::regex_match(factory, flat)) return s;
  if (std::regex_match(factory, m, hnsw)) {
    s.tag = kTagHnsw;
    s.hnsw_m = std::stoi(m[1]);
    if (s.hnsw_m < 2 || s.hnsw_m > 256) throw Error::at(where, "HNSW M must be in 2..256");
    return s;
  }
  const bool is_pq = std::regex_match(factory, m, ivf_pq);
  if (is_pq || std::regex_match(factory, m, ivf_flat)) {
    s.tag = kTagIvf;
    s.nlist = std::stoul(m[1]);
    if (s.nlist < 1 || s.nlist > (std::size_t{1} << 24)) throw Error::at(where, "nlist must be in 1..2^24");
    if (is_pq) {
      s.ivf_codes = kIvfPq;
      s.pq_m = std::stoi(m[2]);
      s.pq_nbits = m[4].matched ? std::stoi(m[4]) : 8;
      if (s.pq_m < 1 || dim % s.pq_m != 0) {
        throw Error::at(where, "PQ M must divide the dimension " + std::to_string(dim));
      }
      if (s.pq_nbits < 1 || s.pq_nbits > 16) throw Error::at(where, "PQ bits must be in 1..16");
    }
    return s;
  }
  throw Error::at(where,
                  "cannot be saved in a place database (savable: Flat, HNSW<M>[,Flat], IVF<n>,Flat, "
                  "IVF<n>,PQ<M>[x<bits>])");
}

std::unique_ptr<faiss::Index> makeIndex(int dim, const std::string& factory, const std::string& where) {
  try {
    return std::unique_ptr<faiss::Index>(faiss::index_factory(dim, factory.c_str(), faiss::METRIC_L2));
  } catch (const std::exception& e) {
    throw Error::at(where, std::string("index factory: ") + e.what());
  }
}

void checkFiniteArray(const std::vector<float>& v, ByteReader& in, const char* what) {
  for (float x : v) {
    if (!std::isfinite(x)) in.fail(std::string(what) + " holds a non-finite value");
  }
}

// ---- HNSW ----------------------------------------------------------------------------------

void encodeHnsw(const faiss::IndexHNSW& index, ByteWriter& out) {
  const faiss::HNSW& h = index.hnsw;
  out.put<std::int32_t>(h.nb_neighbors(1));
  out.put<std::int32_t>(h.entry_point);
  out.put<std::int32_t>(h.max_level);
  out.putArray(h.levels.data(), h.levels.size());
  out.put<std::uint64_t>(h.neighbors.size());
  out.putArray(h.neighbors.data(), h.neighbors.size());
}

/// Checks the graph so that FAISS's search and add can only ever read inside it.
void validateHnsw(const faiss::HNSW& h, std::size_t n, ByteReader& in) {
  const int top = static_cast<int>(h.cum_nneighbor_per_level.size()) - 1;  // most levels M allows
  int highest = 0;
  for (int l : h.levels) {
    if (l < 1 || l > top) in.fail("HNSW level " + std::to_string(l) + " outside 1.." + std::to_string(top));
    highest = std::max(highest, l);
  }
  const std::int64_t count = static_cast<std::int64_t>(n);
  for (std::size_t u = 0; u < n; ++u) {
    for (int level = 0; level < h.levels[u]; ++level) {
      std::size_t begin, end;
      h.neighbor_range(static_cast<faiss::Index::idx_t>(u), level, &begin, &end);
      for (std::size_t j = begin; j < end; ++j) {
        const int v = h.neighbors[j];
        if (v == -1) continue;
        if (v < -1 || v >= count || h.levels[static_cast<std::size_t>(v)] <= level) {
          in.fail("HNSW neighbour " + std::to_string(v) + " of entry " + std::to_string(u) + " at level " +
                  std::to_string(level) + " does not exist there");
        }
      }
    }
  }
  if (n == 0) {
    if (h.entry_point != -1 || h.max_level != -1) in.fail("HNSW entry point of an empty graph");
    return;
  }
  if (h.max_level != highest - 1 || h.entry_point < 0 || h.entry_point >= count ||
      h.levels[static_cast<std::size_t>(h.entry_point)] != highest) {
    in.fail("HNSW entry point " + std::to_string(h.entry_point) + " / top level " +
            std::to_string(h.max_level) + " inconsistent with the levels");
  }
}

std::unique_ptr<faiss::Index> decodeHnsw(int dim, const FactorySpec& spec, const std::string& factory,
                                         const float* x, std::size_t n, ByteReader& in,
                                         const std::string& where) {
  const auto m = in.get<std::int32_t>("HNSW M");
  if (m != spec.hnsw_m)
    in.fail("HNSW M " + std::to_string(m) + " differs from the factory's " + std::to_string(spec.hnsw_m));
  const auto entry = in.get<std::int32_t>("HNSW entry point");
  const auto max_level = in.get<std::int32_t>("HNSW max level");
  std::vector<int> levels = in.getArray<std::int32_t>(n, "HNSW levels");
  auto index = makeIndex(dim, factory, where);
  auto* hnsw = dynamic_cast<faiss::IndexHNSWFlat*>(index.get());
  if (!hnsw) in.fail("factory '" + factory + "' is not an HNSW index");
  faiss::HNSW& h = hnsw->hnsw;
  h.levels = std::move(levels);
  const int top = static_cast<int>(h.cum_nneighbor_per_level.size()) - 1;
  h.offsets.assign(1, 0);
  h.offsets.reserve(n + 1);
  for (int l : h.levels) {
    if (l < 1 || l > top) in.fail("HNSW level " + std::to_string(l) + " outside 1.." + std::to_string(top));
    h.offsets.push_back(h.offsets.back() + static_cast<std::size_t>(h.cum_nb_neighbors(l)));
  }
  const auto total = in.get<std::uint64_t>("HNSW neighbour count");
  if (total != h.offsets.back()) {
    in.fail("HNSW neighbour table has " + std::to_string(total) + " entries, the levels need " +
            std::to_string(h.offsets.back()));
  }
  h.neighbors = in.getArray<std::int32_t>(total, "HNSW neighbours");
  h.entry_point = entry;
  h.max_level = max_level;
  validateHnsw(h, n, in);
  useFastStorage(*hnsw);
  hnsw->storage->add(static_cast<faiss::Index::idx_t>(n), x);
  hnsw->ntotal = static_cast<faiss::Index::idx_t>(n);
  return index;
}

// ---- IVF -----------------------------------------------------------------------------------

void encodeIvf(const faiss::IndexIVF& ivf, ByteWriter& out) {
  const auto* quantizer = dynamic_cast<const faiss::IndexFlat*>(ivf.quantizer);
  if (!quantizer || quantizer->ntotal != static_cast<faiss::Index::idx_t>(ivf.nlist)) {
    throw Error::at("IVF index", "its coarse quantizer is not a trained flat index");
  }
  out.put<std::uint64_t>(ivf.nlist);
  out.put<std::uint64_t>(ivf.code_size);
  out.putArray(quantizer->get_xb(), ivf.nlist * static_cast<std::size_t>(ivf.d));
  if (const auto* pq = dynamic_cast<const faiss::IndexIVFPQ*>(&ivf)) {
    out.put<std::uint32_t>(kIvfPq);
    out.put<std::uint64_t>(pq->pq.M);
    out.put<std::uint64_t>(pq->pq.nbits);
    out.putArray(pq->pq.centroids.data(), pq->pq.centroids.size());
  } else if (dynamic_cast<const faiss::IndexIVFFlat*>(&ivf)) {
    out.put<std::uint32_t>(kIvfFlat);
  } else {
    throw Error::at("IVF index", "only IVF-Flat and IVF-PQ can be saved");
  }
  for (std::size_t l = 0; l < ivf.nlist; ++l) {
    const std::size_t size = ivf.invlists->list_size(l);
    out.put<std::uint64_t>(size);
    faiss::InvertedLists::ScopedIds ids(ivf.invlists, l);
    faiss::InvertedLists::ScopedCodes codes(ivf.invlists, l);
    out.putArray(ids.get(), size);
    out.putArray(codes.get(), size * ivf.code_size);
  }
}

std::unique_ptr<faiss::Index> decodeIvf(int dim, const FactorySpec& spec, const std::string& factory,
                                        std::size_t n, ByteReader& in, const std::string& where) {
  const auto nlist = in.get<std::uint64_t>("IVF nlist");
  const auto code_size = in.get<std::uint64_t>("IVF code size");
  if (nlist != spec.nlist) in.fail("IVF nlist " + std::to_string(nlist) + " differs from the factory's");
  // Read (and so bound) the trained tables before FAISS allocates anything.
  const std::vector<float> centroids =
      in.getArray<float>(nlist * static_cast<std::uint64_t>(dim), "IVF centroids");
  checkFiniteArray(centroids, in, "IVF centroids");
  const auto codes_kind = in.get<std::uint32_t>("IVF code kind");
  if (codes_kind != spec.ivf_codes) in.fail("IVF code kind differs from the factory's");
  std::vector<float> pq_centroids;
  if (codes_kind == kIvfPq) {
    const auto m = in.get<std::uint64_t>("PQ M");
    const auto nbits = in.get<std::uint64_t>("PQ bits");
    if (m != static_cast<std::uint64_t>(spec.pq_m) || nbits != static_cast<std::uint64_t>(spec.pq_nbits)) {
      in.fail("PQ shape differs from the factory's");
    }
    pq_centroids =
        in.getArray<float>((std::uint64_t{1} << nbits) * static_cast<std::uint64_t>(dim), "PQ centroids");
    checkFiniteArray(pq_centroids, in, "PQ centroids");
  }
  auto index = makeIndex(dim, factory, where);
  auto* ivf = dynamic_cast<faiss::IndexIVF*>(index.get());
  if (!ivf || ivf->nlist != nlist || ivf->code_size != code_size)
    in.fail("IVF code size differs from the factory's");
  ivf->quantizer->add(static_cast<faiss::Index::idx_t>(nlist), centroids.data());
  if (auto* pq = dynamic_cast<faiss::IndexIVFPQ*>(ivf)) {
    pq->pq.centroids = std::move(pq_centroids);
    pq->is_trained = true;
    pq->precompute_table();
  }
  ivf->is_trained = true;
  std::vector<std::uint8_t> seen(n, 0);
  std::size_t total = 0;
  for (std::size_t l = 0; l < nlist; ++l) {
    const auto size = in.get<std::uint64_t>("IVF list size");
    if (size > n - total) in.fail("IVF lists hold more entries than the database");
    const std::vector<faiss::Index::idx_t> ids = in.getArray<faiss::Index::idx_t>(size, "IVF list ids");
    for (faiss::Index::idx_t id : ids) {
      if (id < 0 || static_cast<std::uint64_t>(id) >= n || seen[static_cast<std::size_t>(id)]) {
        in.fail("IVF list " + std::to_string(l) + " holds id " + std::to_string(id) +
                " twice or out of range");
      }
      seen[static_cast<std::size_t>(id)] = 1;
    }
    const std::uint8_t* codes = in.getBytes(size * code_size, "IVF list codes");
    if (size > 0) ivf->invlists->add_entries(l, size, ids.data(), codes);
    total += size;
  }
  if (total != n)
    in.fail("IVF lists hold " + std::to_string(total) + " entries, the database " + std::to_string(n));
  ivf->ntotal = static_cast<faiss::Index::idx_t>(n);
  return index;
}

}  // namespace

void PlaceIndexState::checkSavableFactory(const std::string& factory, int dim) {
  parseFactory(factory, dim);
}

std::vector<std::uint8_t> PlaceIndexState::encode(const PlaceIndex& index) {
  const FactorySpec spec = parseFactory(index.settings().factory, index.dim());
  ByteWriter out;
  out.put<std::uint32_t>(spec.tag);
  const faiss::Index& f = index.faissIndex();
  if (spec.tag == kTagHnsw) {
    const auto* hnsw = dynamic_cast<const faiss::IndexHNSWFlat*>(&f);
    if (!hnsw) throw Error::at("index '" + index.settings().factory + "'", "is not an HNSW index");
    encodeHnsw(*hnsw, out);
  } else if (spec.tag == kTagIvf) {
    const auto* ivf = dynamic_cast<const faiss::IndexIVF*>(&f);
    if (!ivf) throw Error::at("index '" + index.settings().factory + "'", "is not an IVF index");
    if (!ivf->is_trained) throw Error::at("index '" + index.settings().factory + "'", "is not trained");
    encodeIvf(*ivf, out);
  }
  return std::move(out.bytes());
}

PlaceIndex PlaceIndexState::decode(int dim, const PlaceIndexSettings& settings, const float* descriptors,
                                   std::size_t n, const std::uint8_t* state, std::size_t size,
                                   const std::string& where) {
  FactorySpec spec;
  try {
    spec = parseFactory(settings.factory, dim);
  } catch (const Error& e) {
    throw Error::at(where, e.what());
  }
  ByteReader in(state, size, where + ": index state");
  const auto tag = in.get<std::uint32_t>("index kind");
  if (tag != spec.tag)
    in.fail("index kind " + std::to_string(tag) + " does not match '" + settings.factory + "'");
  if (tag == kTagFlat) {
    in.expectEnd("flat index state");
    PlaceIndex index(dim, settings);
    index.add(descriptors, n);
    return index;
  }
  std::unique_ptr<faiss::Index> f;
  std::vector<float> raw;
  if (tag == kTagHnsw) {
    f = decodeHnsw(dim, spec, settings.factory, descriptors, n, in, where);
    if (auto* h = dynamic_cast<faiss::IndexHNSW*>(f.get()))
      h->hnsw.efConstruction = settings.hnsw_ef_construction;
  } else {
    f = decodeIvf(dim, spec, settings.factory, n, in, where);
    raw.assign(descriptors, descriptors + n * static_cast<std::size_t>(dim));
  }
  in.expectEnd("index state");
  return PlaceIndex(std::move(f), settings, std::move(raw));
}

}  // namespace lcpr
