# libFuzzer targets (clang-14, -fsanitize=fuzzer,address,undefined). Each fuzz/<name>.cpp
# becomes fuzz_<name>.

# Configure with clang and the sanitizers, e.g.
#   CXX=clang++-14 CC=clang-14 cmake -S . -B build-fuzz -G Ninja -DLCPR_BUILD_FUZZERS=ON -DLCPR_SANITIZE=ON
#   cmake --build build-fuzz --target fuzz_nuscenes_table && ./build-fuzz/fuzz/fuzz_nuscenes_table -max_total_time=60
add_executable(fuzz_nuscenes_table nuscenes_table.cpp)
target_compile_options(fuzz_nuscenes_table PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_nuscenes_table PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_nuscenes_table PRIVATE lcpr_data)
