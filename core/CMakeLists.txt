# core: scene model, node table, loader/saver, CPU evaluator, GLSL generator, image output.
# Knows files, graphs and GLSL text; never a device or a window.
file(GLOB PROCSDF_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(procsdf_core STATIC ${PROCSDF_CORE_SOURCES})
add_library(procsdf::core ALIAS procsdf_core)
target_include_directories(procsdf_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Header-only private dependencies stay out of the installed package (cmake/ProcsdfInstall.cmake).
target_link_libraries(procsdf_core PUBLIC glm::glm
  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:procsdf_stb>)
set_target_properties(procsdf_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The public headers are C++20 (designated initialisers, defaulted comparisons, std::span): a
# program that includes them gets the standard with the target, whatever its own default.
target_compile_features(procsdf_core PUBLIC cxx_std_20)
if(PROCSDF_SANITIZE)
  target_compile_options(procsdf_core PRIVATE -fsanitize=vptr)  # see PROCSDF_SANITIZE at the top
endif()

file(GLOB_RECURSE PROCSDF_GLSL_TEMPLATES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/glsl_templates/*.glsl)
procsdf_embed_glsl(TARGET procsdf_core DIR ${PROJECT_SOURCE_DIR}/glsl_templates
                   FILES ${PROCSDF_GLSL_TEMPLATES})
