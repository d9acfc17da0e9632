#pragma once
#include <cstddef>

#include "data/Frame.hpp"

namespace lcpr {

/// The paper's camera occlusion (Section IV-D, "Occlusion"): every pixel of one camera image set
/// to zero, RGB 0 before normalisation, as a lens that is completely blocked. `camera` indexes
/// kCameraChannels; the other five images are left untouched. Throws lcpr::Error for an index
/// outside 0..5.
void blackoutCamera(Frame& frame, std::size_t camera);

}  // namespace lcpr
