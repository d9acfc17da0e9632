#pragma once
#include "core/ImageU8.hpp"

namespace lcpr {

/// The paper's lighting experiment (Section IV-D): query images made darker by a brightness
/// factor. Defined as the reference's image library does it: PIL's
/// ImageEnhance.Brightness(image).enhance(factor) (torchvision's adjust_brightness on a PIL image
/// calls exactly that), i.e. Image.blend(black, image, factor), whose C loop computes
/// out = (uint8)(0 + (float)factor * v) per channel: truncation towards zero for factors in
/// [0, 1], clamped to 0..255 beyond. lcpr applies it to the resized 704 x 256 image (Frame holds
/// resized images); applying it to the 1600 x 900 original before the resize differs by at most
/// one grey level per pixel. Throws lcpr::Error for a negative or non-finite factor.
void adjustBrightness(ImageU8& image, double factor);

}  // namespace lcpr
