// Part of every torch test executable (lcpr_add_test TORCH): what mallopt in TestMain.cpp does
// for glibc, model/AsanTensorCache.hpp does for a sanitizer build (nothing in other builds).
#include "model/AsanTensorCache.hpp"

namespace {
[[maybe_unused]] const bool kAsanTensorCache = (lcpr::useAsanTensorCache(), true);
}  // namespace
