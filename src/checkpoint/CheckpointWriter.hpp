#pragma once
// Writes checkpoints in the zip format of torch.save (PyTorch >= 1.6), which Python's torch.load
// reads: <archive>/data.pkl (our Pickler's protocol-2 pickle), <archive>/data/<key> per storage
// (raw little-endian bytes) and <archive>/version. The zip itself is written by LibTorch's
// caffe2::serialize::PyTorchStreamWriter, the very writer behind Python's torch.save (64-byte
// aligned stored records, CRC-32, zip64 when needed).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "checkpoint/PyValue.hpp"
#include "data/FileBytes.hpp"

namespace lcpr {

class CheckpointWriter {
 public:
  /// The bytes torch.save(root, f) would write. Throws lcpr::Error for values a checkpoint cannot
  /// hold (see Pickler).
  static std::vector<std::uint8_t> serialize(const PyValue& root);
  /// The same bytes, passed to `sink` piece by piece as the archive is written (each storage's
  /// bytes straight from its tensor, no copy of the whole archive). Throws as serialize.
  static void serializeTo(const PyValue& root, const ByteSink& sink);
  /// Writes `root` to `path` atomically (temporary file beside it, fsync, rename): a crash or a
  /// full disk leaves the previous file intact. Throws lcpr::Error naming the file.
  static void write(const std::filesystem::path& path, const PyValue& root);
  /// The same checkpoint to each of `paths` in one pass (writeFilesAtomic): a value that cannot be
  /// written or a failed write leaves every file as it was.
  static void write(const std::vector<std::filesystem::path>& paths, const PyValue& root);
};

}  // namespace lcpr
