#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <vector>

#include "cli/Commands.hpp"
#include "cli/CountLimits.hpp"
#include "cli/ImageSizeOption.hpp"
#include "core/MachineLimits.hpp"
#include "data/CameraPipeline.hpp"
#include "data/FileBytes.hpp"

namespace lcpr::cli {
namespace {

struct ImagesOptions {
  std::vector<std::string> cameras;
  std::string out, normalized, size = "256x704";
  CameraPipelineSettings settings;
};

void runImages(const ImagesOptions& o) {
  CameraPipelineSettings s = o.settings;
  std::tie(s.height, s.width) = parseImageSize(o.size, "--size");
  // Six images of 3 bytes per pixel, their float32 normalisation and the resize's buffers.
  checkMemoryFits("--size " + o.size, 6ull * static_cast<std::uint64_t>(s.height) * s.width * 32,
                  "the six images");
  const CameraPipeline pipeline(s);
  std::array<std::filesystem::path, kNumCameras> files;
  for (std::size_t i = 0; i < kNumCameras; ++i) files[i] = o.cameras[i];
  std::vector<float> norm(o.normalized.empty() ? 0 : kNumCameras * pipeline.floatsPerCamera());
  const CameraImages images = pipeline.load(files, norm.empty() ? nullptr : norm.data());

  std::vector<std::uint8_t> bytes;
  bytes.reserve(kNumCameras * images.images[0].size());
  for (const auto& img : images.images) bytes.insert(bytes.end(), img.data.begin(), img.data.end());
  writeFileAtomic(o.out, bytes.data(), bytes.size());
  if (!norm.empty()) writeFileAtomic(o.normalized, norm.data(), norm.size() * sizeof(float));

  for (std::size_t i = 0; i < kNumCameras; ++i) {
    std::cout << kCameraChannels[i] << ": " << files[i].string();
    if (images.substituted[i]) std::cout << " -> black (" << images.substitution_reason[i] << ")";
    std::cout << "\n";
  }
  std::cout << "wrote " << o.out << " (6 x " << s.height << " x " << s.width << " x 3 u8, RGB)";
  if (!norm.empty())
    std::cout << " and " << o.normalized << " (6 x 3 x " << s.height << " x " << s.width << " float32)";
  std::cout << "\n";
}

}  // namespace

void addImagesCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "images", "Six camera JPEGs -> the reference's resized images (and the normalised network input)");
  auto o = std::make_shared<ImagesOptions>();
  cmd->add_option("--cameras", o->cameras,
                  "six JPEGs in the order CAM_FRONT CAM_FRONT_RIGHT CAM_BACK_RIGHT CAM_BACK CAM_BACK_LEFT "
                  "CAM_FRONT_LEFT")
      ->required()
      ->expected(static_cast<int>(kNumCameras));
  cmd->add_option("--out", o->out, "output: 6 x H x W x 3 u8 (RGB, HWC, cameras in order)")->required();
  cmd->add_option("--normalized", o->normalized, "also write the network input: 6 x 3 x H x W float32");
  cmd->add_option("--size", o->size, "image size HEIGHTxWIDTH")->capture_default_str();
  cmd->add_option("--jpeg-scale", o->settings.jpeg_scale_denom,
                  "decode at 1/N (1 = exact; 2, 4, 8 = the fast path, not bit-exact)")
      ->capture_default_str();
  cmd->add_flag("--black-missing", o->settings.substitute_missing,
                "a missing or unreadable camera becomes a black image instead of an error");
  cmd->add_option("--threads", o->settings.threads, "worker threads (0 = all cores)")
      ->check(threadCount(0))
      ->capture_default_str();
  cmd->callback([o] { runImages(*o); });
}

}  // namespace lcpr::cli
