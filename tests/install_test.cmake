# The installed package works for another project: `cmake --install` into a fresh prefix, then
# configure, build and run samples/embedding against it with find_package(procsdf CONFIG), rendering
# a small image. The sample's build uses only the prefix (and the system's packages).
# cmake -DBUILD_DIR=<procsdf build> -DSAMPLES=<samples/embedding> -DWORK=<dir> -P install_test.cmake
file(REMOVE_RECURSE ${WORK})
set(prefix ${WORK}/prefix)

include(${CMAKE_CURRENT_LIST_DIR}/run_checked.cmake)

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f include/procsdf/procsdf.h bin/procsdf lib/cmake/procsdf/procsdfConfig.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "cmake --install did not install ${f}")
  endif()
endforeach()
run(${CMAKE_COMMAND} -S ${SAMPLES} -B ${WORK}/build -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${WORK}/build -j2)
run(${WORK}/build/minimal ${WORK}/minimal.png 32 24)
run(${WORK}/build/animation "${WORK}/frame-##.png" 3 24 18)
run(${WORK}/build/custom_node ${WORK}/custom.png 32 24)
run(${WORK}/build/live_edit ${WORK}/live.png 32 24)
foreach(f minimal.png frame-00.png frame-02.png custom.png live.png)
  if(NOT EXISTS ${WORK}/${f})
    message(FATAL_ERROR "the installed samples did not write ${f}")
  endif()
endforeach()
run(${prefix}/bin/procsdf nodes)
message(STATUS "the samples built against ${prefix} and rendered")
