# Benchmark programs (Google Benchmark for kernels, runners for end-to-end stages); results and
# commands in BENCHMARKS.md. Each bench/<name>.cpp becomes the executable bench_<name>.

# The LCPR forward pass at paper size.
add_executable(bench_forward forward.cpp)
target_compile_options(bench_forward PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_forward PRIVATE lcpr_model CLI11::CLI11)
lcpr_torch_sources(bench_forward)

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
# Sensor preprocessing: range projection and the six-camera pipeline on the real keyframe.
add_executable(bench_range_projection range_projection.cpp)
target_link_libraries(bench_range_projection PRIVATE lcpr_core benchmark::benchmark)
target_compile_definitions(bench_range_projection PRIVATE LCPR_SHARED_DIR="${LCPR_SHARED_DIR}")
target_compile_options(bench_range_projection PRIVATE ${LCPR_WARNINGS})
set_target_properties(bench_range_projection PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")

add_executable(bench_camera_pipeline camera_pipeline.cpp)
target_link_libraries(bench_camera_pipeline PRIVATE lcpr_data lcpr_core benchmark::benchmark)
target_compile_definitions(bench_camera_pipeline PRIVATE LCPR_SHARED_DIR="${LCPR_SHARED_DIR}")
target_compile_options(bench_camera_pipeline PRIVATE ${LCPR_WARNINGS})
set_target_properties(bench_camera_pipeline PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
add_executable(bench_synth_stages synth_stages.cpp)
target_compile_options(bench_synth_stages PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_synth_stages PRIVATE lcpr_synth lcpr_data)
add_executable(bench_checkpoint_io checkpoint_io.cpp)
target_link_libraries(bench_checkpoint_io PRIVATE lcpr_checkpoint benchmark::benchmark)
target_compile_definitions(bench_checkpoint_io PRIVATE LCPR_DEFAULT_SHARED_DIR="${LCPR_SHARED_DIR}")
target_compile_options(bench_checkpoint_io PRIVATE ${LCPR_WARNINGS})
lcpr_torch_sources(bench_checkpoint_io)
add_executable(bench_retrieval retrieval.cpp)
target_compile_options(bench_retrieval PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_retrieval PRIVATE lcpr_retrieval CLI11::CLI11)

# Raw files -> descriptors through DescriptorPipeline against the network alone.
add_executable(bench_streaming streaming.cpp)
target_compile_options(bench_streaming PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_streaming PRIVATE lcpr_pipeline lcpr_data lcpr_model CLI11::CLI11)
lcpr_torch_sources(bench_streaming)
# bf16 vs fp32 and fast vs exact images, measured on the descriptor.
add_executable(bench_descriptor_quality descriptor_quality.cpp)
target_compile_options(bench_descriptor_quality PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_descriptor_quality PRIVATE lcpr_pipeline lcpr_data lcpr_model lcpr_core CLI11::CLI11)
lcpr_torch_sources(bench_descriptor_quality)
# The training step, configurations alternated (BENCHMARKS.md "Training step").
add_executable(bench_train_step train_step.cpp)
target_compile_options(bench_train_step PRIVATE ${LCPR_WARNINGS})
target_link_libraries(bench_train_step PRIVATE lcpr_train lcpr_model CLI11::CLI11)
lcpr_torch_sources(bench_train_step)
