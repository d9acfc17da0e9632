// libFuzzer target: any bytes as a nuScenes table must give rows or an lcpr::Error, never a crash,
// a hang or a sanitizer report. Every typed getter the table readers use is exercised on each row.
#include <cstddef>
#include <cstdint>

#include "core/Error.hpp"
#include "data/JsonTableReader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto use = [](const lcpr::JsonRow& row) {
    try {
      (void)row.where();
      (void)row.string("token");
    } catch (const lcpr::Error&) {
    }
    try {
      (void)row.integer("timestamp");
    } catch (const lcpr::Error&) {
    }
    try {
      (void)row.boolean("is_key_frame");
    } catch (const lcpr::Error&) {
    }
    try {
      (void)row.numbers<3>("translation");
    } catch (const lcpr::Error&) {
    }
    try {
      (void)row.matrix("camera_intrinsic", 3, 3, true);
    } catch (const lcpr::Error&) {
    }
  };
  try {
    lcpr::JsonTableReader::forEachRow(data, size, use, "fuzz.json");
  } catch (const lcpr::Error&) {
  }
  return 0;
}
