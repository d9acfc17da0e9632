#pragma once
// Torch-free.
#include <cstddef>
#include <string>
#include <vector>

namespace lcpr {

struct FrameFailure;

/// Frame failures as text lines "index<TAB>token<TAB>message" (tabs and newlines in the message
/// become spaces), to pass them between ranks; `offset` is added to every index.
std::string encodeFrameFailures(const std::vector<FrameFailure>& failures, std::size_t offset = 0);
/// Appends the failures of encodeFrameFailures text to `out` (malformed lines are ignored).
void decodeFrameFailures(const std::string& text, std::vector<FrameFailure>& out);

}  // namespace lcpr
