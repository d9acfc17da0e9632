#pragma once
// Python decodes pickled text as UTF-8 (with 'surrogatepass'): text that is not is an error when
// Python loads it, so our unpickler refuses it and our pickler never writes it.
#include <string_view>

namespace lcpr {

struct Utf8 {
  /// True if `s` is UTF-8 as Python's decoder with 'surrogatepass' accepts it (no overlong forms,
  /// code points up to U+10FFFF; encoded surrogates allowed).
  static bool valid(std::string_view s);
};

}  // namespace lcpr
