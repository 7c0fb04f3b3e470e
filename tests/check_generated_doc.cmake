# ctest helper (cmake -P): a generated document (docs/NODES.md, docs/scene.schema.json) is exactly
# what `procsdf COMMAND` prints, header and all, so the command regenerates it and any edit by hand
# or change of the tables fails here.
execute_process(COMMAND ${PROCSDF} ${COMMAND} OUTPUT_VARIABLE generated RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "procsdf ${COMMAND} failed")
endif()
file(READ ${DOC} doc)
if(NOT doc STREQUAL generated)
  get_filename_component(name ${DOC} NAME)
  message(FATAL_ERROR "docs/${name} is out of date: regenerate it with `procsdf ${COMMAND} > docs/${name}`")
endif()
