// Compiled only so that CMake builds lcpr_torch_pch's precompiled <torch/torch.h>, which every
// torch target reuses (cmake/LcprLayer.cmake, lcpr_torch_sources).
