# Programs that embed procsdf, built against an installed procsdf:
#   cmake -S samples/embedding -B build-samples -DCMAKE_PREFIX_PATH=<procsdf's install prefix>
# The test suite builds them this way (tests/install_test.cmake).
cmake_minimum_required(VERSION 3.20)
project(procsdf_embedding_samples LANGUAGES CXX)
# No C++ standard set here on purpose: procsdf::procsdf brings the one its headers need
# (cxx_std_20), and the install test checks that a consumer with the compiler's default builds.

find_package(procsdf 0.1 CONFIG REQUIRED)

add_executable(minimal minimal.cpp)      # load or build a scene, render, save a PNG
target_link_libraries(minimal PRIVATE procsdf::procsdf)
add_executable(animation animation.cpp)  # move a parameter over frames, write a PNG sequence
target_link_libraries(animation PRIVATE procsdf::procsdf)
add_executable(custom_node custom_node.cpp)  # a custom GLSL node type from a string
target_link_libraries(custom_node PRIVATE procsdf::procsdf)
add_executable(live_edit live_edit.cpp)  # a LiveSession: a structural edit shown at once, then its own kernel
target_link_libraries(live_edit PRIVATE procsdf::procsdf)
