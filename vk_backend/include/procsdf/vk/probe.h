// Distance probes: evaluates a scene's distance field on the device at given points. Tests use it
// to compare the GPU's field with the CPU evaluator; bounds code uses it to sample a field.
//
// The probe kernel (KernelKind::Probe) reads probe_points[i].xyz for i < push.probe_count and
// writes the distance to probe_points[i].w, where i = gl_WorkGroupID.x * 64 +
// gl_LocalInvocationIndex (workgroups of 8x8 dispatched along x only; push.image_size = {n, 1}).
#pragma once

#include <array>
#include <vector>

#include "procsdf/compiled_scene.h"
#include "procsdf/diagnostics.h"
#include "procsdf/field_check.h"
#include "procsdf/vk/context.h"

namespace procsdf::vk {

// Runs a probe or material-test kernel over `invocations` invocations with `buffer` bound as the
// probe buffer (binding 3), and returns the buffer as the kernel left it. `view` reaches the
// kernel as push.view (the material-test kernel's mode). `loop_limited`, when given, receives the
// kernel's count of invocations the device's loop limit cut short (the probe kernel counts them).
Result<std::vector<std::array<float, 4>>> run_buffer_kernel(VulkanContext& context,
                                                            const CompiledScene& kernel,
                                                            std::vector<std::array<float, 4>> buffer,
                                                            std::uint32_t invocations,
                                                            std::uint32_t view,
                                                            std::uint32_t* loop_limited = nullptr);


// Compiles probe_kernel (checking its reflection), runs it once over `points` with its own params,
// and returns one distance per point. Builds a one-off pipeline: meant for tests and tools, not a
// per-frame path. A probe the device's loop limit cut short has a wrong distance: without
// `loop_limited` that is an error; with it, their number is stored there and the distances returned.
Result<std::vector<float>> probe_distances(VulkanContext& context, const CompiledScene& probe_kernel,
                                           const std::vector<std::array<float, 3>>& points,
                                           std::uint32_t* loop_limited = nullptr);

// The probe `check_custom_primitive` (procsdf/field_check.h) takes, on `context`'s device: the
// distances and the number of probes the loop limit cut short. `context` must outlive it.
ProbeFunction field_check_probe(VulkanContext& context);

}  // namespace procsdf::vk
