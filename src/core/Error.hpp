#pragma once
// lcpr::Error, the one error type, is public: include/lcpr/Error.hpp.
#include "lcpr/Error.hpp"
