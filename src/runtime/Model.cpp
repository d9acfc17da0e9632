// lcpr::Model (include/lcpr/Model.hpp): runtime/ModelLoader's network behind the descriptor
// pipeline that lcpr describe uses, so that a frame from files or from memory gives the CLI's
// descriptor.
#include "lcpr/Model.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/AllocatorTuning.hpp"
#include "core/Error.hpp"
#include "core/PilResize.hpp"
#include "data/LayoutCache.hpp"
#include "model/InputResolution.hpp"
#include "pipeline/DescriptorPipeline.hpp"
#include "runtime/InferenceLayoutChoice.hpp"
#include "runtime/ModelLoader.hpp"
#include "runtime/SensorViews.hpp"

namespace lcpr {
namespace {

/// A caller's image as the camera pipeline's: copied at the model's size, resized as PIL does
/// otherwise.
ImageU8 modelImage(const RgbImageView& view, std::size_t camera, int height, int width) {
  if (!view.pixels || view.height <= 0 || view.width <= 0)
    throw Error("images[" + std::to_string(camera) + "]: an empty image (" + std::to_string(view.height) +
                "x" + std::to_string(view.width) + ", pixels " + (view.pixels ? "set" : "null") + ")");
  if (view.height == height && view.width == width) {
    ImageU8 out(height, width, 3);
    std::copy(view.pixels, view.pixels + out.size(), out.data.begin());
    return out;
  }
  return pilResizeBilinear(view.pixels, view.height, view.width, 3, height, width);
}

/// `work()`, with LibTorch's own errors (c10::Error: an allocation that failed, a kernel this CPU
/// lacks) turned into lcpr::Error, so that a library user catches one type.
template <typename Work>
auto torchGuarded(const char* what, Work&& work) {
  try {
    return work();
  } catch (const c10::Error& e) {
    throw Error(std::string(what) + ": " + e.what_without_backtrace());
  }
}

}  // namespace

struct Model::Impl {
  ModelOptions options;
  LoadedModel loaded;
  std::unique_ptr<DescriptorPipeline> pipeline;

  std::vector<float> describe(Frame frame) const {
    return torchGuarded("describe", [&] {
      const torch::Tensor d = pipeline->describeOne(pipeline->preparer().prepare(std::move(frame)))
                                  .to(torch::kFloat32)
                                  .contiguous();
      return std::vector<float>(d.data_ptr<float>(), d.data_ptr<float>() + d.numel());
    });
  }
};

Model::Model(const std::string& checkpoint, const ModelOptions& options) : impl_(std::make_unique<Impl>()) {
  InputResolution r;
  r.image_height = options.image_height;
  r.image_width = options.image_width;
  r.range_height = options.range_height;
  r.range_width = options.range_width;
  r.validate();
  if (options.layout != "cpu" && options.layout != "measured")
    throw Error("layout: \"" + options.layout + "\" is neither \"cpu\" nor \"measured\"");
  impl_->options = options;
  impl_->loaded = torchGuarded(checkpoint.c_str(), [&] {
    return loadModel(checkpoint, options.variant, options.circular_padding, options.precision,
                     options.calibration);
  });
  DescriptorPipelineSettings s;
  s.frames.loader.cameras.height = r.image_height;
  s.frames.loader.cameras.width = r.image_width;
  s.frames.range.height = r.range_height;
  s.frames.range.width = r.range_width;
  if (options.layout == "measured") {
    torchGuarded("layout", [&] {
      const InferenceLayoutChoice c = InferenceLayoutChoice::choose(
          impl_->loaded.net, r, 1, LayoutCache::defaultPath(InferenceLayoutChoice::cacheKind()));
      impl_->loaded.info["inference_layout_ms"] = c.ms;
      return 0;
    });
  }
  impl_->loaded.info["inference_layout"] = impl_->loaded.net->inferenceLayout().name();
  impl_->pipeline = std::make_unique<DescriptorPipeline>(impl_->loaded.net, s);
}

Model::~Model() = default;
Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;

std::vector<float> Model::describe(const CameraImagesView& images, const SweepView& sweep) const {
  Frame frame;
  frame.lidar = pointCloudOf(sweep);
  for (std::size_t i = 0; i < kCameraCount; ++i)
    frame.cameras[i] = modelImage(images[i], i, impl_->options.image_height, impl_->options.image_width);
  return impl_->describe(std::move(frame));
}

std::vector<float> Model::describeFiles(const std::string& lidar_file,
                                        const CameraFiles& camera_files) const {
  return impl_->describe(
      impl_->pipeline->preparer().loader().loadFiles(lidar_file, cameraPaths(camera_files)));
}

std::string Model::variant() const {
  return variantName(impl_->loaded.net->config().variant);
}

int Model::descriptorSize() const {
  return kDescriptorDim;
}

const ModelOptions& Model::options() const {
  return impl_->options;
}

std::string Model::weightsDigest() const {
  return lcpr::weightsDigest(impl_->loaded.net);
}

std::string Model::loadInfoJson() const {
  return impl_->loaded.info.dump();
}

void setThreads(int threads) {
  if (threads < 0) throw Error("threads: " + std::to_string(threads) + " is negative");
  if (threads > 0) at::set_num_threads(threads);
}

void tuneAllocator() {
  tuneAllocatorForTensors();
}

}  // namespace lcpr
