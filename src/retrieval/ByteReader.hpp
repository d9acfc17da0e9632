#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/Error.hpp"

namespace lcpr {

/// Reads little-endian scalars and arrays from untrusted bytes. Every read is checked against
/// what is left, and counts are checked before anything is allocated, so a forged size is an
/// lcpr::Error naming `where`, never an overrun or a huge allocation.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size, std::string where)
      : data_(data), size_(size), where_(std::move(where)) {}

  std::size_t remaining() const { return size_ - pos_; }

  template <typename T>
  T get(const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T), field);
    T v;
    std::memcpy(&v, data_ + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }

  /// count values of T; throws unless count * sizeof(T) bytes are left.
  template <typename T>
  std::vector<T> getArray(std::uint64_t count, const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (count > remaining() / sizeof(T)) {
      throw Error::at(where_, std::string(field) + ": " + std::to_string(count) + " entries declared, only " +
                                  std::to_string(remaining()) + " bytes left");
    }
    std::vector<T> v(static_cast<std::size_t>(count));
    if (!v.empty()) std::memcpy(v.data(), data_ + pos_, v.size() * sizeof(T));
    pos_ += v.size() * sizeof(T);
    return v;
  }

  /// A view of the next `size` bytes.
  const std::uint8_t* getBytes(std::uint64_t size, const char* field) {
    need(size, field);
    const std::uint8_t* p = data_ + pos_;
    pos_ += static_cast<std::size_t>(size);
    return p;
  }

  /// Throws unless every byte was consumed.
  void expectEnd(const char* what) const {
    if (remaining() != 0) {
      throw Error::at(where_,
                      std::string(what) + ": " + std::to_string(remaining()) + " unexpected trailing bytes");
    }
  }

  [[noreturn]] void fail(const std::string& problem) const { throw Error::at(where_, problem); }

 private:
  void need(std::uint64_t n, const char* field) const {
    if (n > remaining()) {
      throw Error::at(where_, std::string(field) + ": needs " + std::to_string(n) + " bytes, only " +
                                  std::to_string(remaining()) + " left");
    }
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  std::string where_;
};

}  // namespace lcpr
