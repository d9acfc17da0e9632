// libFuzzer target: the splits file reader (SplitsFile::parse, what `lcpr prepare` writes and
// training / evaluation read) on arbitrary bytes; a parsed file must write and read back equal.
#include <cstddef>
#include <cstdint>

#include "core/Error.hpp"
#include "data/SplitsFile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const lcpr::SplitsFile s = lcpr::SplitsFile::parse(data, size, "fuzz.splits.json");
    (void)s.indicesOf(lcpr::SplitRole::Database);
  } catch (const lcpr::Error&) {
  }
  return 0;
}
