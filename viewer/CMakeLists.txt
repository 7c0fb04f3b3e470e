# The procsdf command: render, view, devices, nodes. Links core and vk_backend; only `view` uses
# GLFW, and only after it has checked for a display.
# The viewer's window-free parts (camera moves, file watching; the live-edit state machine is the
# API's LiveSession) and the commands' interrupt handling and PNG text are a library of their own,
# so the tests can link them without GLFW.
add_library(procsdf_viewer_support STATIC orbit_camera.cpp scene_watcher.cpp svg_plot.cpp interrupt.cpp)
target_include_directories(procsdf_viewer_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(procsdf_viewer_support PUBLIC procsdf_vk procsdf_core Threads::Threads)

add_executable(procsdf main.cpp render_command.cpp render_split.cpp view_command.cpp merge_command.cpp bench_command.cpp bench_scaling.cpp
               convert_command.cpp check_command.cpp schema_command.cpp)
target_link_libraries(procsdf PRIVATE procsdf_viewer_support procsdf_api procsdf_vk procsdf_core glfw Vulkan::Vulkan)
target_compile_definitions(procsdf PRIVATE PROCSDF_BENCH_SUITE_DIR="${PROJECT_SOURCE_DIR}/samples/bench"
                                           PROCSDF_VERSION="${PROJECT_VERSION}")
