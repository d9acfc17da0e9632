#include "checkpoint/ZipReader.hpp"

#include <zlib.h>

#include <algorithm>
#include <climits>
#include <cstring>
#include <unordered_set>

#include "core/Error.hpp"

namespace lcpr {
namespace {

constexpr std::uint32_t kLocalSig = 0x04034b50, kCentralSig = 0x02014b50, kEndSig = 0x06054b50,
                        kEnd64Sig = 0x06064b50, kLocator64Sig = 0x07064b50;
constexpr std::size_t kLocalSize = 30, kCentralSize = 46, kEndSize = 22, kLocatorSize = 20, kEnd64Size = 56;

// Little-endian field reader over [p, p + n) that never reads outside it.
class Fields {
 public:
  Fields(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
  std::uint64_t le(std::size_t off, std::size_t width) const {
    if (off > n_ || width > n_ - off) throw Error("truncated record");
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < width; ++i) v |= std::uint64_t{p_[off + i]} << (8 * i);
    return v;
  }
  std::uint16_t u16(std::size_t off) const { return static_cast<std::uint16_t>(le(off, 2)); }
  std::uint32_t u32(std::size_t off) const { return static_cast<std::uint32_t>(le(off, 4)); }
  std::uint64_t u64(std::size_t off) const { return le(off, 8); }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
};

bool inFile(std::uint64_t off, std::uint64_t len, std::size_t size) {
  return off <= size && len <= size - off;
}

std::uint32_t crcOf(const std::uint8_t* p, std::uint64_t n) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (n > 0) {
    const uInt chunk = static_cast<uInt>(std::min<std::uint64_t>(n, UINT_MAX / 2));
    crc = crc32(crc, p, chunk);
    p += chunk;
    n -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

}  // namespace

bool ZipReader::looksLikeZip(const std::uint8_t* data, std::size_t size) {
  return size >= 4 && Fields(data, size).u32(0) == kLocalSig;
}

ZipReader::ZipReader(const std::uint8_t* data, std::size_t size, std::string source)
    : data_(data), size_(size), source_(std::move(source)) {
  try {
    if (size_ < kEndSize) throw Error("too short for a zip archive (" + std::to_string(size_) + " bytes)");
    // The end-of-central-directory record: the last one within 64 KiB (its comment) of the end.
    std::size_t end = size_ - kEndSize;
    const std::size_t lowest = size_ - kEndSize > 0xffff ? size_ - kEndSize - 0xffff : 0;
    while (Fields(data_ + end, kEndSize).u32(0) != kEndSig) {
      if (end == lowest) throw Error("no end-of-central-directory record (truncated or not a zip archive)");
      --end;
    }
    const Fields eocd(data_ + end, kEndSize);
    if (eocd.u16(4) != 0 || eocd.u16(6) != 0 || eocd.u16(8) != eocd.u16(10))
      throw Error("multi-disk zip archives are not supported");
    std::uint64_t count = eocd.u16(10), cd_size = eocd.u32(12), cd_offset = eocd.u32(16);
    if (count == 0xffff || cd_size == 0xffffffff || cd_offset == 0xffffffff) {
      if (end < kLocatorSize) throw Error("zip64 archive without its locator");
      const Fields loc(data_ + end - kLocatorSize, kLocatorSize);
      if (loc.u32(0) != kLocator64Sig) throw Error("zip64 archive without its locator");
      const std::uint64_t off64 = loc.u64(8);
      if (!inFile(off64, kEnd64Size, size_)) throw Error("zip64 end record outside the file");
      const Fields e64(data_ + off64, kEnd64Size);
      if (e64.u32(0) != kEnd64Sig) throw Error("bad zip64 end record signature");
      count = e64.u64(32);
      cd_size = e64.u64(40);
      cd_offset = e64.u64(48);
    }
    readDirectory(cd_offset, cd_size, count);
  } catch (const Error& e) {
    throw Error::at(source_, std::string("corrupt zip archive: ") + e.what());
  }
}

void ZipReader::readDirectory(std::uint64_t cd_offset, std::uint64_t cd_size, std::uint64_t count) {
  if (!inFile(cd_offset, cd_size, size_)) throw Error("central directory outside the file");
  if (count > cd_size / kCentralSize)
    throw Error("central directory of " + std::to_string(cd_size) + " bytes cannot hold " +
                std::to_string(count) + " entries");
  entries_.reserve(static_cast<std::size_t>(count));
  std::unordered_set<std::string> names;
  std::uint64_t pos = cd_offset;
  const std::uint64_t cd_end = cd_offset + cd_size;
  for (std::uint64_t i = 0; i < count; ++i) {
    const Fields c(data_ + pos, static_cast<std::size_t>(cd_end - pos));
    if (c.u32(0) != kCentralSig) throw Error("bad central directory entry signature");
    const std::uint16_t flags = c.u16(8), name_len = c.u16(28), extra_len = c.u16(30),
                        comment_len = c.u16(32);
    const std::uint64_t entry_len = kCentralSize + name_len + extra_len + comment_len;
    if (entry_len > cd_end - pos) throw Error("central directory entry runs past the directory");
    if (flags & 0x1) throw Error("encrypted zip entries are not supported");
    Entry e;
    e.method = c.u16(10);
    e.crc32 = c.u32(16);
    e.compressed_size = c.u32(20);
    e.size = c.u32(24);
    e.name.assign(reinterpret_cast<const char*>(data_ + pos + kCentralSize), name_len);
    std::uint64_t local = c.u32(42);
    // The zip64 extended-information extra field holds the fields set to 0xffffffff, in order.
    const Fields extra(data_ + pos + kCentralSize + name_len, extra_len);
    for (std::size_t x = 0; x + 4 <= extra_len;) {
      const std::uint16_t id = extra.u16(x), len = extra.u16(x + 2);
      if (id == 0x0001) {
        std::size_t f = x + 4;
        if (e.size == 0xffffffff) e.size = extra.u64(f), f += 8;
        if (e.compressed_size == 0xffffffff) e.compressed_size = extra.u64(f), f += 8;
        if (local == 0xffffffff) local = extra.u64(f), f += 8;
        if (f > x + 4 + len) throw Error("zip64 extra field too short");
      }
      x += 4 + std::size_t{len};
    }
    if (e.method == 0 && e.size != e.compressed_size)
      throw Error("stored entry '" + e.name + "' has two different sizes");
    locateData(e, local);
    if (!names.insert(e.name).second) throw Error("duplicate entry '" + e.name + "'");
    entries_.push_back(std::move(e));
    pos += entry_len;
  }
}

void ZipReader::locateData(Entry& e, std::uint64_t local_offset) const {
  if (!inFile(local_offset, kLocalSize, size_))
    throw Error("entry '" + e.name + "' has its header outside the file");
  const Fields l(data_ + local_offset, kLocalSize);
  if (l.u32(0) != kLocalSig) throw Error("entry '" + e.name + "' has a bad local header signature");
  const std::uint64_t data_offset = local_offset + kLocalSize + l.u16(26) + l.u16(28);
  if (!inFile(data_offset, e.compressed_size, size_))
    throw Error("entry '" + e.name + "' of " + std::to_string(e.compressed_size) +
                " bytes runs past the end of the " + std::to_string(size_) + "-byte file (truncated?)");
  e.data_offset = data_offset;
}

const ZipReader::Entry* ZipReader::find(std::string_view name) const {
  for (const Entry& e : entries_)
    if (e.name == name) return &e;
  return nullptr;
}

void ZipReader::requireStored(const Entry& e) const {
  if (e.method != 0)
    throw Error::at(source_, "zip entry '" + e.name + "': compressed (method " + std::to_string(e.method) +
                                 "): torch.save writes stored entries only; re-save the checkpoint with "
                                 "torch.save");
}

void ZipReader::extract(const Entry& e, void* dst) const {
  requireStored(e);  // a stored entry's size was checked against the file by locateData
  auto* out = static_cast<std::uint8_t*>(dst);
  try {
    if (e.size > 0) std::memcpy(out, data_ + e.data_offset, static_cast<std::size_t>(e.size));
    if (crcOf(out, e.size) != e.crc32) throw Error("CRC-32 mismatch (the file is corrupt)");
  } catch (const Error& err) {
    throw Error::at(source_, "zip entry '" + e.name + "': " + err.what());
  }
}

std::vector<std::uint8_t> ZipReader::read(const Entry& e) const {
  requireStored(e);  // before allocating what a compressed entry declares
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(e.size));
  extract(e, bytes.data());
  return bytes;
}

}  // namespace lcpr
