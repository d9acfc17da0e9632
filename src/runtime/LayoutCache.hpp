#pragma once
// The measured inference layouts of this machine (runtime/InferenceLayoutChoice.hpp), kept in a
// small JSON file so that each network, input size and CPU is timed once, not at every start.
// Torch-free: a file format and nothing else.
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>

namespace lcpr {

struct LayoutCache {
  /// One measurement: the layout chosen (InferenceLayout::name()) and what each candidate took.
  struct Entry {
    std::string layout;
    std::map<std::string, double>
        ms;  ///< milliseconds a forward, min over the timed forwards, by layout name
  };
  /// By key: the CPU (CpuFeatures::identity()), the network and the input (InferenceLayoutChoice).
  std::map<std::string, Entry> entries;

  /// The most entries a file may hold (a bound on hostile files; a machine needs a handful). A
  /// new measurement in a full file replaces its first entry (in key order).
  static constexpr std::size_t kMaxEntries = 1000;

  /// The file: $LCPR_CACHE_DIR/inference-layouts.json, else $XDG_CACHE_HOME/lcpr/..., else
  /// $HOME/.cache/lcpr/...; "" if none of the three is set.
  static std::filesystem::path defaultPath();

  /// Parses the file's text. Throws lcpr::Error naming `source` for anything but a version-1
  /// lcpr-layout-cache document: wrong types, a layout name that is no candidate, a time that is
  /// not a positive finite number, more than kMaxEntries entries, nesting deeper than 32.
  static LayoutCache fromJsonText(const std::string& text, const std::string& source);
  std::string toJsonText() const;

  /// The file at `path`; empty if there is none. Throws lcpr::Error naming the file (and saying
  /// that removing it makes lcpr measure again) if it is unreadable, larger than 1 MiB or corrupt.
  static LayoutCache read(const std::filesystem::path& path);
  /// Writes the file atomically, creating its folder.
  void write(const std::filesystem::path& path) const;
};

}  // namespace lcpr
