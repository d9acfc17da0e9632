# Benchmark programs (Google Benchmark for kernels, runners for end-to-end stages); results and
# commands in BENCHMARKS.md. Each bench/<name>.cpp becomes the executable bench_<name>.

# The LCPR forward pass at paper size (issue 3 / issue 7).
add_executable(bench_forward forward.cpp)
target_compile_options(bench_forward PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_forward PRIVATE lcpr_model CLI11::CLI11)
if(LCPR_USE_PCH)
  target_precompile_headers(bench_forward PRIVATE <torch/torch.h>)
endif()

# nuScenes tables (BENCHMARKS.md "nuScenes tables"): a generator of trainval-size tables and the loader run.
add_executable(bench_nuscenes_tables_gen nuscenes_tables_gen.cpp)
target_compile_options(bench_nuscenes_tables_gen PRIVATE ${LCPR_WARNINGS})
add_executable(bench_nuscenes_load nuscenes_load.cpp)
target_compile_options(bench_nuscenes_load PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_nuscenes_load PRIVATE lcpr_data)

# Split protocol on a boston-seaport-sized location (BENCHMARKS.md "Split protocol").
add_executable(bench_split_protocol split_protocol.cpp)
target_compile_options(bench_split_protocol PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_split_protocol PRIVATE lcpr_core benchmark::benchmark)
