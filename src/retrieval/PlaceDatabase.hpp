#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/PlaceXY.hpp"
#include "core/TopK.hpp"
#include "retrieval/PlaceIndex.hpp"
#include "retrieval/PlaceMatch.hpp"
#include "retrieval/PlaceRecord.hpp"

namespace lcpr {

/// A database of places: descriptors (n x dim float32) in a PlaceIndex, one PlaceRecord per
/// entry, and the model/preprocessing settings that made the descriptors (a JSON object the
/// producer fills: checkpoint identity, variant, image size, range image size, ...), saved
/// together in one versioned, checksummed file (format in PlaceDatabase.cpp).
class PlaceDatabase {
 public:
  /// An empty database of dim-dimensional descriptors. Throws lcpr::Error for a bad factory or
  /// settings that are not a JSON object.
  explicit PlaceDatabase(int dim = 256, PlaceIndexSettings index = {},
                         nlohmann::json model_settings = nlohmann::json::object());

  /// Appends records.size() entries; `descriptors` is records.size() x dim. The first add trains
  /// an index that needs it. Throws lcpr::Error for a bad token, position or descriptor value.
  void add(const float* descriptors, const std::vector<PlaceRecord>& records);

  std::size_t size() const { return records_.size(); }
  int dim() const { return index_.dim(); }
  const PlaceRecord& record(std::size_t id) const { return records_.at(id); }
  const std::vector<PlaceRecord>& records() const { return records_; }
  /// Positions of every entry, by id (what the metrics take).
  std::vector<PlaceXY> positions() const;
  const PlaceIndex& index() const { return index_; }
  /// The descriptors as added, size() x dim.
  const float* descriptors() const { return index_.descriptorData(); }
  const nlohmann::json& modelSettings() const { return model_settings_; }
  void setModelSettings(nlohmann::json settings);

  /// Search-time knobs (see PlaceIndex::setSearchParameters); saved with the file.
  void setSearchParameters(int hnsw_ef_search, int ivf_nprobe) {
    index_.setSearchParameters(hnsw_ef_search, ivf_nprobe);
  }

  /// The k nearest entries of each of n query descriptors (n x dim), ids and squared L2 distances.
  TopK search(const float* queries, std::size_t n, std::size_t k) const {
    return index_.search(queries, n, k);
  }
  /// The k nearest places of one descriptor, nearest first (fewer if the database is smaller).
  std::vector<PlaceMatch> query(const float* descriptor, std::size_t k) const;
  /// The k nearest places of each of n descriptors.
  std::vector<std::vector<PlaceMatch>> query(const float* descriptors, std::size_t n, std::size_t k) const;

  /// Writes the database file atomically. Throws lcpr::Error (the index family must be savable,
  /// see PlaceIndexState).
  void save(const std::filesystem::path& path) const;
  /// The file's bytes, as save() writes them.
  std::vector<std::uint8_t> serialize() const;
  /// Reads a database file. Every problem (missing, not a database, other version, truncated,
  /// corrupt, inconsistent) is an lcpr::Error naming the file.
  static PlaceDatabase load(const std::filesystem::path& path);
  /// The same from bytes in memory; `name` is used in messages.
  static PlaceDatabase parse(const std::uint8_t* bytes, std::size_t size, const std::string& name);

  /// Rewrites both checksums of a database image in place (for tests and fuzzers that craft
  /// files which are consistent byte-wise but wrong inside). Throws lcpr::Error if too short.
  static void resealChecksums(std::vector<std::uint8_t>& bytes);

  static constexpr std::uint32_t kFormatVersion = 1;

 private:
  PlaceDatabase(PlaceIndex index, std::vector<PlaceRecord> records, nlohmann::json model_settings);
  static PlaceMatch makeMatch(const TopK& r, std::size_t q, std::size_t j,
                              const std::vector<PlaceRecord>& records);

  PlaceIndex index_;
  std::vector<PlaceRecord> records_;
  nlohmann::json model_settings_;
};

}  // namespace lcpr
