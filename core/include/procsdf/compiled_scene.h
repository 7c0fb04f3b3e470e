// CompiledScene: what the generator makes of a Scene and what the backend needs to run it.
// The structure of the scene decides `source`; the values only fill `params`. Two scenes of the
// same structure give byte-identical source, so a parameter edit never reaches the compiler.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "procsdf/param_layout.h"

namespace procsdf {

enum class KernelKind {
  Render,  // path-traces tiles into the accumulation image
  Probe,   // evaluates the scene's distance field at points of the probe buffer (tests, bounds)
  MaterialTest,  // samples or evaluates object 0's material in a fixed frame (sampling tests)
  // The bench's floor: the scene's field traced by a plain path tracer of diffuse bounces
  // (kernels/minimal_kernel.glsl), accumulated as a render kernel does; the renderer runs it.
  Minimal,
};

// Where a line of generated source came from, so compile errors can name a node or a file.
struct LineOrigin {
  std::string file;  // scene file, custom file, template name, or "generated"
  int line = 0;
  std::string node;  // node whose code this line is, or empty
};

struct CompiledScene {
  KernelKind kind = KernelKind::Render;
  bool generic = false;                  // the generic program (GeneratorOptions::generic)
  std::string source;                    // one complete GLSL compute shader
  std::string source_name = "generated"; // the name #line directives use for generated lines
  std::vector<LineOrigin> line_origins;  // index i describes line i+1 of source
  ParamLayout layout;                    // the SceneParams block at kBindingParams
  ParamBlock params;                     // initial values packed by layout
  // The key of compile caches and of "same structure": FNV-1a of source without its `#line`
  // markers (structure_hash), so a parameter edit that only moves the scene file's lines (a key on
  // a line of its own, a reformat) is not a new structure.
  std::uint64_t source_hash = 0;
};

std::uint64_t fnv1a_64(const std::string& text);
// fnv1a_64 of `source` with every `#line` directive left out: the markers only map glslang's
// messages back to the scene's lines, and leave the compiled code as it is.
std::uint64_t structure_hash(const std::string& source);

}  // namespace procsdf
