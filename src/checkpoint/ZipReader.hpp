#pragma once
// A zip archive held in memory, read defensively: the container of torch.save files (>= 1.6).
//
// Why our own and not caffe2::serialize::PyTorchStreamReader (which libtorch_cpu exports): the
// archive comes from strangers, and that reader allocates whatever size the archive declares,
// reports corruption through c10 asserts, and is not built with our sanitizers, so fuzzing could
// not see into it. This reader checks every offset and size against the file before it touches
// or allocates anything, rejects duplicate names, encrypted and multi-disk archives, verifies each
// entry's CRC-32 (zlib), and supports what torch.save writes: stored (uncompressed) entries, and
// zip64 records when an archive exceeds 4 GiB. Compressed entries are refused: torch.save never
// writes them, and a stored entry's size is bounded by the file, so nothing declared can make the
// reader allocate more than the file holds.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace lcpr {

class ZipReader {
 public:
  struct Entry {
    std::string name;
    std::uint16_t method = 0;           ///< 0 stored; anything else is refused when the entry is read
    std::uint64_t compressed_size = 0;  ///< bytes in the file
    std::uint64_t size = 0;             ///< bytes when extracted
    std::uint32_t crc32 = 0;
    std::uint64_t data_offset = 0;  ///< where its bytes start in the file
  };

  /// Parses the central directory of the archive in `data` (which must outlive the reader).
  /// `source` names the file in errors. Throws lcpr::Error if it is not a sound zip archive.
  ZipReader(const std::uint8_t* data, std::size_t size, std::string source);

  /// True if the bytes start like a zip archive (a local file header).
  static bool looksLikeZip(const std::uint8_t* data, std::size_t size);

  /// Entries in central-directory order.
  const std::vector<Entry>& entries() const { return entries_; }
  /// The entry of that exact name, or nullptr.
  const Entry* find(std::string_view name) const;
  /// Throws lcpr::Error unless the entry is stored (uncompressed), so that its size is bounded
  /// by the file. Call it before allocating e.size bytes: a compressed entry may declare anything.
  void requireStored(const Entry& e) const;
  /// Writes the entry's e.size bytes to dst and checks its CRC-32. Throws lcpr::Error (also for a
  /// compressed entry).
  void extract(const Entry& e, void* dst) const;
  std::vector<std::uint8_t> read(const Entry& e) const;

 private:
  void readDirectory(std::uint64_t cd_offset, std::uint64_t cd_size, std::uint64_t count);
  void locateData(Entry& e, std::uint64_t local_offset) const;

  const std::uint8_t* data_;
  std::size_t size_;
  std::string source_;
  std::vector<Entry> entries_;
};

}  // namespace lcpr
