#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace lcpr {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "lcpr's binary files are little-endian; add byte swaps for this host");

/// Appends little-endian scalars and raw arrays to a byte buffer (the host is little-endian,
/// asserted above, so values are copied as they are).
class ByteWriter {
 public:
  template <typename T>
  void put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    putBytes(&value, sizeof value);
  }
  template <typename T>
  void putArray(const T* values, std::size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    putBytes(values, count * sizeof(T));
  }
  void putBytes(const void* data, std::size_t size) {
    if (size == 0) return;
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
  }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

}  // namespace lcpr
