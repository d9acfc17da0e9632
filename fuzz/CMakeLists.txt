# libFuzzer targets (clang-14, -fsanitize=fuzzer,address,undefined). Each fuzz/<name>.cpp
# becomes fuzz_<name>.

# The place database and .npy readers (retrieval and data layers). Seed corpora: corpus/db (the
# first byte of each input selects "reseal the checksums first"), corpus/npy.
# Coverage instrumentation for the layers these readers live in (the fuzz build is clang-only).
foreach(_lib lcpr_core lcpr_data lcpr_retrieval)
  target_compile_options(${_lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()
foreach(_name place_database npy)
  add_executable(fuzz_${_name} ${_name}.cpp)
  target_compile_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${_name} PRIVATE lcpr_retrieval lcpr_data -fsanitize=fuzzer)
endforeach()
