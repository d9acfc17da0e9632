# Shared helpers for every test executable: where ../shared is, temporary folders, running the
# lcpr binary and Debian's /usr/bin/python3.
add_library(lcpr_testsupport STATIC support/TestEnv.cpp support/TestMain.cpp)
target_include_directories(lcpr_testsupport PUBLIC "${CMAKE_SOURCE_DIR}/tests" "${CMAKE_SOURCE_DIR}/src")
target_compile_options(lcpr_testsupport PRIVATE ${LCPR_WARNINGS})
target_link_libraries(lcpr_testsupport PUBLIC GTest::gtest lcpr_core)
target_compile_definitions(lcpr_testsupport PRIVATE
  LCPR_DEFAULT_SHARED_DIR="${LCPR_SHARED_DIR}" LCPR_DEFAULT_BINARY_DIR="${CMAKE_BINARY_DIR}"
  LCPR_DEFAULT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Torch test support: the parity fixtures (weights from init_plan.tsv, cases.json inputs). Link it
# (add it to DEPS below) from every test executable that compares the network with the reference.
add_library(lcpr_testsupport_model STATIC support/ParityFixtures.cpp)
target_compile_options(lcpr_testsupport_model PRIVATE ${LCPR_WARNINGS})
target_link_libraries(lcpr_testsupport_model PUBLIC lcpr_testsupport lcpr_model nlohmann_json::nlohmann_json)
lcpr_torch_sources(lcpr_testsupport_model)

# One test executable per layer: every tests/<layer>/*.cpp becomes part of test_<layer>.
# TORCH layers get the shared precompiled torch header and the unity build (lcpr_torch_sources).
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
  # Tests that run the CLI need it built. CI's sanitizer stage turns this off and leaves those
  # tests out (Makefile SANITIZE_LAYERS), so that it builds only the layers it tests.
  if(LCPR_TESTS_BUILD_CLI)
    add_dependencies(test_${layer} lcpr)
  endif()
endfunction()

lcpr_layer_tests(core DEPS lcpr_core)
lcpr_layer_tests(data DEPS lcpr_data)
lcpr_layer_tests(model DEPS lcpr_model lcpr_testsupport_model TORCH)
lcpr_layer_tests(checkpoint DEPS lcpr_checkpoint TORCH)
lcpr_layer_tests(retrieval DEPS lcpr_retrieval)
lcpr_layer_tests(synth DEPS lcpr_synth lcpr_data)
lcpr_layer_tests(pipeline DEPS lcpr_pipeline lcpr_testsupport_model TORCH)
lcpr_layer_tests(eval DEPS lcpr_eval lcpr_checkpoint lcpr_synth lcpr_testsupport_model TORCH)
lcpr_layer_tests(train DEPS lcpr_train lcpr_eval TORCH)
lcpr_layer_tests(loop DEPS lcpr_loop lcpr_synth lcpr_data)
lcpr_layer_tests(runtime DEPS lcpr_runtime TORCH)
lcpr_layer_tests(cli DEPS lcpr_core)
lcpr_layer_tests(layout DEPS lcpr_core)
# The benchmark programs' error policy (not in builds without them, e.g. the sanitizer build).
if(LCPR_BUILD_BENCHMARKS)
  lcpr_layer_tests(bench DEPS lcpr_core)
  add_dependencies(test_bench bench_forward bench_train_step)
endif()
# The Python module against the CLI (not in builds without the module, e.g. the sanitizer build).
if(LCPR_BUILD_PYTHON)
  lcpr_layer_tests(python DEPS lcpr_checkpoint lcpr_synth lcpr_data TORCH)
  add_dependencies(test_python lcpr_python)
endif()
# The installed library: cmake --install, then examples/ built against the prefix (needs what is
# installed built: the library, the program and the Python module).
if(LCPR_BUILD_LIBRARY AND LCPR_BUILD_PYTHON)
  lcpr_layer_tests(install DEPS lcpr_checkpoint lcpr_synth lcpr_retrieval lcpr_data TORCH)
  add_dependencies(test_install lcpr_library lcpr_python)
endif()

# The suites whose paths depend on the CPU's instruction sets (inference layout, bf16 refusal, int8,
# training speed-ups, lcpr's own AVX2 kernels), once more as on an AVX2-only CPU.
lcpr_add_capped_cpu_tests(test_core ISA AVX2 SUITES CpuFeatures PilResize RangeProjection)
lcpr_add_capped_cpu_tests(test_retrieval ISA AVX2 SUITES ExactScan)
lcpr_add_capped_cpu_tests(test_model ISA AVX2 SUITES Parity ReducedPrecision Int8 TrainMode)
lcpr_add_capped_cpu_tests(test_pipeline ISA AVX2 SUITES DescriptorPipeline)
lcpr_add_capped_cpu_tests(test_train ISA AVX2 SUITES TrainingSpeedups TrainingLayoutChoice)
