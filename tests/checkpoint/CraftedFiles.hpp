#pragma once
// Hand-built checkpoint bytes for the tests: stored zip archives whose every field a test can
// forge, torch.save-style archives around a given pickle, and pickle opcode pieces.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace lcpr::test::crafted {

using Bytes = std::string;

/// Appends v as n little-endian bytes.
void putLe(Bytes& b, std::uint64_t v, int n);
/// Overwrites n bytes at `at` with v, little-endian.
void patchLe(Bytes& b, std::size_t at, std::uint64_t v, int n);

/// A stored zip archive and where its records are.
struct Zip {
  Bytes bytes;
  std::vector<std::size_t> central;  ///< offset of each central directory entry
  std::size_t eocd = 0;              ///< offset of the end-of-central-directory record
};
Zip makeZip(const std::vector<std::pair<std::string, Bytes>>& entries);
/// archive/data.pkl = pickle, archive/data/<key> = bytes, archive/version.
Bytes torchZip(const Bytes& pickle, const std::vector<std::pair<std::string, Bytes>>& storages = {});

/// PROTO 2.
inline const Bytes kProto("\x80\x02", 2);
Bytes unicode(const std::string& s);  ///< BINUNICODE
Bytes int1(int v);                    ///< BININT1
Bytes intJ(std::int64_t v);           ///< BININT
Bytes long1(std::int64_t v);          ///< LONG1 of 8 bytes
/// _rebuild_tensor_v2(('storage', torch.FloatStorage, '0', 'cpu', numel), offset, size, stride,
/// False, OrderedDict()): each argument is the pickle of that value.
Bytes tensorPickle(const Bytes& numel, const Bytes& offset, const Bytes& size, const Bytes& stride);

}  // namespace lcpr::test::crafted
