#pragma once
// The lcpr library: LCPR multimodal place recognition (six cameras + one LiDAR sweep -> a 256-D
// yaw-invariant descriptor; places found by the nearest descriptors). Link lcpr::lcpr
// (find_package(lcpr CONFIG REQUIRED)); the headers are torch-free.
#include "lcpr/Database.hpp"
#include "lcpr/Error.hpp"
#include "lcpr/LoopCloser.hpp"
#include "lcpr/Model.hpp"
#include "lcpr/Preprocessing.hpp"
#include "lcpr/Sensors.hpp"
#include "lcpr/Version.hpp"
