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
    target_include_directories(lcpr_${L_NAME} INTERFACE "${CMAKE_SOURCE_DIR}/src")
    target_link_libraries(lcpr_${L_NAME} INTERFACE ${L_DEPS})
    if(L_TORCH)
      target_link_libraries(lcpr_${L_NAME} INTERFACE torch)
    endif()
    return()
  endif()
  add_library(lcpr_${L_NAME} STATIC ${_srcs})
  target_include_directories(lcpr_${L_NAME} PUBLIC "${CMAKE_SOURCE_DIR}/src")
  target_compile_options(lcpr_${L_NAME} PRIVATE ${LCPR_WARNINGS})
  target_link_libraries(lcpr_${L_NAME} PUBLIC ${L_DEPS})
  if(L_TORCH)
    target_link_libraries(lcpr_${L_NAME} PUBLIC torch)
    if(LCPR_USE_PCH)
      target_precompile_headers(lcpr_${L_NAME} PRIVATE <torch/torch.h>)
    endif()
  endif()
endfunction()

# lcpr_add_test(<name> SOURCES... DEPS ...): one GoogleTest executable, its tests registered with CTest.
function(lcpr_add_test)
  cmake_parse_arguments(T "TORCH" "NAME" "DEPS;SOURCES;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_compile_options(${T_NAME} PRIVATE ${LCPR_WARNINGS})
  target_include_directories(${T_NAME} PRIVATE "${CMAKE_SOURCE_DIR}/tests")
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} lcpr_testsupport GTest::gtest GTest::gmock)
  if(T_TORCH AND LCPR_USE_PCH)
    target_precompile_headers(${T_NAME} PRIVATE <torch/torch.h>)
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS "${T_LABELS}"
    ENVIRONMENT "LCPR_SHARED_DIR=${LCPR_SHARED_DIR};LCPR_BINARY_DIR=${CMAKE_BINARY_DIR};LCPR_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endfunction()
