# lcpr_torch_sources(<target>)
# For a target whose sources include <torch/torch.h>. With GCC 12 every such translation unit costs
# 10-17 s however small it is (-ftime-report on a 40-line file: about 60 % in GCC's deferred
# instantiation of what the torch headers use, the rest code generation and mapping the 570 MB
# precompiled header), so
#  - every torch target reuses one precompiled header, lcpr_torch_pch's, instead of building its
#    own (about 30 s each, 14 of them before);
#  - with LCPR_UNITY_BUILD its sources compile LCPR_UNITY_BATCH at a time (CMake's unity build),
#    which pays that fixed cost once per batch instead of once per file. Helpers in anonymous
#    namespaces must then have names unique within their target (a clash is a compile error).
# Measured (BENCHMARKS.md "Build time"): the Release build from nothing 1192 s -> 408 s on 2 cores.
# Sharing a precompiled header needs the same code-generation flags in every target (GCC ignores,
# clang refuses, a header built with -fPIC in a -fPIE unit), hence no CMAKE_POSITION_INDEPENDENT_CODE
# in CMakeLists.txt: libraries and executables are both the compilers' default PIE, or, when the
# Python module is built, both -fPIC (add_compile_options in CMakeLists.txt). The same holds
# for the predefined macros: every torch target compiles with OpenMP (_OPENMP), as LibTorch runs.
function(lcpr_torch_sources target)
  target_link_libraries(${target} PRIVATE OpenMP::OpenMP_CXX)
  if(LCPR_USE_PCH)
    if(${target} IN_LIST LCPR_FUZZ_COVERAGE_TARGETS)
      # clang refuses a precompiled header built without the coverage flags: its own.
      target_precompile_headers(${target} PRIVATE <torch/torch.h>)
    else()
      target_precompile_headers(${target} REUSE_FROM lcpr_torch_pch)
    endif()
  endif()
  if(LCPR_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${LCPR_UNITY_BATCH})
  endif()
endfunction()

# What the layers include: their own headers as "<layer>/<Type>.hpp" (src/) and the public API as
# "lcpr/<Type>.hpp" (include/, and the generated lcpr/Version.hpp in the build folder).
set(LCPR_INTERNAL_INCLUDE_DIRS "${CMAKE_SOURCE_DIR}/src" "${CMAKE_SOURCE_DIR}/include" "${CMAKE_BINARY_DIR}/include")

# lcpr_add_layer(NAME <dir> DEPS <targets...> [TORCH])
# One static library per layer: every .cpp of src/<dir>/ (one type per file, so adding a type is
# adding a file). TORCH marks layers whose sources include <torch/torch.h>: they get the
# precompiled header. Layers without TORCH must not include torch.
function(lcpr_add_layer)
  cmake_parse_arguments(L "TORCH" "NAME" "DEPS" ${ARGN})
  file(GLOB _srcs CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/src/${L_NAME}/*.cpp")
  if(NOT _srcs)
    # Header-only so far.
    add_library(lcpr_${L_NAME} INTERFACE)
    target_include_directories(lcpr_${L_NAME} INTERFACE ${LCPR_INTERNAL_INCLUDE_DIRS})
    target_link_libraries(lcpr_${L_NAME} INTERFACE ${L_DEPS})
    if(L_TORCH)
      target_link_libraries(lcpr_${L_NAME} INTERFACE torch)
    endif()
    return()
  endif()
  add_library(lcpr_${L_NAME} STATIC ${_srcs})
  target_include_directories(lcpr_${L_NAME} PUBLIC ${LCPR_INTERNAL_INCLUDE_DIRS})
  target_compile_options(lcpr_${L_NAME} PRIVATE ${LCPR_WARNINGS})
  target_link_libraries(lcpr_${L_NAME} PUBLIC ${L_DEPS})
  if(L_TORCH)
    target_link_libraries(lcpr_${L_NAME} PUBLIC torch)
    lcpr_torch_sources(lcpr_${L_NAME})
  endif()
endfunction()

# The environment every test runs in: where ../shared, the build and the sources are.
function(lcpr_test_env out)
  set(${out} "LCPR_SHARED_DIR=${LCPR_SHARED_DIR};LCPR_BINARY_DIR=${CMAKE_BINARY_DIR};LCPR_SOURCE_DIR=${CMAKE_SOURCE_DIR}" PARENT_SCOPE)
endfunction()

# lcpr_add_test(<name> SOURCES... DEPS ...): one GoogleTest executable, its tests registered with CTest.
function(lcpr_add_test)
  cmake_parse_arguments(T "TORCH" "NAME" "DEPS;SOURCES;LABELS" ${ARGN})
  if(T_TORCH)
    list(APPEND T_SOURCES "${CMAKE_SOURCE_DIR}/tests/support/AsanTensorCacheInit.cpp")
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  set_target_properties(${T_NAME} PROPERTIES LCPR_LABELS "${T_LABELS}")
  target_compile_options(${T_NAME} PRIVATE ${LCPR_WARNINGS})
  target_include_directories(${T_NAME} PRIVATE "${CMAKE_SOURCE_DIR}/tests")
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} lcpr_testsupport GTest::gtest GTest::gmock)
  if(T_TORCH)
    target_link_libraries(${T_NAME} PRIVATE lcpr_model)  # AsanTensorCacheInit.cpp
    lcpr_torch_sources(${T_NAME})
  endif()
  lcpr_test_env(_env)
  set(_discovery 120)
  if(LCPR_SANITIZE)
    list(APPEND _env ${LCPR_SANITIZER_ENV})
    set(_discovery 600)  # listing the tests starts LibTorch under ASan
  endif()
  if(NOT LCPR_CTEST_PER_SUITE)
    gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT ${_discovery}
      PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "${_env}")
    return()
  endif()
  # One CTest entry per GoogleTest suite (TEST/TEST_F/TEST_P(<suite>, ...) at the start of a line
  # in the sources; parameterised instances are <prefix>/<suite>.*), each a process of its own.
  # Under ASan a process that loads LibTorch takes about 2 s to start: per test, that was a
  # quarter of the sanitized run. The suites of the slow layers start first (COST).
  set(_suites "")
  foreach(_src IN LISTS T_SOURCES)
    file(STRINGS "${_src}" _lines REGEX "^TEST(_F|_P)?\\([A-Za-z0-9_]+,")
    foreach(_line IN LISTS _lines)
      string(REGEX REPLACE "^TEST(_F|_P)?\\(([A-Za-z0-9_]+),.*" "\\2" _suite "${_line}")
      list(APPEND _suites "${_suite}")
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES _suites)
  if(NOT _suites)
    message(FATAL_ERROR "${T_NAME}: no TEST(<suite>, ...) at the start of a line in its sources")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${T_SOURCES})
  set(_cost 1)
  if(T_LABELS MATCHES "^(train|eval)$")
    set(_cost 100)
  elseif(T_LABELS MATCHES "^(model|checkpoint|pipeline|cli)$")
    set(_cost 10)
  endif()
  set(_patterns "")
  foreach(_suite IN LISTS _suites)
    add_test(NAME "${_suite}" COMMAND ${T_NAME} "--gtest_filter=${_suite}.*:*/${_suite}.*")
    set_tests_properties("${_suite}" PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT "${_env}" COST ${_cost})
    list(APPEND _patterns "${_suite}.*" "*/${_suite}.*")
  endforeach()
  # Every test of the executable belongs to one of those suites: the tests the suites leave out
  # must list as nothing (a suite the scan missed, e.g. a TEST( split over lines, would otherwise
  # never run). GoogleTest lists a suite as "<suite>." on a line of its own.
  list(JOIN _patterns ":" _all)
  add_test(NAME "${T_NAME}.EveryTestInARegisteredSuite" COMMAND ${T_NAME} --gtest_list_tests "--gtest_filter=-${_all}")
  set_tests_properties("${T_NAME}.EveryTestInARegisteredSuite" PROPERTIES LABELS "${T_LABELS}"
    ENVIRONMENT "${_env}" FAIL_REGULAR_EXPRESSION "[A-Za-z0-9_]\\.")
endfunction()

# lcpr_add_capped_cpu_tests(<executable> ISA <oneDNN ISA> SUITES...): those suites of a test
# executable run once more with ONEDNN_MAX_CPU_ISA=<ISA>, as CTest entries "<suite>.On<ISA>".
# oneDNN then runs that ISA's kernels and lcpr chooses as on such a CPU (src/core/CpuFeatures.hpp),
# so that the CPU-dependent paths of a machine kind we do not have are tested on every machine.
# Not in the sanitizer build: the same code under the same sanitizers, twice.
function(lcpr_add_capped_cpu_tests executable)
  cmake_parse_arguments(C "" "ISA" "SUITES" ${ARGN})
  if(LCPR_SANITIZE OR NOT TARGET ${executable})
    return()
  endif()
  get_target_property(_labels ${executable} LCPR_LABELS)
  lcpr_test_env(_env)
  foreach(_suite IN LISTS C_SUITES)
    set(_name "${_suite}.On${C_ISA}")
    add_test(NAME "${_name}" COMMAND ${executable} "--gtest_filter=${_suite}.*:*/${_suite}.*")
    set_tests_properties("${_name}" PROPERTIES LABELS "${_labels};cpu-cap" COST 10
      ENVIRONMENT "${_env};ONEDNN_MAX_CPU_ISA=${C_ISA}"
      # A filter that matches nothing runs nothing and passes: the suite must have run.
      FAIL_REGULAR_EXPRESSION "\\[  PASSED  \\] 0 tests")
  endforeach()
endfunction()
