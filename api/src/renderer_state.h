// What the API's Renderer holds, and the one classification of a scene edit that both
// Renderer::set_scene and LiveSession use: whether showing a new program is a parameter-buffer
// write or a program switch. Private to the API library.
#pragma once

#include <memory>

#include "procsdf/compiled_scene.h"
#include "procsdf/generator.h"
#include "procsdf/procsdf.h"
#include "procsdf/scene.h"
#include "procsdf/vk/context.h"
#include "procsdf/vk/renderer.h"

namespace procsdf {

struct Renderer::State {
  std::unique_ptr<vk::VulkanContext> context;
  std::unique_ptr<vk::Renderer> renderer;  // declared after context: destroyed before it
  Scene scene;
  CompiledScene compiled;  // the current program: its layout packs parameter edits
  GeneratorOptions generator;
};

// What it takes to show `next` where `current` is the program shown.
enum class EditKind {
  Unchanged,  // the same program, layout and values
  Values,     // the same program and layout with other values: a parameter-buffer write
  Structure,  // another program, or the generic program with a block of another length:
              // vk::Renderer::set_program (which compiles only a source it has not built)
};

inline EditKind classify_edit(const CompiledScene& current, const CompiledScene& next) {
  const bool same_program = next.source_hash == current.source_hash && next.source == current.source &&
                            next.layout.size_bytes() == current.layout.size_bytes();
  if (!same_program) return EditKind::Structure;
  return next.params == current.params ? EditKind::Unchanged : EditKind::Values;
}

}  // namespace procsdf
