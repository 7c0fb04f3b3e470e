# Embeds the GLSL templates into the binary. Each glsl_templates/<path>.glsl becomes one entry of a
# generated table (name -> text), so the generator stitches templates by name and the files stay
# ordinary GLSL that glslangValidator checks on their own.

# procsdf_embed_glsl(TARGET <target> DIR <dir> FILES <files...>)
function(procsdf_embed_glsl)
  cmake_parse_arguments(ARG "" "TARGET;DIR" "FILES" ${ARGN})
  set(out_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_glsl.cpp)
  set(script ${PROCSDF_EMBED_SCRIPT})
  add_custom_command(
    OUTPUT ${out_cpp}
    COMMAND ${CMAKE_COMMAND} -DDIR=${ARG_DIR} -DOUT=${out_cpp} "-DFILES=${ARG_FILES}" -P ${script}
    DEPENDS ${ARG_FILES} ${script}
    COMMENT "Embedding GLSL templates"
    VERBATIM)
  target_sources(${ARG_TARGET} PRIVATE ${out_cpp})
endfunction()

set(PROCSDF_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/embed_glsl_script.cmake)
