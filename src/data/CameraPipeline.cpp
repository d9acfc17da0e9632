#include "data/CameraPipeline.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <memory>
#include <thread>
#include <vector>

#include "core/Error.hpp"
#include "core/PilResize.hpp"
#include "data/FileBytes.hpp"
#include "data/JpegCodec.hpp"

namespace lcpr {
namespace {

/// Runs task(i) for i in [0, n) on `threads` threads (the caller's among them); rethrows the
/// exception of the lowest failing i, so errors do not depend on scheduling.
template <typename Task>
void parallelFor(std::size_t n, int threads, const Task& task) {
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      try {
        task(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const std::size_t extra = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(threads, 1))) - 1;
  std::vector<std::thread> pool;
  pool.reserve(extra);
  for (std::size_t t = 0; t < extra; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace

void CameraPipelineSettings::validate() const {
  if (height <= 0 || width <= 0 || height > 16384 || width > 16384)
    throw Error("camera pipeline: image size must be 1..16384 x 1..16384, got " + std::to_string(height) +
                "x" + std::to_string(width));
  if (jpeg_scale_denom != 1 && jpeg_scale_denom != 2 && jpeg_scale_denom != 4 && jpeg_scale_denom != 8)
    throw Error("camera pipeline: JPEG scale denominator must be 1, 2, 4 or 8, got " +
                std::to_string(jpeg_scale_denom));
  if (threads < 0) throw Error("camera pipeline: threads must be >= 0, got " + std::to_string(threads));
  normalization.validate();
}

CameraPipeline::CameraPipeline(const CameraPipelineSettings& settings) : settings_(settings) {
  settings_.validate();
  if (settings_.threads == 0)
    settings_.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

ImageU8 CameraPipeline::loadOne(const std::filesystem::path& file) const {
  const std::vector<std::uint8_t> jpeg = readFileBytes(file);
  const std::string source = file.string();
  const auto [w, h] = JpegCodec::decodedSize(jpeg.data(), jpeg.size(), source, settings_.jpeg_scale_denom);
  // Decoded straight into an uninitialised buffer: zeroing 4 MB first would cost 5 % of the time.
  std::unique_ptr<std::uint8_t[]> rgb(new std::uint8_t[static_cast<std::size_t>(w) * h * 3]);
  JpegCodec::decodeInto(jpeg.data(), jpeg.size(), source, settings_.jpeg_scale_denom, rgb.get());
  return pilResizeBilinear(rgb.get(), h, w, 3, settings_.height, settings_.width);
}

CameraImages CameraPipeline::load(const std::array<std::filesystem::path, kNumCameras>& files,
                                  float* normalized) const {
  CameraImages out;
  parallelFor(kNumCameras, settings_.threads, [&](std::size_t i) {
    try {
      out.images[i] = loadOne(files[i]);
    } catch (const Error& e) {
      if (!settings_.substitute_missing) throw;
      out.images[i] = ImageU8(settings_.height, settings_.width, 3, 0);
      out.substituted[i] = true;
      out.substitution_reason[i] = e.what();
    }
    if (normalized)
      normalizeImage(out.images[i], normalized + i * floatsPerCamera(), settings_.normalization);
  });
  return out;
}

}  // namespace lcpr
