// libFuzzer target: the place database reader (PlaceDatabase::parse) on arbitrary bytes. Half of
// the inputs get their checksums resealed first, so the fuzzer also reaches the section parsers
// and the index-state validation behind the CRC check.
#include <cstdint>
#include <vector>

#include "core/Error.hpp"
#include "retrieval/PlaceDatabase.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  try {
    if ((data[0] & 1) != 0 && bytes.size() >= 64) lcpr::PlaceDatabase::resealChecksums(bytes);
    const lcpr::PlaceDatabase db = lcpr::PlaceDatabase::parse(bytes.data(), bytes.size(), "fuzz.lcprdb");
    if (db.size() > 0) db.query(db.descriptors(), 3);  // a loaded database must be searchable
  } catch (const lcpr::Error&) {
  }
  return 0;
}
