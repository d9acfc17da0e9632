#pragma once
// Reads the files torch.save writes, in both of its container formats:
// - zip (PyTorch >= 1.6, the default): <archive>/data.pkl (the object pickle), <archive>/data/<key>
//   (one raw little-endian record per storage), <archive>/version;
// - legacy (_use_new_zipfile_serialization=False, and every file before 1.6): five things back to
//   back: the magic number pickle (0x1950a86a20f9469cfc6c), the protocol version pickle (1001),
//   a sys_info pickle, the object pickle, the storage-key list pickle, then per listed storage an
//   int64 element count and its raw bytes.
// Everything is read from memory with every size checked against the file before allocation;
// any fault is an lcpr::Error naming the file.
#include <cstdint>
#include <filesystem>
#include <string>

#include "checkpoint/PyValue.hpp"
#include "checkpoint/UnpickleLimits.hpp"

namespace lcpr {

class CheckpointReader {
 public:
  enum class Format { Zip, Legacy };

  struct Result {
    PyValue root;  ///< the object torch.save was given
    Format format = Format::Zip;
    std::string archive;       ///< zip: the archive folder name inside the file (e.g. "archive"); legacy: ""
    std::size_t storages = 0;  ///< storages the file holds
    std::uint64_t storage_bytes = 0;  ///< their total size in bytes
  };

  /// Reads a checkpoint file. Throws lcpr::Error naming the file and the problem.
  static Result read(const std::filesystem::path& path, const UnpickleLimits& limits = {});
  /// The same from bytes in memory; `source` names them in errors.
  static Result parse(const std::uint8_t* data, std::size_t size, const std::string& source,
                      const UnpickleLimits& limits = {});
  /// "zip" or "legacy".
  static const char* formatName(Format f);

 private:
  static Result parseZip(const std::uint8_t* data, std::size_t size, const std::string& source,
                         const UnpickleLimits& limits);
  static Result parseLegacy(const std::uint8_t* data, std::size_t size, const std::string& source,
                            const UnpickleLimits& limits);
};

}  // namespace lcpr
