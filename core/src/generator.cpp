// See generator.h. Two back-ends over one base (generator_base.h: the parameter block, the
// frame's fields, the object plan, the shader's head): the scene's own kernel
// (generator_scene_kernel.cpp, which flattens the graph with generator_flattening.h) and the
// generic program (generic_program.h).
#include "procsdf/generator.h"

#include "generator_scene_kernel.h"
#include "generic_program.h"

namespace procsdf {

Result<CompiledScene> compile_scene(const Scene& scene, const GeneratorOptions& options) {
  Diagnostics problems = validate_scene(scene);
  if (!problems.empty()) return problems;
  return options.generic ? write_generic_program(scene, options) : write_scene_kernel(scene, options);
}

Result<ParamBlock> pack_parameters(const Scene& scene, const CompiledScene& compiled) {
  // Generating is cheap (microseconds for hundreds of nodes); the point is that equal structure
  // gives equal source, which the hash check confirms, so only the values move.
  Result<CompiledScene> fresh = compile_scene(scene, GeneratorOptions{compiled.kind, compiled.generic});
  if (!fresh) return fresh.errors();
  if (fresh->source_hash != compiled.source_hash)
    return make_error("the scene's structure changed; it needs a new program, not a parameter update",
                      scene.source_file);
  return std::move(fresh->params);
}

}  // namespace procsdf
