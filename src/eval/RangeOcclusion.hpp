#pragma once
#include "core/RangeImage.hpp"

namespace lcpr {

/// The paper's LiDAR occlusion (Section IV-D: "we also occlude one-quarter of the range images
/// along the height dimension"). The reference repository does not ship the experiment, so lcpr
/// reads the sentence as tensor indexing reads it: one contiguous block of H/4 rows (a quarter of
/// the laser beams, every azimuth column) is occluded. By default the top quarter, rows
/// [0, H/4): the upward-looking beams (+10 to 0 degrees at the reference's 32 rows), where
/// buildings and trees are. An occluded beam returns no echo, so the pixels become what the
/// projection writes where no point fell (-1), exactly as if those beams' points had been removed
/// before projection.
struct RangeOcclusionSettings {
  int quarter = 0;     ///< which quarter of the rows: 0 = top (rows 0..H/4-1) .. 3 = bottom
  float fill = -1.0f;  ///< value written into the occluded pixels (-1: empty, the reference's marker)
};

/// The rows [first, last) that `settings` occludes in an image of `height` rows: a block of
/// max(1, height / 4) rows starting at quarter * (height / 4) (kept inside the image).
struct RowRange {
  int first = 0;
  int last = 0;
};
RowRange occludedRows(int height, const RangeOcclusionSettings& settings);

/// Occludes the rows of occludedRows() in place. Throws lcpr::Error for a quarter outside 0..3 or
/// an empty image.
void occludeRange(RangeImage& image, const RangeOcclusionSettings& settings = {});

}  // namespace lcpr
