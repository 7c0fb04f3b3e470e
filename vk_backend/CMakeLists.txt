# vk_backend: Vulkan device and resources, glslang compile, SPIRV-Cross reflection, tiled renderer.
# Knows Vulkan, glslang and SPIRV-Cross; nothing about JSON. Their headers stay inside src/.
file(GLOB PROCSDF_VK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(procsdf_vk STATIC ${PROCSDF_VK_SOURCES})
add_library(procsdf::vk_backend ALIAS procsdf_vk)
target_include_directories(procsdf_vk PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(procsdf_vk
  PUBLIC procsdf_core
  PRIVATE Vulkan::Vulkan glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits
          spirv-cross-core spirv-cross-glsl Threads::Threads)
set_target_properties(procsdf_vk PROPERTIES POSITION_INDEPENDENT_CODE ON)
