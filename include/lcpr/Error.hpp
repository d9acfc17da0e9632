#pragma once
// lcpr's one error type, public (torch-free). Every user and data error — a missing or corrupt
// file, a wrong size, a NaN, a forged checkpoint — throws lcpr::Error with one line that names the
// file, field or value and the problem; the command line prints it and exits with code 1.
// Internal invariants use assert.
#include <stdexcept>
#include <string>

namespace lcpr {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}

  /// "<where>: <problem>", e.g. Error::at("samples/LIDAR_TOP/x.pcd.bin", "size 7 is not a multiple of 20
  /// bytes").
  static Error at(const std::string& where, const std::string& problem) {
    return Error(where + ": " + problem);
  }
};

}  // namespace lcpr
