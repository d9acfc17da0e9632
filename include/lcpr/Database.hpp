#pragma once
// A database of visited places, searched for the nearest descriptors (torch-free, public): the
// same file and the same answers as `lcpr index` and `lcpr query`.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lcpr {

/// What is known of a place besides its descriptor.
struct Place {
  std::string token;           ///< a unique name (a nuScenes sample token, a frame id)
  double x = 0.0, y = 0.0;     ///< position in metres (any fixed map frame)
  std::int64_t timestamp = 0;  ///< microseconds (0 when unknown)
};

/// One answer of a search.
struct Match {
  std::size_t id = 0;     ///< the place's entry, in the order added
  float distance = 0.0f;  ///< squared L2 distance of the descriptors (0..4 for unit descriptors)
};

/// Descriptors with their places, searched exactly (brute force, as the evaluation does).
class Database {
 public:
  /// An empty database of `dim`-dimensional descriptors.
  explicit Database(int dim = 256);
  ~Database();
  Database(Database&&) noexcept;
  Database& operator=(Database&&) noexcept;

  /// Appends places.size() entries; `descriptors` holds places.size() x dim() floats, row after
  /// row. Throws lcpr::Error for a repeated or empty token, a non-finite position or descriptor.
  void add(const float* descriptors, const std::vector<Place>& places);
  /// One entry.
  void add(const std::vector<float>& descriptor, const Place& place);

  /// The k nearest entries of one descriptor (dim() floats), nearest first; fewer when the
  /// database holds fewer.
  std::vector<Match> search(const std::vector<float>& descriptor, std::size_t k) const;
  /// The same for n descriptors (n x dim() floats).
  std::vector<std::vector<Match>> search(const float* descriptors, std::size_t n, std::size_t k) const;

  std::size_t size() const;
  int dim() const;
  /// The place of entry `id` (throws lcpr::Error beyond size()).
  Place place(std::size_t id) const;
  /// The descriptor of entry `id`, as added.
  std::vector<float> descriptor(std::size_t id) const;

  /// Writes the database file (versioned and checksummed) atomically.
  void save(const std::string& path) const;
  /// Reads a database file of save() or `lcpr index`. Every problem is an lcpr::Error naming it.
  static Database load(const std::string& path);

 private:
  struct Impl;
  explicit Database(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lcpr
