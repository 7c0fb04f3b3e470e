# The test suite: doctest cases, each discovered as its own ctest test so ctest's summary counts
# them. Three tiers (STYLE.md): unit tests of core, the every-node sweep (generate, compile with
# glslang, compare GPU and CPU), and image tests on lavapipe against independent truth.
include(doctest)

file(GLOB PROCSDF_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(procsdf_tests ${PROCSDF_TEST_SOURCES})
target_link_libraries(procsdf_tests PRIVATE procsdf_vk procsdf_core doctest::doctest glm::glm)
target_compile_definitions(procsdf_tests PRIVATE
  PROCSDF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PROCSDF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

doctest_discover_tests(procsdf_tests
  PROPERTIES ENVIRONMENT "PROCSDF_TEST_VALIDATION=1;MESA_SHADER_CACHE_DISABLE=true")

# Every template in glsl_templates/ compiles and links on its own with glslangValidator, given
# stand-ins for the functions the generator writes (glsl/generated_stubs.glsl).
if(GLSLANG_VALIDATOR)
  file(GLOB_RECURSE templates RELATIVE ${PROJECT_SOURCE_DIR}/glsl_templates
       CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/glsl_templates/*.glsl)
  foreach(t ${templates})
    add_test(NAME "glslangValidator ${t}"
             COMMAND ${CMAKE_COMMAND} -DVALIDATOR=${GLSLANG_VALIDATOR}
                     -DTEMPLATES=${PROJECT_SOURCE_DIR}/glsl_templates -DSTUBS_DIR=${CMAKE_CURRENT_SOURCE_DIR}
                     -DTEMPLATE=${t} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/glsl_check
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/glsl/validate_template.cmake)
  endforeach()
endif()

# The command line end to end: render the default scene to a PNG.
add_test(NAME "procsdf render default scene"
         COMMAND procsdf render ${PROJECT_SOURCE_DIR}/samples/scenes/default.json
                 -o ${CMAKE_CURRENT_BINARY_DIR}/default.png --width 64 --height 48 --samples 4)
set_tests_properties("procsdf render default scene" PROPERTIES ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
add_test(NAME "procsdf render rejects a bad scene with its location"
         COMMAND procsdf render ${CMAKE_CURRENT_SOURCE_DIR}/data/bad/unknown_node_type.json -o ${CMAKE_CURRENT_BINARY_DIR}/bad.png)
set_tests_properties("procsdf render rejects a bad scene with its location" PROPERTIES
  WILL_FAIL FALSE PASS_REGULAR_EXPRESSION "unknown_node_type.json:[0-9]+: node 'ring': unknown node type 'tours'")

# docs/NODES.md is generated from the node table; it must match what `procsdf nodes` prints now.
add_test(NAME "docs/NODES.md is up to date with the node table"
         COMMAND ${CMAKE_COMMAND} -DPROCSDF=$<TARGET_FILE:procsdf> -DDOC=${PROJECT_SOURCE_DIR}/docs/NODES.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_nodes_doc.cmake)
