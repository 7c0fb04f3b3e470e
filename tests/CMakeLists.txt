# The test suite: doctest cases, each discovered as its own ctest test so ctest's summary counts
# them. Three tiers (STYLE.md): unit tests of core, the every-node sweep (generate, compile with
# glslang, compare GPU and CPU), and image tests on lavapipe against independent truth.
include(doctest)

file(GLOB PROCSDF_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# doctest_discover_tests passes each name to doctest's -tc filter, where ',' separates patterns
# and ';' splits CMake lists: a name holding either is cut, matches no case, and "passes" without
# running. Refuse such names at configure time.
foreach(source ${PROCSDF_TEST_SOURCES})
  file(STRINGS ${source} bad_names REGEX "TEST_CASE\\(\"[^\"]*[,;]")
  if(bad_names)
    message(FATAL_ERROR "${source}: a test case name contains ',' or ';' (ctest would not run it): ${bad_names}")
  endif()
endforeach()
add_executable(procsdf_tests ${PROCSDF_TEST_SOURCES})
target_link_libraries(procsdf_tests PRIVATE procsdf_viewer_support procsdf_api procsdf_vk procsdf_core doctest::doctest glm::glm
  nlohmann_json::nlohmann_json)
target_compile_definitions(procsdf_tests PRIVATE
  PROCSDF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PROCSDF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PROCSDF_TEST_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}/spirv_cache")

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
                 -o ${CMAKE_CURRENT_BINARY_DIR}/default.png --width 64 --height 48 --samples 4 --validation)
set_tests_properties("procsdf render default scene" PROPERTIES ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
add_test(NAME "procsdf render rejects a bad scene with its location"
         COMMAND procsdf render ${CMAKE_CURRENT_SOURCE_DIR}/data/bad/unknown_node_type.json -o ${CMAKE_CURRENT_BINARY_DIR}/bad.png)
set_tests_properties("procsdf render rejects a bad scene with its location" PROPERTIES
  WILL_FAIL FALSE PASS_REGULAR_EXPRESSION "unknown_node_type.json:[0-9]+: node 'ring': unknown node type 'tours'")

# docs/NODES.md and docs/scene.schema.json are generated from the node table and the scene fields;
# each must match what its command prints now.
add_test(NAME "docs/NODES.md is up to date with the node table"
         COMMAND ${CMAKE_COMMAND} -DPROCSDF=$<TARGET_FILE:procsdf> -DCOMMAND=nodes
                 -DDOC=${PROJECT_SOURCE_DIR}/docs/NODES.md -P ${CMAKE_CURRENT_SOURCE_DIR}/check_generated_doc.cmake)
add_test(NAME "docs/scene.schema.json is up to date with the node table and the scene fields"
         COMMAND ${CMAKE_COMMAND} -DPROCSDF=$<TARGET_FILE:procsdf> -DCOMMAND=schema
                 -DDOC=${PROJECT_SOURCE_DIR}/docs/scene.schema.json -P ${CMAKE_CURRENT_SOURCE_DIR}/check_generated_doc.cmake)
# Every sample scene passes the schema and scenes with planted mistakes fail it, judged by an
# independent validator (Python's jsonschema: python3-jsonschema, which scripts/setup.sh installs).
# Without the validator the test fails rather than passing unchecked.
add_test(NAME "docs/scene.schema.json accepts every sample scene and rejects planted mistakes"
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_scene_schema.py
                 ${PROJECT_SOURCE_DIR}/docs/scene.schema.json ${PROJECT_SOURCE_DIR}/samples)

# The Kubernetes examples of docs/DISTRIBUTED.md: parsed as YAML (python3-yaml, which
# scripts/setup.sh installs) and checked as Indexed Jobs, then each pod's command run as written,
# made small, and the doc's merge command: the merged tiles equal the full render. Mesa's shader
# cache is kept (in the build folder), as the 20 processes compile one kernel.
add_test(NAME "docs/DISTRIBUTED.md: the Kubernetes Jobs parse and their commands render and merge as written"
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_k8s_manifests.py $<TARGET_FILE:procsdf>
                 ${PROJECT_SOURCE_DIR}/docs/DISTRIBUTED.md ${PROJECT_SOURCE_DIR}/samples/scenes/default.json
                 ${CMAKE_CURRENT_BINARY_DIR}/k8s_manifests)
set_tests_properties("docs/DISTRIBUTED.md: the Kubernetes Jobs parse and their commands render and merge as written"
  PROPERTIES ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=false;MESA_SHADER_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/k8s_mesa_cache"
  TIMEOUT 300)

# Without any Vulkan driver the command says so instead of crashing.
add_test(NAME "procsdf render without a Vulkan driver gives a clear error"
         COMMAND procsdf render ${PROJECT_SOURCE_DIR}/samples/scenes/default.json -o ${CMAKE_CURRENT_BINARY_DIR}/none.png)
set_tests_properties("procsdf render without a Vulkan driver gives a clear error" PROPERTIES
  ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent/icd.json;VK_DRIVER_FILES=/nonexistent/icd.json"
  PASS_REGULAR_EXPRESSION "no Vulkan driver found")
add_test(NAME "procsdf render --dump-shader writes the generated GLSL"
         COMMAND procsdf render ${PROJECT_SOURCE_DIR}/samples/scenes/every_node.json
                 --dump-shader ${CMAKE_CURRENT_BINARY_DIR}/every_node.comp)
add_test(NAME "the dumped shader compiles with glslangValidator"
         COMMAND ${GLSLANG_VALIDATOR} --target-env vulkan1.1 -S comp ${CMAKE_CURRENT_BINARY_DIR}/every_node.comp
                 -o ${CMAKE_CURRENT_BINARY_DIR}/every_node.spv)
set_tests_properties("the dumped shader compiles with glslangValidator" PROPERTIES
  DEPENDS "procsdf render --dump-shader writes the generated GLSL")

# The viewer (issue 5). Without a display it must refuse before touching GLFW, with a message that
# says what to do; `procsdf render` needs no display (the render tests above run with it unset).
add_test(NAME "procsdf view without a display exits non-zero"
         COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY
                 $<TARGET_FILE:procsdf> view ${PROJECT_SOURCE_DIR}/samples/scenes/default.json)
set_tests_properties("procsdf view without a display exits non-zero" PROPERTIES
  WILL_FAIL TRUE)
add_test(NAME "procsdf view without a display names the problem"
         COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY
                 $<TARGET_FILE:procsdf> view ${PROJECT_SOURCE_DIR}/samples/scenes/default.json)
set_tests_properties("procsdf view without a display names the problem" PROPERTIES
  PASS_REGULAR_EXPRESSION "no display: DISPLAY is not set.*procsdf render")
add_test(NAME "procsdf render works without a display"
         COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY
                 $<TARGET_FILE:procsdf> render ${PROJECT_SOURCE_DIR}/samples/scenes/default.json
                 -o ${CMAKE_CURRENT_BINARY_DIR}/no_display.png --width 32 --height 24 --samples 2 --quiet)
# The window under Xvfb: screenshot against `procsdf render`, then parameter, structural, broken
# and fixed edits of the scene file (see the script). Skipped (77) only when Xvfb or ImageMagick
# is missing; scripts/setup.sh installs both, so in CI it runs.
add_test(NAME "procsdf view under Xvfb: screenshot matches render; hot reload"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_xvfb_test.sh $<TARGET_FILE:procsdf>
                 ${PROJECT_SOURCE_DIR}/samples/scenes/default.json ${CMAKE_CURRENT_BINARY_DIR}/viewer_xvfb)
set_tests_properties("procsdf view under Xvfb: screenshot matches render; hot reload" PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 120 ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")

# The embedding API, installation and split renders (issue 8).
# Without a Vulkan driver, Renderer::create fails with a diagnostic (the doctest case is skipped
# in ordinary runs and run here, with the loader pointed at no driver).
add_test(NAME "api: without a Vulkan driver create fails with a clear diagnostic (no driver)"
         COMMAND procsdf_tests --no-skip "--test-case=api: without a Vulkan driver*")
set_tests_properties("api: without a Vulkan driver create fails with a clear diagnostic (no driver)" PROPERTIES
  ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent/icd.json;VK_DRIVER_FILES=/nonexistent/icd.json"
  FAIL_REGULAR_EXPRESSION "test cases: +0 [|]")
# Four tiles rendered by the command and merged equal its full render byte for byte; crops; frames.
add_test(NAME "procsdf render --tile I/N parts merge into the full render bit for bit"
         COMMAND ${CMAKE_COMMAND} -DPROCSDF=$<TARGET_FILE:procsdf>
                 -DSCENE=${PROJECT_SOURCE_DIR}/samples/scenes/default.json
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/split_render
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/split_render_test.cmake)
set_tests_properties("procsdf render --tile I/N parts merge into the full render bit for bit" PROPERTIES
  TIMEOUT 120 ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
# The out-of-tree sample: install to a temporary prefix, build samples/embedding against it, run it.
add_test(NAME "installed package: samples/embedding builds with find_package(procsdf) and renders"
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSAMPLES=${PROJECT_SOURCE_DIR}/samples/embedding
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_test
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties("installed package: samples/embedding builds with find_package(procsdf) and renders" PROPERTIES
  TIMEOUT 180 ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")

# procsdf bench --quick runs the suite of samples/bench; the check is the CSV's shape, not times.
add_test(NAME "procsdf bench --quick writes a CSV of the expected shape and a plot"
         COMMAND ${CMAKE_COMMAND} -DPROCSDF=$<TARGET_FILE:procsdf> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/bench
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bench_csv.cmake)
set_tests_properties("procsdf bench --quick writes a CSV of the expected shape and a plot" PROPERTIES
  ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true" TIMEOUT 600)

# Custom nodes and ProcSDF projects (issue 4) from the command line: `check` exits 1 on a planted
# fault and 0 on an exact sphere; `convert` writes a scene that `render` takes; a project missing
# its custom code names the file.
set(CUSTOM_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/data/custom_check)
add_test(NAME "procsdf check passes an exact sphere"
         COMMAND procsdf check ${CUSTOM_CHECK}/exact_sphere.glsl --points 16)
add_test(NAME "procsdf check reports a Lipschitz 3 declared as 1"
         COMMAND procsdf check ${CUSTOM_CHECK}/lipschitz3_declared1.glsl --points 16)
set_tests_properties("procsdf check reports a Lipschitz 3 declared as 1" PROPERTIES
  PASS_REGULAR_EXPRESSION "FAULT: the field oversteps.*declare `// lipschitz 3")
add_test(NAME "procsdf check exits non-zero on a NaN"
         COMMAND procsdf check ${CUSTOM_CHECK}/nan_near_point.glsl --points 24)
set_tests_properties("procsdf check exits non-zero on a NaN" PROPERTIES WILL_FAIL TRUE)
add_test(NAME "procsdf convert writes a scene and its custom code"
         COMMAND procsdf convert ${CMAKE_CURRENT_SOURCE_DIR}/data/procsdf-v1/test_checkbox_octahedron.procsdf
                 -o ${CMAKE_CURRENT_BINARY_DIR}/converted_checkbox.json)
add_test(NAME "procsdf render takes the converted scene"
         COMMAND procsdf render ${CMAKE_CURRENT_BINARY_DIR}/converted_checkbox.json
                 -o ${CMAKE_CURRENT_BINARY_DIR}/converted_checkbox.png --width 32 --height 24 --samples 2 --quiet)
set_tests_properties("procsdf render takes the converted scene" PROPERTIES
  DEPENDS "procsdf convert writes a scene and its custom code")
add_test(NAME "procsdf render of a project missing its custom code names the file"
         COMMAND procsdf render ${CMAKE_CURRENT_SOURCE_DIR}/data/procsdf-v1/MandelbulbMetallic.procsdf -o ${CMAKE_CURRENT_BINARY_DIR}/bulb.png)
set_tests_properties("procsdf render of a project missing its custom code names the file" PROPERTIES
  PASS_REGULAR_EXPRESSION "MandelbulbMetallic.procsdf:33: node '21 \\(Mandelbulb\\)': uses custom code 'mandelbulb.glsl', which this file does not embed")
# Untrusted scenes (docs/ROBUSTNESS.md): --no-custom-code refuses custom code in every command that
# loads a scene, naming the file, the line and the entry; the same scene renders without the flag
# ("procsdf render takes the converted scene" above renders custom code).
add_test(NAME "procsdf render --no-custom-code refuses a scene with custom nodes"
         COMMAND procsdf render ${PROJECT_SOURCE_DIR}/samples/custom/custom_showcase.json -o ${CMAKE_CURRENT_BINARY_DIR}/refused.png
                 --no-custom-code)
set_tests_properties("procsdf render --no-custom-code refuses a scene with custom nodes" PROPERTIES
  PASS_REGULAR_EXPRESSION "custom_showcase.json:[0-9]+: custom file 'mandelbulb.glsl' is refused: custom nodes and materials are GLSL")
add_test(NAME "procsdf convert --no-custom-code refuses a project that embeds custom code"
         COMMAND procsdf convert ${CMAKE_CURRENT_SOURCE_DIR}/data/procsdf-v1/test_checkbox_octahedron.procsdf
                 -o ${CMAKE_CURRENT_BINARY_DIR}/refused_checkbox.json --no-custom-code)
set_tests_properties("procsdf convert --no-custom-code refuses a project that embeds custom code" PROPERTIES
  PASS_REGULAR_EXPRESSION "test_checkbox_octahedron.procsdf:[0-9]+: embedded custom code '[a-z_]+.glsl' is refused")
# Custom code stays in its box (docs/ROBUSTNESS.md, "What a shader can do"): a render the loop limit
# cut short fails unless accepted, check calls such a field a fault, and a custom file that enables
# GL_EXT_buffer_reference is refused at its line by render and check alike.
set(CONTAINMENT ${CMAKE_CURRENT_SOURCE_DIR}/data/custom_containment)
add_test(NAME "procsdf render fails when the loop limit cut work short"
         COMMAND procsdf render ${CONTAINMENT}/looping.json -o ${CMAKE_CURRENT_BINARY_DIR}/looping.png --quiet)
set_tests_properties("procsdf render fails when the loop limit cut work short" PROPERTIES WILL_FAIL TRUE)
add_test(NAME "procsdf render says why when the loop limit cut work short"
         COMMAND procsdf render ${CONTAINMENT}/looping.json -o ${CMAKE_CURRENT_BINARY_DIR}/looping.png --quiet)
set_tests_properties("procsdf render says why when the loop limit cut work short" PROPERTIES
  PASS_REGULAR_EXPRESSION "error: the device's loop limit cut [0-9]+ invocations' work short")
add_test(NAME "procsdf render --accept-loop-limit accepts it"
         COMMAND procsdf render ${CONTAINMENT}/looping.json -o ${CMAKE_CURRENT_BINARY_DIR}/looping.png --quiet
                 --accept-loop-limit)
add_test(NAME "procsdf check reports a field the loop limit cut short as a fault"
         COMMAND procsdf check ${CONTAINMENT}/looping.glsl --points 6)
set_tests_properties("procsdf check reports a field the loop limit cut short as a fault" PROPERTIES
  PASS_REGULAR_EXPRESSION "FAULT: the device's loop limit cut [0-9]+ of [0-9]+ probes short")
add_test(NAME "procsdf check exits non-zero on a field the loop limit cut short"
         COMMAND procsdf check ${CONTAINMENT}/looping.glsl --points 6)
set_tests_properties("procsdf check exits non-zero on a field the loop limit cut short" PROPERTIES WILL_FAIL TRUE)
add_test(NAME "procsdf check refuses a custom file that enables buffer references"
         COMMAND procsdf check ${CONTAINMENT}/buffer_reference.glsl --points 4)
set_tests_properties("procsdf check refuses a custom file that enables buffer references" PROPERTIES
  PASS_REGULAR_EXPRESSION "buffer_reference.glsl:5: node 'Peek': #extension GL_EXT_buffer_reference is not allowed in custom code")
set_tests_properties("procsdf render fails when the loop limit cut work short"
  "procsdf render says why when the loop limit cut work short" "procsdf render --accept-loop-limit accepts it"
  "procsdf check reports a field the loop limit cut short as a fault"
  "procsdf check exits non-zero on a field the loop limit cut short"
  "procsdf check refuses a custom file that enables buffer references"
  PROPERTIES ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
add_test(NAME "procsdf check --no-custom-code refuses to run the file"
         COMMAND procsdf check ${CUSTOM_CHECK}/exact_sphere.glsl --no-custom-code)
set_tests_properties("procsdf check --no-custom-code refuses to run the file" PROPERTIES
  PASS_REGULAR_EXPRESSION "exact_sphere.glsl: custom code is refused [(]--no-custom-code[)]")
add_test(NAME "procsdf render --no-custom-code renders a scene without custom code"
         COMMAND procsdf render ${PROJECT_SOURCE_DIR}/samples/scenes/default.json --no-custom-code
                 -o ${CMAKE_CURRENT_BINARY_DIR}/no_custom.png --width 32 --height 24 --samples 2 --quiet)
set_tests_properties("procsdf check passes an exact sphere" "procsdf check reports a Lipschitz 3 declared as 1"
  "procsdf check exits non-zero on a NaN" "procsdf render takes the converted scene"
  "procsdf render --no-custom-code renders a scene without custom code"
  PROPERTIES ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")

# The SPIR-V disk cache (issue 6).
# Every test of this folder (those added above and after this block alike; the call runs once the
# whole file has been read) keeps its SPIR-V disk cache in the build folder, never in the user's
# home, unless it sets PROCSDF_CACHE_DIR itself.
function(procsdf_tests_keep_spirv_cache_in_build)
  get_property(tests DIRECTORY PROPERTY TESTS)
  # The list splits a name that holds ';' ("...; hot reload"): rejoin pieces until they name a test.
  set(name "")
  foreach(piece IN LISTS tests)
    if(name STREQUAL "")
      set(name "${piece}")
    else()
      set(name "${name};${piece}")
    endif()
    if(NOT TEST "${name}")
      continue()
    endif()
    get_test_property("${name}" ENVIRONMENT env)
    if(NOT "${env}" MATCHES "PROCSDF_CACHE_DIR=")
      set_property(TEST "${name}" APPEND PROPERTY ENVIRONMENT "PROCSDF_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/spirv_cache")
    endif()
    set(name "")
  endforeach()
endfunction()
cmake_language(DEFER CALL procsdf_tests_keep_spirv_cache_in_build)

# Long renders and the SPIR-V disk cache (issues 6 and 7). Ctrl-C during a long render: exit 130,
# a line naming the samples done and the file, and a valid PNG of the requested size.
add_test(NAME "procsdf render stops on Ctrl-C and writes the samples so far"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interrupt_test.sh $<TARGET_FILE:procsdf>
                 ${PROJECT_SOURCE_DIR}/samples/scenes/default.json ${CMAKE_CURRENT_BINARY_DIR}/interrupt)
set_tests_properties("procsdf render stops on Ctrl-C and writes the samples so far" PROPERTIES
  TIMEOUT 240 ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
# A second process loads the SPIR-V from disk; --no-cache and an unwritable folder.
add_test(NAME "procsdf render: a second process takes the SPIR-V from the disk cache"
         COMMAND ${CMAKE_COMMAND} -DPROCSDF=$<TARGET_FILE:procsdf>
                 -DSCENE=${PROJECT_SOURCE_DIR}/samples/scenes/default.json
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/spirv_cache_cli
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/spirv_cache_test.cmake)
set_tests_properties("procsdf render: a second process takes the SPIR-V from the disk cache" PROPERTIES
  TIMEOUT 240 ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")

# A user's files (issue 19): outputs over inputs for every command, checks before the work, a
# full disk; and the signals: a double SIGINT always leaves the image, Ctrl-C during a long
# compile ends the command at once.
add_test(NAME "procsdf never writes over its inputs and reports failed writes"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/file_safety_test.sh $<TARGET_FILE:procsdf>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/file_safety)
set_tests_properties("procsdf never writes over its inputs and reports failed writes" PROPERTIES
  TIMEOUT 300 ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
add_test(NAME "procsdf render keeps its image through a double SIGINT and stops a compile at once"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/signal_test.sh $<TARGET_FILE:procsdf>
                 ${PROJECT_SOURCE_DIR}/samples/scenes/default.json ${CMAKE_CURRENT_BINARY_DIR}/signals)
set_tests_properties("procsdf render keeps its image through a double SIGINT and stops a compile at once" PROPERTIES
  TIMEOUT 400 ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")

# Help, versions and messages (issue 19): every command's --help exits 0 with its usage;
# --version names the Vulkan device's driver; messages give their reasons.
foreach(command render view merge devices nodes schema convert check bench)
  add_test(NAME "procsdf ${command} --help prints its usage" COMMAND procsdf ${command} --help)
  set_tests_properties("procsdf ${command} --help prints its usage" PROPERTIES
    PASS_REGULAR_EXPRESSION "^usage: procsdf ${command}")
endforeach()
add_test(NAME "procsdf --version prints the version and the device's driver" COMMAND procsdf --version)
set_tests_properties("procsdf --version prints the version and the device's driver" PROPERTIES
  PASS_REGULAR_EXPRESSION "^procsdf [0-9]+[.][0-9]+[.][0-9]+\nVulkan device: .*driver ")
add_test(NAME "procsdf render names a flag given twice"
         COMMAND procsdf render ${PROJECT_SOURCE_DIR}/samples/scenes/default.json -o x.png --width 8 --width 9)
set_tests_properties("procsdf render names a flag given twice" PROPERTIES
  PASS_REGULAR_EXPRESSION "--width is given more than once")
add_test(NAME "procsdf render names PROCSDF_DEVICE when it matches no device"
         COMMAND procsdf render ${PROJECT_SOURCE_DIR}/samples/scenes/default.json -o ${CMAKE_CURRENT_BINARY_DIR}/nodevice.png)
set_tests_properties("procsdf render names PROCSDF_DEVICE when it matches no device" PROPERTIES
  ENVIRONMENT "PROCSDF_DEVICE=no-such-device" PASS_REGULAR_EXPRESSION "PROCSDF_DEVICE='no-such-device' [(]the environment[)]: no Vulkan device")
add_test(NAME "procsdf render says why it cannot open the scene"
         COMMAND procsdf render ${CMAKE_CURRENT_BINARY_DIR}/no-such-scene.json -o ${CMAKE_CURRENT_BINARY_DIR}/x.png)
set_tests_properties("procsdf render says why it cannot open the scene" PROPERTIES
  PASS_REGULAR_EXPRESSION "no-such-scene.json: cannot open the scene file: No such file or directory")

# The contract and every document the README, the docs and the headers name are in the repository.
add_test(NAME "every document referred to is in the repository"
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_links.cmake)
