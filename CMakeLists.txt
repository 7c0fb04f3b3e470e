cmake_minimum_required(VERSION 3.20)
project(procsdf VERSION 0.1.0 LANGUAGES C CXX)

# procsdf: a node-graph signed-distance-field renderer. Layers are targets:
#   core        scene model, loader, node table, CPU evaluator, GLSL generator (no Vulkan, no GLFW)
#   vk_backend  Vulkan device, glslang compiler, SPIRV-Cross reflection, tiled renderer (links core)
#   procsdf_api the embedding API, procsdf/procsdf.h (api/; procsdf::procsdf when installed)
#   procsdf     the command (viewer/), links the API

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PROCSDF_BUILD_TESTS "Build the doctest suite" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(ProcsdfDependencies)
include(EmbedGlsl)

add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

# Every target under AddressSanitizer and UndefinedBehaviorSanitizer (scripts/test-sanitizers.sh builds
# build-san/ so, and the fuzzers share that build). A UBSan report aborts, so a test fails on it.
# UBSan's vptr check needs typeinfo, which glslang (built without RTTI) lacks, so it is on only in
# core, which never sees a glslang class.
option(PROCSDF_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(PROCSDF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(vk_backend)
add_subdirectory(api)
add_subdirectory(viewer)
include(ProcsdfInstall)

if(PROCSDF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# libFuzzer targets for the scene loader, the .procsdf importer and the custom GLSL parser (clang
# and PROCSDF_SANITIZE only; scripts/fuzz.sh builds and runs them in build-san/).
option(PROCSDF_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(PROCSDF_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
