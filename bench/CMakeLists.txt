# Benchmark programs (Google Benchmark for kernels, runners for end-to-end stages); results and
# commands in BENCHMARKS.md. Each bench/<name>.cpp becomes the executable bench_<name>.

add_executable(bench_synth_stages synth_stages.cpp)
target_compile_options(bench_synth_stages PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_synth_stages PRIVATE lcpr_synth lcpr_data)
