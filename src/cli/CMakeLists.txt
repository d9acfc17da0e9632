# The commands as an object library: the lcpr executable is main.cpp over them, and the
# command-line fuzz target (fuzz/cli_options.cpp) parses the same command tree.
file(GLOB _cli_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(REMOVE_ITEM _cli_srcs "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp")
add_library(lcpr_cli OBJECT ${_cli_srcs})
target_compile_options(lcpr_cli PRIVATE ${LCPR_WARNINGS})
lcpr_torch_sources(lcpr_cli)  # most commands include torch through the model and pipeline headers
target_link_libraries(lcpr_cli PUBLIC lcpr_runtime lcpr_train lcpr_eval lcpr_loop lcpr_synth lcpr_retrieval lcpr_pipeline lcpr_checkpoint lcpr_model lcpr_data lcpr_core CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(lcpr_cli PRIVATE LCPR_VERSION="${PROJECT_VERSION}")

add_executable(lcpr main.cpp)
target_compile_options(lcpr PRIVATE ${LCPR_WARNINGS})
lcpr_torch_sources(lcpr)  # main.cpp catches LibTorch's c10::Error
target_link_libraries(lcpr PRIVATE lcpr_cli)
set_target_properties(lcpr PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
