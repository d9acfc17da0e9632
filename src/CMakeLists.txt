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
#   runtime     the front door for users of the library: a checkpoint in, a network ready for inference
#   cli         the lcpr executable (python/: the Python module)
lcpr_add_layer(NAME core DEPS Threads::Threads)
lcpr_add_layer(NAME data DEPS lcpr_core nlohmann_json::nlohmann_json PkgConfig::TURBOJPEG)
lcpr_add_layer(NAME model DEPS lcpr_core TORCH)
lcpr_add_layer(NAME checkpoint DEPS lcpr_model lcpr_data ZLIB::ZLIB TORCH)
lcpr_add_layer(NAME retrieval DEPS lcpr_core lcpr_data faiss OpenMP::OpenMP_CXX ZLIB::ZLIB nlohmann_json::nlohmann_json)
lcpr_add_layer(NAME synth DEPS lcpr_core lcpr_data nlohmann_json::nlohmann_json PNG::PNG Threads::Threads)
lcpr_add_layer(NAME pipeline DEPS lcpr_core lcpr_data lcpr_model TORCH)
lcpr_add_layer(NAME eval DEPS lcpr_core lcpr_data lcpr_model lcpr_pipeline lcpr_retrieval TORCH)
lcpr_add_layer(NAME train DEPS lcpr_core lcpr_data lcpr_model lcpr_pipeline lcpr_checkpoint lcpr_retrieval lcpr_eval
               yaml-cpp nlohmann_json::nlohmann_json TORCH)
lcpr_add_layer(NAME runtime DEPS lcpr_core lcpr_model lcpr_checkpoint nlohmann_json::nlohmann_json TORCH)
# c10d: ProcessGroupGloo's header is guarded by USE_C10D_GLOO (libtorch itself has Gloo; the headers
# need libgloo-dev). NCCL only with a LibTorch built with CUDA (Debian's is CPU-only): -DLCPR_WITH_NCCL=ON.
target_compile_definitions(lcpr_train PRIVATE USE_C10D_GLOO)
if(LCPR_WITH_NCCL)
  target_compile_definitions(lcpr_train PRIVATE USE_C10D_NCCL LCPR_WITH_NCCL)
endif()

add_subdirectory(cli)
