# Programs that use lcpr as an installed library, as a project of your own would:
#   cmake --install <lcpr build> --prefix <prefix>
#   cmake -S examples -B <dir> -DCMAKE_PREFIX_PATH=<prefix> && cmake --build <dir>
# (with lcpr installed under /usr or /usr/local, no CMAKE_PREFIX_PATH is needed).
cmake_minimum_required(VERSION 3.20)
project(lcpr_examples LANGUAGES CXX)

find_package(lcpr 0.1 CONFIG REQUIRED)

# describe_frame: one frame's descriptor from its files.
add_executable(describe_frame describe_frame.cpp)
target_link_libraries(describe_frame PRIVATE lcpr::lcpr)

# place_search: frames described from memory, a place database built, saved, loaded and searched.
add_executable(place_search place_search.cpp)
target_link_libraries(place_search PRIVATE lcpr::lcpr)

# loop_closer: frames fed one by one to an online loop closer; verified loop closures out.
add_executable(loop_closer loop_closer.cpp)
target_link_libraries(loop_closer PRIVATE lcpr::lcpr)

foreach(t describe_frame place_search loop_closer)
  target_compile_options(${t} PRIVATE -Wall -Wextra -Wpedantic)
endforeach()
