# Benchmark programs (Google Benchmark for kernels, runners for end-to-end stages); results and
# commands in BENCHMARKS.md. Each bench/<name>.cpp becomes the executable bench_<name>.

# The LCPR forward pass at paper size (issue 3 / issue 7).
add_executable(bench_forward forward.cpp)
target_compile_options(bench_forward PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_forward PRIVATE lcpr_model CLI11::CLI11)
if(LCPR_USE_PCH)
  target_precompile_headers(bench_forward PRIVATE <torch/torch.h>)
endif()
