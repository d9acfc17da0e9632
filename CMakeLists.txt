cmake_minimum_required(VERSION 3.20)
project(lcpr VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LCPR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LCPR_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(LCPR_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
option(LCPR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LCPR_WITH_NCCL "Data-parallel training on NCCL (needs a LibTorch with CUDA)" OFF)
option(LCPR_TESTS_BUILD_CLI "Test executables depend on the lcpr executable (tests that run it need it)" ON)
option(LCPR_USE_PCH "Precompile <torch/torch.h> once for every torch translation unit" ON)
option(LCPR_CTEST_PER_SUITE "One CTest entry per GoogleTest suite (OFF: one per test)" ON)
option(LCPR_BUILD_PYTHON "Build the Python module (pybind11) in <build>/python" ON)
option(LCPR_BUILD_LIBRARY "Build the installable shared library lcpr::lcpr (include/lcpr/)" ON)
option(LCPR_UNITY_BUILD "Compile the torch targets' sources in batches (cmake/LcprLayer.cmake)" ON)
set(LCPR_UNITY_BATCH 8 CACHE STRING "Torch sources per unity translation unit")
set(LCPR_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH
    "The shared folder with parity fixtures and real sensor data (tests only)")

# The Python module and the shared library are built from the same static libraries as the
# executables, so with either every translation unit is position-independent: -fPIC for
# executables too (not CMake's POSITION_INDEPENDENT_CODE, which gives executables -fPIE), so that
# libraries and executables keep sharing one precompiled torch header (cmake/LcprLayer.cmake).
if(LCPR_BUILD_PYTHON OR LCPR_BUILD_LIBRARY)
  add_compile_options(-fPIC)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Warnings apply to our own targets only (third-party headers are included as SYSTEM).
set(_lcpr_shadow -Wshadow=local)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(_lcpr_shadow -Wshadow-uncaptured-local)  # clang's name for GCC's -Wshadow=local
endif()
set(LCPR_WARNINGS -Wall -Wextra -Wpedantic ${_lcpr_shadow} -Wnon-virtual-dtor)

if(LCPR_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LCPR_BUILD_FUZZERS needs clang (libFuzzer): CXX=clang++-14 CC=clang-14 cmake ...")
  endif()
  set(LCPR_SANITIZE ON CACHE BOOL "" FORCE)  # the fuzzers run under ASan + UBSan
  # The layers the readers live in, compiled with libFuzzer's coverage instrumentation (fuzz/).
  set(LCPR_FUZZ_COVERAGE_TARGETS lcpr_core lcpr_data lcpr_checkpoint lcpr_retrieval)
endif()

if(LCPR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # What every sanitized test (and the lcpr processes it starts) runs with: any report halts the
  # process with exit code 86, so that a sanitizer failure of a CLI child is never mistaken for
  # lcpr's own exit 1. Leak checking stays on. LibTorch, FAISS's BLAS and libjpeg-turbo are
  # Debian's uninstrumented builds: their heap goes through ASan's malloc, their code is not
  # checked; none of them needed an option or a suppression (fuzz/README.md).
  set(LCPR_SANITIZER_ENV
      "ASAN_OPTIONS=halt_on_error=1:exitcode=86:detect_leaks=1:check_initialization_order=1:strict_init_order=1"
      "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=86"
      "LSAN_OPTIONS=exitcode=86")
endif()

find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)          # must precede faiss (docs/PLATFORM.md)
find_package(faiss REQUIRED)
find_package(ZLIB REQUIRED)            # CRC-32: checkpoint zip records, the place database file
find_package(Torch REQUIRED)
if(LCPR_WITH_NCCL AND NOT TORCH_CUDA_LIBRARIES)
  message(FATAL_ERROR "LCPR_WITH_NCCL needs a LibTorch built with CUDA; this one has none")
endif()
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)            # synth: the map table's drivable-area mask
find_package(Open3D REQUIRED)         # loop: LiDAR registration (Generalized ICP), pose graphs
find_package(PkgConfig REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

# Torch's exported flags carry -D_GLIBCXX_USE_CXX11_ABI=1 and its include dirs; mark them SYSTEM
# so its headers do not drown our warnings.
foreach(t torch torch_cpu c10)
  if(TARGET ${t})
    get_target_property(_inc ${t} INTERFACE_INCLUDE_DIRECTORIES)
    if(_inc)
      set_target_properties(${t} PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_inc}")
    endif()
  endif()
endforeach()

include(GNUInstallDirs)
include(cmake/LcprLayer.cmake)
# The public headers' version (include/lcpr/Version.hpp.in).
configure_file(include/lcpr/Version.hpp.in "${CMAKE_BINARY_DIR}/include/lcpr/Version.hpp" @ONLY)

# The one precompiled <torch/torch.h> that every torch target reuses (lcpr_torch_sources).
if(LCPR_USE_PCH)
  add_library(lcpr_torch_pch OBJECT cmake/TorchPch.cpp)
  target_compile_options(lcpr_torch_pch PRIVATE ${LCPR_WARNINGS})
  target_link_libraries(lcpr_torch_pch PRIVATE torch OpenMP::OpenMP_CXX)
  target_precompile_headers(lcpr_torch_pch PRIVATE <torch/torch.h>)
endif()

add_subdirectory(src)
if(LCPR_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/LcprInstall.cmake)

if(LCPR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(LCPR_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(LCPR_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
