# Layers, bottom up (one static library each; every .cpp of src/<layer>/ belongs to it).
#   core        geometry, image resampling, metrics, split protocol: plain structs, no files, no torch
#   data        nuScenes tables, sensor files (.pcd.bin, JPEG), splits files, Frame loading
#   model       the LCPR network in LibTorch (tensors in, descriptors out; no files)
#   checkpoint  PyTorch checkpoint files (our unpickler and zip/legacy reader; writer)
#   retrieval   place database and FAISS indexes
#   pipeline    raw files -> descriptors: loader threads ahead of the network, experiment hooks
#   synth       the synthetic nuScenes-format world
#   eval        evaluation protocol, robustness experiments, reports
#   train       the triplet training protocol, distributed training
#   loop        loop closure: LiDAR registration of candidates (Open3D), loop edges and their files
#   runtime     the front door for users of the library: the public API of include/lcpr/ (a checkpoint
#               in, descriptors of frames out; the place database)
#   cli         the lcpr executable (python/: the Python module)
lcpr_add_layer(NAME core DEPS Threads::Threads)
lcpr_add_layer(NAME data DEPS lcpr_core nlohmann_json::nlohmann_json PkgConfig::TURBOJPEG)
lcpr_add_layer(NAME model DEPS lcpr_core TORCH)
lcpr_add_layer(NAME checkpoint DEPS lcpr_core lcpr_data ZLIB::ZLIB TORCH)
lcpr_add_layer(NAME retrieval DEPS lcpr_core lcpr_data faiss OpenMP::OpenMP_CXX ZLIB::ZLIB nlohmann_json::nlohmann_json)
lcpr_add_layer(NAME synth DEPS lcpr_core lcpr_data nlohmann_json::nlohmann_json PNG::PNG Threads::Threads)
lcpr_add_layer(NAME pipeline DEPS lcpr_core lcpr_data lcpr_model TORCH)
lcpr_add_layer(NAME loop DEPS lcpr_core lcpr_data Open3D::Open3D nlohmann_json::nlohmann_json)
lcpr_add_layer(NAME eval DEPS lcpr_core lcpr_data lcpr_model lcpr_pipeline lcpr_retrieval lcpr_loop TORCH)
lcpr_add_layer(NAME train DEPS lcpr_core lcpr_data lcpr_model lcpr_pipeline lcpr_checkpoint lcpr_retrieval
               yaml-cpp nlohmann_json::nlohmann_json TORCH)
lcpr_add_layer(NAME runtime DEPS lcpr_core lcpr_data lcpr_model lcpr_checkpoint lcpr_pipeline lcpr_retrieval lcpr_loop
               nlohmann_json::nlohmann_json TORCH)
# c10d: ProcessGroupGloo's header is guarded by USE_C10D_GLOO (libtorch itself has Gloo; the headers
# need libgloo-dev). NCCL only with a LibTorch built with CUDA (Debian's is CPU-only): -DLCPR_WITH_NCCL=ON.
target_compile_definitions(lcpr_train PRIVATE USE_C10D_GLOO)
# The one-pass Adam: sqrt vectorises without errno; no contraction into FMA, so that each CPU's
# compiled version rounds alike (src/train/AdamKernel.cpp).
set_source_files_properties(train/AdamKernel.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off"
                            SKIP_UNITY_BUILD_INCLUSION ON SKIP_PRECOMPILE_HEADERS ON)
if(LCPR_WITH_NCCL)
  target_compile_definitions(lcpr_train PRIVATE USE_C10D_NCCL LCPR_WITH_NCCL)
endif()

add_subdirectory(cli)

# The installable library, lcpr::lcpr: one shared object whose interface is the torch-free public
# headers of include/lcpr/ (runtime's objects whole, and what they use of the layers below);
# LibTorch, FAISS and the rest are its private dependencies, so a consumer compiles against our
# headers alone. cmake/LcprInstall.cmake installs it with its package configuration.
if(LCPR_BUILD_LIBRARY)
  add_library(lcpr_library SHARED "${CMAKE_SOURCE_DIR}/cmake/SharedLibrary.cpp")
  target_compile_options(lcpr_library PRIVATE ${LCPR_WARNINGS})
  target_link_libraries(lcpr_library PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,lcpr_runtime>")
  target_include_directories(lcpr_library PUBLIC
    "$<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include;${CMAKE_BINARY_DIR}/include>"
    "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  target_compile_features(lcpr_library INTERFACE cxx_std_17)
  set_target_properties(lcpr_library PROPERTIES OUTPUT_NAME lcpr EXPORT_NAME lcpr
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
  add_library(lcpr::lcpr ALIAS lcpr_library)
endif()
