#include "core/Utf8.hpp"

#include <cstdint>

namespace lcpr {

namespace {

/// The offset of the first invalid sequence (s.size() if none); surrogates count as invalid
/// unless `surrogates`.
std::size_t scan(std::string_view s, bool surrogates) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<std::uint8_t>(s[i]);
    const std::size_t n = c < 0x80             ? 1
                          : (c & 0xe0) == 0xc0 ? 2
                          : (c & 0xf0) == 0xe0 ? 3
                          : (c & 0xf8) == 0xf0 ? 4
                                               : 0;
    if (n == 0 || i + n > s.size() || (n == 2 && c < 0xc2)) return i;
    std::uint32_t cp = n == 1 ? c : c & (0x7f >> n);
    for (std::size_t k = 1; k < n; ++k) {
      const auto d = static_cast<std::uint8_t>(s[i + k]);
      if ((d & 0xc0) != 0x80) return i;
      cp = (cp << 6) | (d & 0x3f);
    }
    if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10ffff))) return i;  // overlong
    if (!surrogates && cp >= 0xd800 && cp <= 0xdfff) return i;
    i += n;
  }
  return s.size();
}

}  // namespace

bool Utf8::valid(std::string_view s) {
  return scan(s, true) == s.size();
}

bool Utf8::validStrict(std::string_view s) {
  return scan(s, false) == s.size();
}

std::size_t Utf8::firstInvalid(std::string_view s) {
  return scan(s, false);
}

}  // namespace lcpr
