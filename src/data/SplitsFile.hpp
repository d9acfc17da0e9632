#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/PythonRandom.hpp"
#include "core/SplitCounts.hpp"
#include "core/SplitRole.hpp"
#include "core/SplitSettings.hpp"
#include "data/NuScenesDataset.hpp"

namespace lcpr {

/// The splits of one location as `lcpr prepare` writes them and training / evaluation read them.
/// A JSON file:
///   {"format": "lcpr-splits", "format_version": 2, "location": ..., "dataroot": ..., "versions": [...],
///    "settings": {...SplitSettings...}, "counts": {...SplitCounts...}, "checksum": "fnv1a64:...",
///    "samples": [{"token", "x", "y", "timestamp", "role", ["dropped_from"]}, ...]}
/// The checksum is FNV-1a 64 of the file's canonical text without its checksum line: an edited or
/// damaged file is refused on read (README "Preparing splits").
/// `samples` holds every keyframe of the location in walk order; role is "database", "train",
/// "val", "test" or "dropped" (then "dropped_from" says which query set it left).
struct SplitsFile {
  struct Entry {
    std::string token;           ///< sample token
    double x = 0.0;              ///< LIDAR_TOP ego position, global frame, metres
    double y = 0.0;              ///< LIDAR_TOP ego position, global frame, metres
    std::int64_t timestamp = 0;  ///< microseconds since the epoch
    SplitRole role = SplitRole::Test;
    SplitRole dropped_from = SplitRole::Test;  ///< only meaningful when role == Dropped
  };

  static constexpr int kFormatVersion = 2;

  std::string location;               ///< e.g. "boston-seaport"
  std::string dataroot;               ///< the dataroot the samples came from (informative)
  std::vector<std::string> versions;  ///< the table folders read, in order
  SplitSettings settings;             ///< the protocol settings used
  SplitCounts counts;                 ///< the sizes of the splits (checked against `samples` on read)
  std::vector<Entry> samples;         ///< every keyframe of the location, in walk order

  /// Runs SplitProtocol on the samples of `location` in `dataset` (in its order), continuing the
  /// reference draw in `draws` if given (SplitProtocol::run). Throws lcpr::Error naming the
  /// dataroot and the locations present if there is none at `location`.
  static SplitsFile make(const NuScenesDataset& dataset, const std::string& location,
                         const SplitSettings& settings, PythonRandom* draws = nullptr);

  /// Checks the file against the dataset it is used with: every keyframe of `location` in
  /// `dataset` is in the file and every entry is a keyframe there, with the same position and
  /// time. Throws lcpr::Error naming `file` and the first sample that differs (a file prepared
  /// from another dataroot, or a dataroot changed since).
  void checkAgainst(const NuScenesDataset& dataset, const std::string& file) const;

  /// The counts of the roles of `samples` (what `counts` must equal).
  SplitCounts countRoles() const;
  /// Indices into `samples` of the entries with `role`, in order.
  std::vector<std::size_t> indicesOf(SplitRole role) const;

  /// Writes the file atomically. Throws lcpr::Error.
  void write(const std::filesystem::path& path) const;
  /// Reads and validates a file: a missing file, malformed JSON (byte offset), another format or
  /// format version, a missing or mistyped field, an unknown role, a duplicate token, a non-finite
  /// or impossible position or time, counts that disagree with the entries, or a checksum that
  /// does not match the content are errors naming the file.
  static SplitsFile read(const std::filesystem::path& path);
  /// The same over the bytes of a file in memory; `name` names it in errors.
  static SplitsFile parse(const std::uint8_t* data, std::size_t size, const std::string& name);
};

}  // namespace lcpr
