# Benchmark programs (Google Benchmark for kernels, runners for end-to-end stages); results and
# commands in BENCHMARKS.md. Each bench/<name>.cpp becomes the executable bench_<name>.

add_executable(bench_retrieval retrieval.cpp)
target_compile_options(bench_retrieval PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_retrieval PRIVATE lcpr_retrieval CLI11::CLI11)
