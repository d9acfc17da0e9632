# Shared helpers for every test executable: where ../shared is, temporary folders, running the
# lcpr binary and Debian's /usr/bin/python3.
add_library(lcpr_testsupport STATIC support/TestEnv.cpp support/TestMain.cpp)
target_include_directories(lcpr_testsupport PUBLIC "${CMAKE_SOURCE_DIR}/tests" "${CMAKE_SOURCE_DIR}/src")
target_compile_options(lcpr_testsupport PRIVATE ${LCPR_WARNINGS})
target_link_libraries(lcpr_testsupport PUBLIC GTest::gtest lcpr_core)
target_compile_definitions(lcpr_testsupport PRIVATE
  LCPR_DEFAULT_SHARED_DIR="${LCPR_SHARED_DIR}" LCPR_DEFAULT_BINARY_DIR="${CMAKE_BINARY_DIR}"
  LCPR_DEFAULT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# One test executable per layer: every tests/<layer>/*.cpp becomes part of test_<layer>.
# TORCH layers get the precompiled torch header.
function(lcpr_layer_tests layer)
  cmake_parse_arguments(A "TORCH" "" "DEPS" ${ARGN})
  file(GLOB _t CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp")
  if(NOT _t)
    return()
  endif()
  if(A_TORCH)
    lcpr_add_test(NAME test_${layer} SOURCES ${_t} DEPS ${A_DEPS} LABELS ${layer} TORCH)
  else()
    lcpr_add_test(NAME test_${layer} SOURCES ${_t} DEPS ${A_DEPS} LABELS ${layer})
  endif()
  # Tests that run the CLI need it built.
  add_dependencies(test_${layer} lcpr)
endfunction()

lcpr_layer_tests(core DEPS lcpr_core)
lcpr_layer_tests(data DEPS lcpr_data)
lcpr_layer_tests(model DEPS lcpr_model TORCH)
lcpr_layer_tests(checkpoint DEPS lcpr_checkpoint TORCH)
lcpr_layer_tests(retrieval DEPS lcpr_retrieval)
lcpr_layer_tests(synth DEPS lcpr_synth lcpr_data)
lcpr_layer_tests(eval DEPS lcpr_eval TORCH)
lcpr_layer_tests(train DEPS lcpr_train TORCH)
lcpr_layer_tests(cli DEPS lcpr_core)
