#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "retrieval/PlaceIndex.hpp"

namespace lcpr {

/// The state of a PlaceIndex beyond its descriptors, in lcpr's own validated format, for the
/// place database file.
///
/// Why not faiss::write_index / read_index: a database file may come from anyone, and
/// FAISS's reader trusts its input: every vector is resized to the size the bytes declare (up to
/// 2^40 elements) before anything is read, and an HNSW graph or inverted list with an id out of
/// range is accepted as it is and read out of bounds at search time. So lcpr stores only what it
/// can check, for the families it supports, and rebuilds the FAISS objects itself:
/// - Flat: nothing (the descriptors are the index).
/// - HNSW<M>[,Flat]: the level of every entry and the neighbour table; the descriptors refill the
///   storage. Checked: levels within what M allows, the table's size from the levels, every
///   neighbour an entry that exists on that level, the entry point on the top level. Loading is
///   then a copy, not a rebuild.
/// - IVF<nlist>,Flat and IVF<nlist>,PQ<M>[x<nbits>]: the trained coarse centroids (and PQ
///   codebooks), and every inverted list's ids and codes, so the loaded index is the saved one
///   exactly. Checked: sizes against the bytes, each id present exactly once, finite centroids.
/// The factory description itself is parsed and bounded by lcpr before FAISS sees it (so a forged
/// "IVF999999999,Flat" cannot make FAISS allocate a billion lists).
class PlaceIndexState {
 public:
  /// The state of `index`. Throws lcpr::Error if its family cannot be saved.
  static std::vector<std::uint8_t> encode(const PlaceIndex& index);

  /// Rebuilds an index from settings (settings.factory must be a savable family), n x dim
  /// descriptors (bit-exact, as saved) and the state bytes. Throws lcpr::Error naming `where`
  /// for anything inconsistent.
  static PlaceIndex decode(int dim, const PlaceIndexSettings& settings, const float* descriptors,
                           std::size_t n, const std::uint8_t* state, std::size_t size,
                           const std::string& where);

  /// Throws lcpr::Error unless `factory` is one of the savable families with sane numbers for dim.
  static void checkSavableFactory(const std::string& factory, int dim);
};

}  // namespace lcpr
