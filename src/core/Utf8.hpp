#pragma once
// UTF-8 checks. Python decodes pickled text as UTF-8 with 'surrogatepass' (text that is not is
// an error when Python loads it, so the unpickler refuses it and the pickler never writes it);
// JSON files (place databases, splits files) need strict UTF-8.
#include <string_view>

namespace lcpr {

struct Utf8 {
  /// True if `s` is UTF-8 as Python's decoder with 'surrogatepass' accepts it (no overlong forms,
  /// code points up to U+10FFFF; encoded surrogates allowed).
  static bool valid(std::string_view s);
  /// True if `s` is strict UTF-8 (RFC 3629): as valid(), and no encoded surrogates
  /// (U+D800..U+DFFF), so that any JSON library accepts it.
  static bool validStrict(std::string_view s);
  /// The byte offset of the first byte where `s` stops being strict UTF-8, or s.size().
  static std::size_t firstInvalid(std::string_view s);
};

}  // namespace lcpr
