# Finds every dependency procsdf uses, all from Debian 12 packages (scripts/setup.sh installs them).
# Order matters: glslang's config needs Threads::Threads, and SPIRV-Cross's per-module configs
# do not pull in their own dependencies, so core must be found before the modules built on it.

find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED)            # loader and headers only; its glslang component is broken
find_package(glslang CONFIG REQUIRED)    # glslang::glslang, glslang::SPIRV, resource limits
find_package(spirv_cross_core CONFIG REQUIRED)
find_package(spirv_cross_glsl CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(glfw3 CONFIG REQUIRED)
if(PROCSDF_BUILD_TESTS)
  find_package(doctest CONFIG REQUIRED)
endif()

find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
add_library(procsdf_stb INTERFACE)
target_include_directories(procsdf_stb SYSTEM INTERFACE ${STB_INCLUDE_DIR})

find_program(GLSLANG_VALIDATOR glslangValidator)
