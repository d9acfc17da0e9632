# libFuzzer targets (clang-14, -fsanitize=fuzzer,address,undefined). Each fuzz/<name>.cpp
# becomes fuzz_<name>.
