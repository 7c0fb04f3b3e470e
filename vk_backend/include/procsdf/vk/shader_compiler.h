// GLSL -> SPIR-V with glslang, and the reflection check (SPIRV-Cross) that the compiled shader's
// interface is the one the host will bind. Compile errors come back located where the generator's
// #line directives put them (a scene file, a custom node file, or the generated source) and quote
// the generated source around the failing line, so an error in generated code can be read without
// dumping the shader. No Vulkan device is needed for either function.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "procsdf/compiled_scene.h"
#include "procsdf/diagnostics.h"

namespace procsdf::vk {

struct CompileResult {
  std::vector<std::uint32_t> spirv;  // SPIR-V 1.3 words for Vulkan 1.1
  double glslang_ms = 0;             // parse + link + SPIR-V generation; the first call in a
                                     // process also pays glslang's built-in tables
};

// Compiles scene.source as a compute shader. On failure: one Diagnostic per glslang error, at the
// file:line glslang reported (the node from scene.line_origins where known), whose message holds
// glslang's text and the generated source from 3 lines before to 3 lines after the failing line.
// Thread-safe.
Result<CompileResult> compile_glsl(const CompiledScene& scene);

// The compiler and every option compile_glsl passes it (glslang's version, GLSL, Vulkan and SPIR-V
// targets, message rules), as text: part of the SPIR-V disk cache's key, so SPIR-V made by
// another glslang or with other options is never reused.
std::string compiler_identity();

// Checks the SPIR-V against the host's view of the interface: the SceneParams block at
// shader_interface::kBindingParams has exactly scene.layout's fields (names, offsets, types), the
// push constant block matches shader_interface::PushConstants, every other resource sits at its
// shader_interface binding in set 0, and the workgroup is kWorkgroupSize x kWorkgroupSize x 1.
// Bindings a kernel does not use may be absent, except the parameter block.
Status check_reflection(const std::vector<std::uint32_t>& spirv, const CompiledScene& scene);

// Whether the module declares a specialization constant of this constant_id (false for words
// that do not reflect).
bool has_specialization_constant(const std::vector<std::uint32_t>& spirv, std::uint32_t constant_id);

}  // namespace procsdf::vk
