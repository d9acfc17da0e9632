#include "model/InputResolution.hpp"

#include <string>

#include "core/Error.hpp"

namespace lcpr {

std::string sizeText(int64_t height, int64_t width) {
  return std::to_string(height) + "x" + std::to_string(width);
}

namespace {

void checkImage(int64_t height, int64_t width) {
  if (height < 1 || width < 1) throw Error::at("image size " + sizeText(height, width), "must be positive");
  if (width % 32 != 0)
    throw Error::at("image size " + sizeText(height, width),
                    "the camera width must be a multiple of 32 (the image branch has stride 32)");
}

void checkRange(int64_t height, int64_t width) {
  if (height < 1 || width < 1)
    throw Error::at("range image size " + sizeText(height, width), "must be positive");
  if (width % 8 != 0)
    throw Error::at("range image size " + sizeText(height, width),
                    "the range width must be a multiple of 8 (the LiDAR branch has stride 8)");
}

}  // namespace

void InputResolution::validateImage(Variant variant) const {
  if (variant != Variant::LcprL) checkImage(image_height, image_width);
}

void InputResolution::validateRange(Variant variant) const {
  if (variant != Variant::LcprI) checkRange(range_height, range_width);
}

void InputResolution::validate(Variant variant) const {
  validateImage(variant);
  validateRange(variant);
  if (variant == Variant::Lcpr && range_width * 4 != 6 * image_width)
    throw Error::at("image size " + sizeText(image_height, image_width) + " with range image size " +
                        sizeText(range_height, range_width),
                    "misaligned: the range width must be 6 x image width / 4 = " +
                        std::to_string(6 * image_width / 4) + " (six cameras after the stride-4 stem)");
}

int64_t InputResolution::netvladSamples(Variant variant) const {
  return variant == Variant::LcprI ? 6 * image_width / 32 : range_width / 8;
}

}  // namespace lcpr
