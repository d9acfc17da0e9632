#pragma once
// Torch-free.
#include <cstddef>
#include <cstdint>

namespace lcpr {

/// A read-only view of `rows` descriptors of `dim` float32 values each (row-major), with an
/// optional flag per row: rows whose frame could not be described are invalid (NaN) and take no
/// part in mining.
struct DescriptorRows {
  const float* data = nullptr;          ///< rows x dim floats
  std::size_t rows = 0;                 ///< number of descriptors
  std::size_t dim = 0;                  ///< floats per descriptor (256)
  const std::uint8_t* valid = nullptr;  ///< rows flags (1 = valid); nullptr: all valid

  const float* row(std::size_t i) const { return data + i * dim; }
  bool isValid(std::size_t i) const { return valid == nullptr || valid[i] != 0; }
};

}  // namespace lcpr
