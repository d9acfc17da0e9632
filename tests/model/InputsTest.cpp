// Input checks of the network and the input tensor helpers.
#include <gtest/gtest.h>

#include "core/Error.hpp"
#include "model/InputBatch.hpp"
#include "model/LcprNet.hpp"
#include "model/WidthPadding.hpp"

namespace lcpr {
namespace {

/// Runs the network and returns the lcpr::Error message ("" if none was thrown). A torch
/// c10::Error (a shape assert deep inside) fails the test.
std::string forwardError(LcprNet& net, const torch::Tensor& images, const torch::Tensor& lidar) {
  try {
    torch::InferenceMode guard;
    net->forward(images, lidar);
  } catch (const Error& e) {
    return e.what();
  } catch (const c10::Error& e) {
    ADD_FAILURE() << "torch error instead of lcpr::Error: " << e.what_without_backtrace();
    return "torch error";
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(Inputs, ResolutionRuleIsCheckedWithClearErrors) {
  InputResolution r;
  EXPECT_NO_THROW(r.validate());
  EXPECT_EQ(r.netvladSamples(), 132);
  r.image_width = 700;
  r.range_width = 1050;
  EXPECT_THROW(r.validate(), Error);
  r = InputResolution{};
  r.range_width = 1024;
  try {
    r.validate();
    FAIL() << "misaligned sizes accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "misaligned")) << e.what();
    EXPECT_TRUE(contains(e.what(), "1056")) << e.what();
  }
  EXPECT_NO_THROW(r.validate(Variant::LcprL));  // 1024 is a multiple of 8
  r.range_width = 1000 + 4;
  EXPECT_THROW(r.validate(Variant::LcprL), Error);
  EXPECT_NO_THROW(r.validate(Variant::LcprI));
}

TEST(Inputs, NetworkRejectsMisalignedAndMalformedInputsWithLcprErrors) {
  LcprNet net;
  net->eval();
  const auto img = [](int64_t b, int64_t h, int64_t w) { return torch::zeros({b, 6, 3, h, w}); };
  const auto rng = [](int64_t b, int64_t h, int64_t w) { return torch::zeros({b, 1, h, w}); };
  EXPECT_TRUE(contains(forwardError(net, img(1, 32, 48), rng(1, 8, 72)), "multiple of 32"));
  EXPECT_TRUE(contains(forwardError(net, img(1, 32, 64), rng(1, 8, 104)), "misaligned"));
  EXPECT_TRUE(contains(forwardError(net, img(1, 32, 64), rng(2, 8, 96)), "batch sizes differ"));
  EXPECT_TRUE(
      contains(forwardError(net, torch::zeros({1, 5, 3, 32, 64}), rng(1, 8, 96)), "B x 6 x 3 x H x W"));
  EXPECT_TRUE(contains(forwardError(net, torch::zeros({6, 3, 32, 64}), rng(1, 8, 96)), "B x 6 x 3 x H x W"));
  EXPECT_TRUE(contains(forwardError(net, img(1, 32, 64), torch::zeros({1, 2, 8, 96})), "B x 1 x h x w"));
  EXPECT_TRUE(contains(forwardError(net, img(1, 32, 64).to(torch::kFloat64), rng(1, 8, 96)), "float32"));
  EXPECT_TRUE(contains(forwardError(net, img(1, 32, 64), torch::Tensor()), "missing"));
  EXPECT_EQ(forwardError(net, img(1, 32, 64), rng(1, 8, 96)), "");
}

TEST(Inputs, CamerasAreNormalisedExactlyAsTorchvision) {
  std::array<ImageU8, kNumCameras> cams;
  for (std::size_t c = 0; c < kNumCameras; ++c) {
    cams[c] = ImageU8(2, 32, 3);
    for (std::size_t i = 0; i < cams[c].size(); ++i)
      cams[c].data[i] = static_cast<std::uint8_t>((i * 7 + c * 31) % 256);
  }
  RangeImage range(2, 48);
  for (std::size_t i = 0; i < range.data.size(); ++i) range.data[i] = i % 5 == 0 ? -1.0f : 0.25f * i;
  const InputBatch batch = InputBatch::fromFrame(cams, range);
  const InputBatch interleaved = InputBatch::fromFrame(cams, range, /*channels_last=*/true);
  EXPECT_FALSE(batch.channelsLast());
  EXPECT_TRUE(batch.images.is_contiguous());
  ASSERT_TRUE(interleaved.channelsLast());
  // The network's 6B x 3 x H x W view is channels-last without a copy.
  const torch::Tensor cams_view = interleaved.images.reshape({-1, 3, 2, 32});
  EXPECT_TRUE(cams_view.is_contiguous(at::MemoryFormat::ChannelsLast));
  EXPECT_EQ(cams_view.data_ptr(), interleaved.images.data_ptr());
  EXPECT_TRUE(torch::equal(batch.images, interleaved.images)) << "the same values in either layout";
  ASSERT_EQ(batch.images.sizes(), (std::vector<int64_t>{1, 6, 3, 2, 32}));
  ASSERT_EQ(batch.lidar.sizes(), (std::vector<int64_t>{1, 1, 2, 48}));
  // ToTensor (HWC u8 -> CHW float / 255) then Normalize (sub_ mean, div_ std), in torch.
  const torch::Tensor mean = torch::tensor({0.485f, 0.456f, 0.406f}).view({3, 1, 1});
  const torch::Tensor stdev = torch::tensor({0.229f, 0.224f, 0.225f}).view({3, 1, 1});
  for (std::size_t c = 0; c < kNumCameras; ++c) {
    const torch::Tensor u8 = torch::from_blob(cams[c].data.data(), {2, 32, 3}, torch::kUInt8);
    const torch::Tensor expected = u8.permute({2, 0, 1}).to(torch::kFloat32).div(255).sub_(mean).div_(stdev);
    EXPECT_TRUE(torch::equal(batch.images[0][static_cast<int64_t>(c)], expected)) << "camera " << c;
  }
  EXPECT_TRUE(torch::equal(batch.lidar[0][0], torch::from_blob(range.data.data(), {2, 48})));
}

TEST(Inputs, BatchFillsFramesAndRejectsBadImages) {
  InputResolution r{32, 64, 8, 96};
  InputBatch batch(2, r);
  std::array<ImageU8, kNumCameras> cams;
  for (auto& c : cams) c = ImageU8(32, 64, 3, 128);
  batch.setCameras(1, cams);
  EXPECT_FLOAT_EQ(batch.images[1][5][0][31][63].item<float>(), (128.0f / 255.0f - 0.485f) / 0.229f);
  EXPECT_THROW(batch.setCameras(2, cams), Error);
  cams[3] = ImageU8(900, 1600, 3);
  try {
    batch.setCameras(0, cams);
    FAIL() << "wrong size accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "CAM_BACK image")) << e.what();
  }
  cams[3] = ImageU8(32, 64, 1);
  EXPECT_THROW(batch.setCameras(0, cams), Error);
  RangeImage range(8, 96, 1.0f);
  EXPECT_NO_THROW(batch.setRange(0, range));
  range.at(3, 4) = std::nanf("");
  try {
    batch.setRange(0, range);
    FAIL() << "NaN accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "row 3, column 4")) << e.what();
  }
  EXPECT_THROW(batch.setRange(0, RangeImage(8, 95)), Error);
  EXPECT_THROW(InputBatch(0, r), Error);
}

TEST(Inputs, CircularWidthPaddingWrapsTheLastAxis) {
  const torch::Tensor x = torch::arange(8, torch::kFloat32).view({1, 2, 4});
  const torch::Tensor p = padWidthCircular(x, 1);
  EXPECT_TRUE(torch::equal(
      p, torch::tensor({3.f, 0.f, 1.f, 2.f, 3.f, 0.f, 7.f, 4.f, 5.f, 6.f, 7.f, 4.f}).view({1, 2, 6})));
}

}  // namespace
}  // namespace lcpr
