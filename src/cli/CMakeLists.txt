file(GLOB _cli_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(lcpr ${_cli_srcs})
target_compile_options(lcpr PRIVATE ${LCPR_WARNINGS})
lcpr_torch_sources(lcpr)  # most commands include torch through the model and pipeline headers
target_link_libraries(lcpr PRIVATE lcpr_train lcpr_eval lcpr_synth lcpr_retrieval lcpr_pipeline lcpr_checkpoint lcpr_model lcpr_data lcpr_core CLI11::CLI11 spdlog::spdlog)
set_target_properties(lcpr PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
target_compile_definitions(lcpr PRIVATE LCPR_VERSION="${PROJECT_VERSION}")
