#include "CraftedFiles.hpp"

#include <zlib.h>

namespace lcpr::test::crafted {

void putLe(Bytes& b, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b += static_cast<char>((v >> (8 * i)) & 0xff);
}

Zip makeZip(const std::vector<std::pair<std::string, Bytes>>& entries) {
  Zip z;
  std::vector<std::size_t> local;
  for (const auto& [name, data] : entries) {
    local.push_back(z.bytes.size());
    const auto crc = crc32(0, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size()));
    putLe(z.bytes, 0x04034b50, 4);
    putLe(z.bytes, 20, 2);
    putLe(z.bytes, 0, 2);
    putLe(z.bytes, 0, 2);
    putLe(z.bytes, 0, 4);
    putLe(z.bytes, crc, 4);
    putLe(z.bytes, data.size(), 4);
    putLe(z.bytes, data.size(), 4);
    putLe(z.bytes, name.size(), 2);
    putLe(z.bytes, 0, 2);
    z.bytes += name + data;
  }
  const std::size_t cd = z.bytes.size();
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const auto& [name, data] = entries[i];
    z.central.push_back(z.bytes.size());
    const auto crc = crc32(0, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size()));
    putLe(z.bytes, 0x02014b50, 4);
    putLe(z.bytes, 20, 2);
    putLe(z.bytes, 20, 2);
    putLe(z.bytes, 0, 2);  // flags
    putLe(z.bytes, 0, 2);  // method
    putLe(z.bytes, 0, 4);
    putLe(z.bytes, crc, 4);
    putLe(z.bytes, data.size(), 4);
    putLe(z.bytes, data.size(), 4);
    putLe(z.bytes, name.size(), 2);
    putLe(z.bytes, 0, 2);
    putLe(z.bytes, 0, 2);
    putLe(z.bytes, 0, 2);
    putLe(z.bytes, 0, 2);
    putLe(z.bytes, 0, 4);
    putLe(z.bytes, local[i], 4);
    z.bytes += name;
  }
  z.eocd = z.bytes.size();
  putLe(z.bytes, 0x06054b50, 4);
  putLe(z.bytes, 0, 4);
  putLe(z.bytes, entries.size(), 2);
  putLe(z.bytes, entries.size(), 2);
  putLe(z.bytes, z.eocd - cd, 4);
  putLe(z.bytes, cd, 4);
  putLe(z.bytes, 0, 2);
  return z;
}

void patchLe(Bytes& b, std::size_t at, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

Bytes torchZip(const Bytes& pickle, const std::vector<std::pair<std::string, Bytes>>& storages) {
  std::vector<std::pair<std::string, Bytes>> e{{"archive/data.pkl", pickle}};
  for (const auto& [k, d] : storages) e.emplace_back("archive/data/" + k, d);
  e.emplace_back("archive/version", "3\n");
  return makeZip(e).bytes;
}

Bytes unicode(const std::string& s) {
  Bytes b = "X";
  putLe(b, s.size(), 4);
  return b + s;
}
Bytes int1(int v) {
  return Bytes("K") + static_cast<char>(v);
}
Bytes intJ(std::int64_t v) {
  Bytes b = "J";
  putLe(b, static_cast<std::uint64_t>(v), 4);
  return b;
}
Bytes long1(std::int64_t v) {
  Bytes b("\x8a\x08", 2);
  putLe(b, static_cast<std::uint64_t>(v), 8);
  return b;
}

// _rebuild_tensor_v2(('storage', torch.FloatStorage, '0', 'cpu', numel), offset, size, stride, False,
// OrderedDict())
Bytes tensorPickle(const Bytes& numel, const Bytes& offset, const Bytes& size, const Bytes& stride) {
  return "ctorch._utils\n_rebuild_tensor_v2\n((" + unicode("storage") + "ctorch\nFloatStorage\n" +
         unicode("0") + unicode("cpu") + numel + "tQ" + offset + size + stride + "\x89" +
         "ccollections\nOrderedDict\n)RtR";
}

}  // namespace lcpr::test::crafted
