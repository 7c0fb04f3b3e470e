// The fixed part of every generated shader's interface: descriptor bindings and push constants.
// glsl_templates/interface.glsl declares the same; the backend's reflection check compares the
// compiled SPIR-V with these numbers, so a change here that the template misses fails loudly.
#pragma once

#include <cstdint>

namespace procsdf::shader_interface {

constexpr std::uint32_t kWorkgroupSize = 8;  // local_size_x = local_size_y = 8 (64 invocations)

// set 0
constexpr std::uint32_t kBindingAccumulation = 0;  // rgba32f storage image: rgb = sum, a = count
constexpr std::uint32_t kBindingParams = 1;        // std430 SceneParams block (ParamLayout)
constexpr std::uint32_t kBindingStats = 2;         // uint counters (see Counter)
// Probe kernels: vec4 points in (xyz), distances out (w). Render kernels: one vec4 per pixel of
// the accumulation image (row by row), x the sum of its samples' squared luminance.
constexpr std::uint32_t kBindingProbe = 3;
// The parameter block again, as a uniform texel buffer of rgba32ui (four words a texel): the
// kernels read the block through it (see interface.glsl).
constexpr std::uint32_t kBindingParamTexels = 4;
// Render kernels: the pixel lists of the sky pass (kernels/render_kernel.glsl). Words
// [4s, 4s + 4) are list s's header: the workgroups of its indirect dispatch (x, y, z) and its
// length; from PushConstants::list_entries on, one word per accumulation pixel holds the
// entries, list s's in the positions of its dispatch's own pixels (so the lists of one wave's
// dispatches, whose pixels are disjoint, never overlap).
constexpr std::uint32_t kBindingLists = 5;
// PushConstants::list_slot of a dispatch over its whole rectangle rather than a list.
constexpr std::uint32_t kNoList = 0xffffffffu;

enum Counter : std::uint32_t {
  kCounterNanDropped = 0,       // samples whose value was NaN or infinite, not accumulated
  kCounterStepsExhausted = 1,   // rays that ran out of sphere-tracing steps
  kCounterBouncesExhausted = 2, // paths cut by max_bounces
  kCounterRays = 3,             // rays traced (primary and bounce)
  kCounterSteps = 4,            // sphere-tracing steps taken in all
  kCounterEvaluations = 5,      // evaluations of the whole distance field (steps, normals, checks)
  kCounterAdaptiveSkipped = 6,  // pixel-samples not taken: the pixel had converged
  // Invocations whose loops the device may have cut short: lavapipe ends every loop of an
  // invocation once its loops have run 65,535 iterations in all (kernels/render_kernel.glsl).
  kCounterLoopLimited = 7,
  kCounterCount = 8
};

// Per dispatch; matches `layout(push_constant) uniform Push` in interface.glsl.
struct PushConstants {
  std::int32_t tile_origin[2];  // pixel of the tile's top-left corner
  std::int32_t tile_size[2];    // pixels covered by this dispatch
  std::int32_t image_size[2];   // full image, for camera rays
  std::uint32_t sample_base;    // index of the first sample of this pass
  std::uint32_t sample_count;   // samples each pixel takes in this dispatch
  std::uint32_t view;           // debug view (0 = beauty)
  std::uint32_t probe_count;    // probe kernel: number of points
  // Pixel of the full image that the accumulation image's (0, 0) holds: non-zero when a renderer
  // holds only a crop of the image (render --crop / --tile).
  std::int32_t accumulation_origin[2];
  // Render kernels: the dispatch's pixel list (kBindingLists), or kNoList. The sky pass fills
  // it; the path tracer's indirect dispatch then takes its pixels from it.
  std::uint32_t list_slot;
  std::uint32_t list_entries;  // the word of kBindingLists where the entries begin
};
static_assert(sizeof(PushConstants) == 56);

}  // namespace procsdf::shader_interface
