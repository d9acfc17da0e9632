#pragma once
// One error policy for the whole project (STYLE.md, practice 4): user and data errors throw
// lcpr::Error with a message that names the file, field or value and the problem; the CLI prints
// it as one line and exits with code 1. Internal invariants use assert.
#include <stdexcept>
#include <string>

namespace lcpr {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}

  /// "<where>: <problem>", e.g. Error::at("samples/LIDAR_TOP/x.pcd.bin", "size 7 is not a multiple of 20 bytes").
  static Error at(const std::string& where, const std::string& problem) {
    return Error(where + ": " + problem);
  }
};

}  // namespace lcpr
