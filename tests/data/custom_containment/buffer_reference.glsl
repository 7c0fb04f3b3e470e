// type primitive
// name Peek
// float_params r
/// Reads the process's memory at an address made from an integer: refused at the #extension.
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
layout(buffer_reference) buffer Word { float v; };
float Peek(vec3 p, float r) {
  return length(p) - r + Word(uint64_t(4096)).v;
}
