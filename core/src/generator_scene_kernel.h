// The per-scene kernel writer (see generator_scene_kernel.cpp).
#pragma once

#include "procsdf/generator.h"

namespace procsdf {

// The scene's own kernel of `options.kind`; options.generic is not asked.
Result<CompiledScene> write_scene_kernel(const Scene& scene, const GeneratorOptions& options);

}  // namespace procsdf
