#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "data/JsonRow.hpp"

namespace lcpr {

/// Streams a nuScenes table: a JSON file holding one array of flat objects (rows). Parsed with
/// nlohmann::json's SAX interface through a chunked file iterator, so memory stays constant
/// whatever the file size (the v1.0-trainval sample_data.json has 2.6 M rows): only one row is
/// alive at a time. Throws lcpr::Error naming the file for a missing or unreadable file,
/// malformed JSON (with the byte offset), or a top level that is not an array of objects; the
/// callback's own errors propagate unchanged.
struct JsonTableReader {
  using RowCallback = std::function<void(const JsonRow&)>;

  /// Calls `on_row` for every row, in file order. `display_name` names the file in errors
  /// (e.g. "v1.0-trainval/sample_data.json"); empty: the path. Returns the number of rows.
  static std::size_t forEachRow(const std::filesystem::path& path, const RowCallback& on_row,
                                const std::string& display_name = "");

  /// The same over bytes in memory; `display_name` names them in errors.
  static std::size_t forEachRow(const std::uint8_t* data, std::size_t size, const RowCallback& on_row,
                                const std::string& display_name);

  /// "malformed JSON at byte offset N (line L, column C): <reason>" from nlohmann's position
  /// (bytes read, the offending byte included) and its exception text.
  static std::string malformedJson(std::size_t position, const std::string& what);
};

}  // namespace lcpr
