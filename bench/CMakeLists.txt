# Benchmark programs (Google Benchmark for kernels, runners for end-to-end stages); results and
# commands in BENCHMARKS.md. Each bench/<name>.cpp becomes the executable bench_<name>.

add_executable(bench_checkpoint_io checkpoint_io.cpp)
target_link_libraries(bench_checkpoint_io PRIVATE lcpr_checkpoint benchmark::benchmark)
target_compile_definitions(bench_checkpoint_io PRIVATE LCPR_DEFAULT_SHARED_DIR="${LCPR_SHARED_DIR}")
target_compile_options(bench_checkpoint_io PRIVATE ${LCPR_WARNINGS})
