# ctest helper (cmake -P): compiles one template with glslangValidator. The wrapper supplies the
# #version line, the include extension, the subgroup extensions every kernel is generated with
# (votes: generic_scene.glsl uses subgroupAny; arithmetic: the kernels sum their counters over a
# subgroup), stand-ins for the #defines the
# generator writes before the templates, and for the generated functions so the template links;
# a template with its own main() is a kernel and gets no extra main. It compiles for Vulkan 1.1
# (SPIR-V 1.3), as the renderer's glslang does.
file(READ ${TEMPLATES}/${TEMPLATE} text)
string(MAKE_C_IDENTIFIER ${TEMPLATE} id)
set(wrapper ${WORK}/${id}.comp)
set(body "#version 460\n#extension GL_GOOGLE_include_directive : require\n#extension GL_KHR_shader_subgroup_vote : require\n#extension GL_KHR_shader_subgroup_arithmetic : require\n#include \"glsl/generated_defines.glsl\"\n#include \"${TEMPLATE}\"\n#include \"common.glsl\"\n#include \"glsl/generated_stubs.glsl\"\n")
if(NOT text MATCHES "void main\\(")
  string(APPEND body "void main() {}\n")
endif()
file(WRITE ${wrapper} "${body}")
execute_process(COMMAND ${VALIDATOR} --target-env vulkan1.1 -S comp -I${TEMPLATES} -I${STUBS_DIR} ${wrapper} -o ${WORK}/${id}.spv
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "glslangValidator rejected ${TEMPLATE}:\n${out}${err}")
endif()
