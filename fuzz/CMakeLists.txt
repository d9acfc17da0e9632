# libFuzzer targets (clang only; LCPR_BUILD_FUZZERS turns on LCPR_SANITIZE, so every target and
# the layers it reads with run under ASan + UBSan). Each fuzz/<name>.cpp becomes fuzz_<name>;
# `make fuzz` (scripts/fuzz.sh) runs each on its seed corpus fuzz/corpus/<name>/.
#
#   CXX=clang++-14 CC=clang-14 cmake -S . -B build-sanitize -G Ninja -DLCPR_BUILD_FUZZERS=ON
#   cmake --build build-sanitize --target fuzz_nuscenes_table
#   ./build-sanitize/fuzz/fuzz_nuscenes_table -max_total_time=60 fuzz/corpus/nuscenes_table
#
# Coverage instrumentation (-fsanitize=fuzzer-no-link) for the layers the readers live in, so
# libFuzzer is guided by our code. The same libraries serve the sanitizer build's tests: the ASan
# runtime provides no-op coverage callbacks for executables linked without libFuzzer.
foreach(_lib ${LCPR_FUZZ_COVERAGE_TARGETS})
  get_target_property(_type ${_lib} TYPE)
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    target_compile_options(${_lib} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endforeach()

# lcpr_add_fuzzer(<name> <libraries...>)
function(lcpr_add_fuzzer name)
  add_executable(fuzz_${name} ${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE ${LCPR_WARNINGS} -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} -fsanitize=fuzzer)
  set_property(GLOBAL APPEND PROPERTY LCPR_FUZZERS fuzz_${name})
endfunction()

lcpr_add_fuzzer(pcd_bin lcpr_data lcpr_core)                 # .pcd.bin + range projection
lcpr_add_fuzzer(jpeg lcpr_data)                              # JPEG decode (libjpeg-turbo)
lcpr_add_fuzzer(nuscenes_table lcpr_data)                    # one JSON table, every row getter
lcpr_add_fuzzer(nuscenes_dataset lcpr_data)                  # a version folder's seven tables
lcpr_add_fuzzer(splits_file lcpr_data)                       # lcpr prepare's splits file
lcpr_add_fuzzer(npy lcpr_data)                               # .npy arrays
lcpr_add_fuzzer(place_database lcpr_retrieval lcpr_data)     # the place database file
lcpr_add_fuzzer(checkpoint_unpickler lcpr_checkpoint)        # one pickle
lcpr_add_fuzzer(checkpoint_container lcpr_checkpoint)        # a whole torch.save file
# `lcpr index`'s token list and settings JSON: the reader lives in the CLI, compiled in here.
lcpr_add_fuzzer(place_inputs lcpr_retrieval lcpr_data)
target_sources(fuzz_place_inputs PRIVATE ${PROJECT_SOURCE_DIR}/src/cli/PlaceInputs.cpp)
# `lcpr train --config`: the reader is torch-free but lives in the (torch) train layer; its two
# sources (and the mining settings they check) are compiled in here with coverage, the rest comes from the layers below.
lcpr_add_fuzzer(train_config lcpr_model lcpr_core lcpr_data yaml-cpp)
target_sources(fuzz_train_config PRIVATE ${PROJECT_SOURCE_DIR}/src/train/TrainConfigFile.cpp
                                         ${PROJECT_SOURCE_DIR}/src/train/TrainSettings.cpp
                                         ${PROJECT_SOURCE_DIR}/src/train/TrainingSpeedups.cpp
                                         ${PROJECT_SOURCE_DIR}/src/train/TripletMiner.cpp)
# --calibration's int8 calibration file: the torch-free reader of the runtime layer, compiled in.
lcpr_add_fuzzer(int8_calibration lcpr_data lcpr_core)
target_sources(fuzz_int8_calibration PRIVATE ${PROJECT_SOURCE_DIR}/src/runtime/Int8Calibration.cpp)
# --layout measured's cache of timed layouts (data layer), with the inference layout names it checks
# against (torch-free, of the model layer, compiled in).
lcpr_add_fuzzer(layout_cache lcpr_data lcpr_core)
target_sources(fuzz_layout_cache PRIVATE ${PROJECT_SOURCE_DIR}/src/model/InferenceLayout.cpp)
# The whole `lcpr` command line (the CLI's objects, built once for the lcpr executable).
lcpr_add_fuzzer(cli_options lcpr_cli)
lcpr_add_fuzzer(run_comparison lcpr_data lcpr_core)
target_sources(fuzz_run_comparison PRIVATE ${PROJECT_SOURCE_DIR}/src/eval/RunComparison.cpp
                                           ${PROJECT_SOURCE_DIR}/src/eval/TrainingLog.cpp
                                           ${PROJECT_SOURCE_DIR}/src/eval/ReportStyle.cpp
                                           ${PROJECT_SOURCE_DIR}/src/eval/SvgAxis.cpp
                                           ${PROJECT_SOURCE_DIR}/src/eval/SvgLineChart.cpp)

get_property(_fuzzers GLOBAL PROPERTY LCPR_FUZZERS)
add_custom_target(fuzzers DEPENDS ${_fuzzers})
