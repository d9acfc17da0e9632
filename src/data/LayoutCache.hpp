#pragma once
// The measured layouts of this machine, kept in a small JSON file so that each network, input size
// and CPU is timed once, not at every start: the inference layouts (runtime/InferenceLayoutChoice.hpp)
// in one file, the training step's layouts (train/TrainingLayoutChoice.hpp) in another. Torch-free:
// a file format and nothing else; what the names mean belongs to the caller (LayoutCacheKind).
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>

namespace lcpr {

/// What one cache file holds: its name, what its entries choose, and which names are candidates.
struct LayoutCacheKind {
  const char* file_name;                          ///< "inference-layouts.json"
  const char* what;                               ///< "inference layout", for errors
  bool (*is_candidate)(const std::string& name);  ///< a name a file may choose or time
};

struct LayoutCache {
  /// One measurement: the layout chosen and what each candidate took.
  struct Entry {
    std::string layout;
    std::map<std::string, double>
        ms;  ///< milliseconds a forward (or a step), min over the timed ones, by name
  };
  /// By key: the CPU (CpuFeatures::identity()), the network and the input.
  std::map<std::string, Entry> entries;

  /// The most entries a file may hold (a bound on hostile files; a machine needs a handful).
  static constexpr std::size_t kMaxEntries = 1000;

  /// Sets the entry of `key`. A new key in a full cache replaces its first entry (in key order).
  void add(const std::string& key, Entry entry);

  /// The file of `kind`: $LCPR_CACHE_DIR/<file_name>, else $XDG_CACHE_HOME/lcpr/..., else
  /// $HOME/.cache/lcpr/...; "" if none of the three is set.
  static std::filesystem::path defaultPath(const LayoutCacheKind& kind);

  /// Parses the file's text. Throws lcpr::Error naming `source` for anything but a version-1
  /// lcpr-layout-cache document: wrong types, a layout name that is no candidate of `kind`, a time
  /// that is not a positive finite number, more than kMaxEntries entries, nesting deeper than 32.
  static LayoutCache fromJsonText(const std::string& text, const std::string& source,
                                  const LayoutCacheKind& kind);
  std::string toJsonText() const;

  /// The file at `path`; empty if there is none. Throws lcpr::Error naming the file (and saying
  /// that removing it makes lcpr measure again) if it is unreadable, larger than 1 MiB or corrupt.
  static LayoutCache read(const std::filesystem::path& path, const LayoutCacheKind& kind);
  /// Writes the file atomically, creating its folder.
  void write(const std::filesystem::path& path) const;
};

}  // namespace lcpr
