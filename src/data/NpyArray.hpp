#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace lcpr {

/// The element types lcpr reads and writes in .npy files (little-endian only).
enum class NpyDtype {
  Float32,  ///< '<f4'
  Float64,  ///< '<f8'
  Int64,    ///< '<i8'
};

/// An array in NumPy's .npy format (versions 1.0, 2.0 and 3.0), C order, little-endian: what
/// training, evaluation and `lcpr describe` write for Python users (N x 256 float32 descriptors,
/// N x 2 positions, timestamps), and what `lcpr index` / `lcpr query` read.
struct NpyArray {
  NpyDtype dtype = NpyDtype::Float32;
  std::vector<std::uint64_t> shape;  ///< empty for a 0-d array (one element)
  std::vector<std::uint8_t> data;    ///< count() elements, C order, little-endian

  std::uint64_t count() const;
  std::size_t itemSize() const;
  /// The values converted to float32 / float64 (any dtype; int64 and float64 may round).
  std::vector<float> toFloat32() const;
  std::vector<double> toFloat64() const;
  /// The values as int64; throws lcpr::Error unless the dtype is Int64.
  std::vector<std::int64_t> toInt64() const;
};

/// Parses .npy bytes; `name` (the file) is named in every error: bad magic, unsupported version,
/// a header that is not the dict NumPy writes, another dtype or byte order, Fortran order, or a
/// data size that differs from what the shape declares (checked before anything is allocated).
NpyArray parseNpy(const std::uint8_t* bytes, std::size_t size, const std::string& name);
/// Reads a .npy file (see parseNpy).
NpyArray readNpy(const std::filesystem::path& path);

/// The .npy bytes (version 1.0, or 2.0 when the header needs it) of an array of `shape` whose
/// elements are at `values` (count x item size bytes, C order).
std::vector<std::uint8_t> encodeNpy(NpyDtype dtype, const std::vector<std::uint64_t>& shape,
                                    const void* values);
/// Writes a .npy file atomically. Throws lcpr::Error.
void writeNpy(const std::filesystem::path& path, NpyDtype dtype, const std::vector<std::uint64_t>& shape,
              const void* values);
inline void writeNpy(const std::filesystem::path& path, const std::vector<float>& v,
                     const std::vector<std::uint64_t>& shape) {
  writeNpy(path, NpyDtype::Float32, shape, v.data());
}
inline void writeNpy(const std::filesystem::path& path, const std::vector<double>& v,
                     const std::vector<std::uint64_t>& shape) {
  writeNpy(path, NpyDtype::Float64, shape, v.data());
}
inline void writeNpy(const std::filesystem::path& path, const std::vector<std::int64_t>& v,
                     const std::vector<std::uint64_t>& shape) {
  writeNpy(path, NpyDtype::Int64, shape, v.data());
}

}  // namespace lcpr
