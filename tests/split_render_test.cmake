# `procsdf render --tile I/N` four times, `procsdf merge`, and the merged PNG must equal the full
# render's PNG byte for byte; then `--crop` and `--frames` with `--animate`.
# cmake -DPROCSDF=<exe> -DSCENE=<scene.json> -DWORK=<dir> -P split_render_test.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(common ${SCENE} --width 40 --height 30 --samples 4 --quiet)

include(${CMAKE_CURRENT_LIST_DIR}/run_checked.cmake)

run(${PROCSDF} render ${common} -o ${WORK}/full.png)
set(parts)
foreach(i 0 1 2 3)
  # Another dispatch tile size per part: the pixels must not depend on it.
  math(EXPR size "8 + 8 * ${i}")
  run(${PROCSDF} render ${common} --tile ${i}/4 --tile-size ${size} -o ${WORK}/part${i}.png)
  if(NOT EXISTS ${WORK}/part${i}.png.json)
    message(FATAL_ERROR "render --tile wrote no placement sidecar part${i}.png.json")
  endif()
  list(APPEND parts ${WORK}/part${i}.png)
endforeach()
# A part missing (its task failed): the merge names the tile to render again, and writes nothing.
list(REMOVE_ITEM parts ${WORK}/part2.png)
execute_process(COMMAND ${PROCSDF} merge -o ${WORK}/merged.png ${parts} RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "1 of the 4 tiles are missing: 2/4" OR EXISTS ${WORK}/merged.png)
  message(FATAL_ERROR "merge without tile 2 should name it (${rc}): ${err}")
endif()
list(INSERT parts 2 ${WORK}/part2.png)
run(${PROCSDF} merge -o ${WORK}/merged.png ${parts})
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/full.png ${WORK}/merged.png RESULT_VARIABLE differ)
if(differ)
  message(FATAL_ERROR "the merged tiles differ from the full render (${WORK}/merged.png vs full.png)")
endif()

# Linear parts: HDR and PFM tiles merge into the full render's file of their format byte for byte.
foreach(format hdr pfm)
  run(${PROCSDF} render ${common} -o ${WORK}/full.${format})
  set(linear_parts)
  foreach(i 0 1 2)
    run(${PROCSDF} render ${common} --tile ${i}/3 -o ${WORK}/part${i}.${format})
    list(APPEND linear_parts ${WORK}/part${i}.${format})
  endforeach()
  run(${PROCSDF} merge -o ${WORK}/merged.${format} ${linear_parts})
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/full.${format} ${WORK}/merged.${format}
                  RESULT_VARIABLE differ)
  if(differ)
    message(FATAL_ERROR "the merged ${format} tiles differ from the full ${format} render")
  endif()
endforeach()

# Parts of another render do not merge: another seed, or another frame of a sequence.
run(${PROCSDF} render ${common} --seed 9 --tile 1/4 -o ${WORK}/other_seed.png)
execute_process(COMMAND ${PROCSDF} merge -o ${WORK}/mixed.png ${WORK}/part0.png ${WORK}/other_seed.png
                        ${WORK}/part2.png ${WORK}/part3.png
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "does not belong with the first .*seed 9, the first part's 1")
  message(FATAL_ERROR "merge took a part of another seed (${rc}): ${err}")
endif()
run(${PROCSDF} render ${common} --frames 1:2 --frame 1 --animate ball.radius=0.3:0.6 --tile 0/2 -o "${WORK}/seq-#.png")
run(${PROCSDF} render ${common} --frames 1:2 --frame 2 --animate ball.radius=0.3:0.6 --tile 1/2 -o "${WORK}/seq-#.png")
execute_process(COMMAND ${PROCSDF} merge -o ${WORK}/frames.png ${WORK}/seq-1.png ${WORK}/seq-2.png
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "frame 2, the first part's 1")
  message(FATAL_ERROR "merge took parts of two frames (${rc}): ${err}")
endif()

# Two crops that split the image into left and right halves merge to the same image.
run(${PROCSDF} render ${common} --crop 0,0,17,30 -o ${WORK}/left.png)
run(${PROCSDF} render ${common} --crop 17,0,40,30 -o ${WORK}/right.png)
run(${PROCSDF} merge -o ${WORK}/halves.png ${WORK}/left.png ${WORK}/right.png)
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/full.png ${WORK}/halves.png RESULT_VARIABLE differ)
if(differ)
  message(FATAL_ERROR "the merged crops differ from the full render")
endif()

# A sequence: frames 3..5, the ball's radius moving; each frame its own file, and they differ.
run(${PROCSDF} render ${common} --frames 3:5 --animate ball.radius=0.3:0.6 -o "${WORK}/frame-###.png")
foreach(f 003 004 005)
  if(NOT EXISTS ${WORK}/frame-${f}.png)
    message(FATAL_ERROR "render --frames 3:5 did not write frame-${f}.png")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/frame-003.png ${WORK}/frame-005.png RESULT_VARIABLE differ)
if(NOT differ)
  message(FATAL_ERROR "frames 3 and 5 are equal although --animate moves the radius")
endif()

# --frame F alone renders the same file as frame F of the whole sequence.
file(MAKE_DIRECTORY ${WORK}/one)
run(${PROCSDF} render ${common} --frames 3:5 --frame 4 --animate ball.radius=0.3:0.6 -o "${WORK}/one/frame-###.png")
if(EXISTS ${WORK}/one/frame-003.png OR EXISTS ${WORK}/one/frame-005.png)
  message(FATAL_ERROR "render --frame 4 wrote other frames")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/frame-004.png ${WORK}/one/frame-004.png RESULT_VARIABLE differ)
if(differ)
  message(FATAL_ERROR "--frame 4 differs from frame 4 of the sequence")
endif()

message(STATUS "tiles and crops merge to the full render; frames written")
