# The procsdf command: render, devices, nodes. Links core and vk_backend.
add_executable(procsdf main.cpp render_command.cpp)
target_link_libraries(procsdf PRIVATE procsdf_vk procsdf_core)
