# ctest helper (cmake -P): docs/NODES.md is exactly what `procsdf nodes` prints, header and all, so
# the command at its top regenerates it and any edit by hand or change of the table fails here.
execute_process(COMMAND ${PROCSDF} nodes OUTPUT_VARIABLE generated RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "procsdf nodes failed")
endif()
file(READ ${DOC} doc)
if(NOT doc STREQUAL generated)
  message(FATAL_ERROR "docs/NODES.md is out of date: regenerate it with `procsdf nodes > docs/NODES.md`")
endif()
