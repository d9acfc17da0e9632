#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace lcpr {

/// Reads a whole file. Throws lcpr::Error naming the file if it is missing or unreadable.
std::vector<std::uint8_t> readFileBytes(const std::filesystem::path& path);

/// Writes a whole file atomically: a temporary file beside it, fsync, then rename, so a crash or
/// a full disk leaves either the old file or the new one, never a torn one. Throws lcpr::Error.
void writeFileAtomic(const std::filesystem::path& path, const void* data, std::size_t size);
inline void writeFileAtomic(const std::filesystem::path& path, const std::string& text) {
  writeFileAtomic(path, text.data(), text.size());
}

}  // namespace lcpr
