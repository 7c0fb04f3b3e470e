// The shader generator: a validated Scene -> one GLSL compute shader and its parameter layout.
// The graph is flattened in topological order from the objects down, each (node, point) pair is
// evaluated once, chains of built-in transforms are composed on the CPU into one matrix, and only
// the templates of the node types and materials the scene uses are emitted. The structure alone
// decides the source; every value goes to the parameter block.
#pragma once

#include "procsdf/compiled_scene.h"
#include "procsdf/scene.h"

namespace procsdf {

struct GeneratorOptions {
  KernelKind kind = KernelKind::Render;
  // The generic program: one kernel text for every scene whose node and material types are all
  // built in (render and probe kernels). The graph, the objects' materials, the lights and the
  // bounds become data in the parameter block, which the kernel interprets (glsl_templates/
  // generic_scene.glsl), so a structural edit is a parameter update: no glslang, no pipeline, no
  // driver compile once the program is warm. It renders the same image as the scene's own kernel
  // (within float rounding) and more slowly, as a stand-in while that kernel compiles.
  // A scene it cannot take (custom types, a graph deeper than its stacks) gets an error saying so.
  bool generic = false;
};

Result<CompiledScene> compile_scene(const Scene& scene, const GeneratorOptions& options = {});

// Packs the scene's current values by an existing layout (which must come from a scene of the
// same structure): the parameter-edit path, with no GLSL text involved.
Result<ParamBlock> pack_parameters(const Scene& scene, const CompiledScene& compiled);

}  // namespace procsdf
