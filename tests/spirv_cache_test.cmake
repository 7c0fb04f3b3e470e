# The SPIR-V disk cache from the command line: a first render compiles with glslang and writes
# the cache, a second process loads it from disk, --no-cache neither reads nor writes it, and a
# folder that cannot be written costs one warning and still renders.
# cmake -DPROCSDF=<exe> -DSCENE=<scene.json> -DWORK=<dir> -P spirv_cache_test.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(common ${SCENE} --width 24 --height 16 --samples 1 --quiet --timings)

# Runs procsdf render with PROCSDF_CACHE_DIR=cache_dir and returns its stderr in `out`.
function(render_with cache_dir out)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PROCSDF_CACHE_DIR=${cache_dir} ${PROCSDF} render ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE stderr)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "procsdf render ${ARGN} failed (${rc}):\n${stdout}${stderr}")
  endif()
  set(${out} "${stderr}" PARENT_SCOPE)
endfunction()

function(expect text pattern what)
  if(NOT text MATCHES "${pattern}")
    message(FATAL_ERROR "${what}: no '${pattern}' in:\n${text}")
  endif()
endfunction()

set(cache ${WORK}/cache)
render_with(${cache} first ${common} -o ${WORK}/first.png)
expect("${first}" "SPIR-V from glslang" "the first render")
file(GLOB files ${cache}/spirv/*)
list(LENGTH files count)
if(NOT count EQUAL 1)
  message(FATAL_ERROR "the first render left ${count} files in ${cache}/spirv (one expected): ${files}")
endif()

render_with(${cache} second ${common} -o ${WORK}/second.png)
expect("${second}" "glslang 0.0 ms \\(SPIR-V from disk cache\\)" "the second render")
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/first.png ${WORK}/second.png RESULT_VARIABLE differ)
if(differ)
  message(FATAL_ERROR "the render from the disk cache differs from the first")
endif()

file(REMOVE_RECURSE ${cache})
render_with(${cache} off ${common} --no-cache -o ${WORK}/off.png)
expect("${off}" "SPIR-V from glslang" "--no-cache")
if(EXISTS ${cache})
  message(FATAL_ERROR "--no-cache created ${cache}")
endif()

file(WRITE ${WORK}/a_file "in the way")
render_with(${WORK}/a_file/cache blocked ${common} -o ${WORK}/blocked.png)
string(REGEX MATCHALL "warning: SPIR-V disk cache" warnings "${blocked}")
list(LENGTH warnings count)
if(NOT count EQUAL 1)
  message(FATAL_ERROR "an unwritable cache folder gave ${count} warnings (one expected):\n${blocked}")
endif()
if(NOT EXISTS ${WORK}/blocked.png)
  message(FATAL_ERROR "with an unwritable cache folder, nothing was rendered")
endif()
