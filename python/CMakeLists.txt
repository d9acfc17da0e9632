# The Python module `lcpr` (pybind11, Debian's pybind11-dev) for Debian's /usr/bin/python3: built
# into <build>/python, so `PYTHONPATH=<build>/python /usr/bin/python3 -c "import lcpr"` works from
# the build tree.
set(Python_EXECUTABLE /usr/bin/python3)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)
# NO_EXTRAS: no link-time optimisation or stripping (the libraries it links are built without LTO).
pybind11_add_module(lcpr_python MODULE NO_EXTRAS lcpr_module.cpp)
set_target_properties(lcpr_python PROPERTIES OUTPUT_NAME lcpr LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/python")
target_compile_options(lcpr_python PRIVATE ${LCPR_WARNINGS})
# The module is over the public API (torch-free headers) and the splits file reader.
target_link_libraries(lcpr_python PRIVATE lcpr_runtime lcpr_data)
