// The Vulkan state of a Renderer (private to vk_backend), so backend code that presents or blits
// the accumulation image (the viewer's swapchain path) can reach it without a public Vulkan type.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "context_internals.h"
#include "kernel_pipeline.h"
#include "procsdf/vk/renderer.h"

namespace procsdf::vk {

struct Renderer::Internals {
  Internals(VulkanContext& context, RendererOptions renderer_options)
      : vk(context.internals()), options(renderer_options) {}

  VulkanContext::Internals& vk;
  RendererOptions options;

  KernelLayout layout;
  StorageImage image;             // rgba32f, GENERAL layout for its whole life
  Buffer params;                  // the current program's parameter block
  Buffer stats;                   // kCounterCount uints, written by shaders with atomics
  Buffer stats_readback;          // host copy of `stats`, refreshed at the end of every pass
  Buffer probe_dummy;             // binding 3 must be valid even though render kernels ignore it
  UniqueQueryPool timestamps;     // two per pass; empty where the queue has no timestamps

  struct Program {
    UniquePipeline pipeline;
    std::uint64_t key = 0;  // source hash
    std::string source;     // compared too, so a hash collision (or an unset hash) is harmless
    ParamLayout layout;
    double glslang_ms = 0;
    double pipeline_ms = 0;
    double first_dispatch_ms = 0;
  };
  Program program;
  bool has_program = false;

  struct CachedSpirv {
    std::string source;
    std::vector<std::uint32_t> spirv;
  };
  std::unordered_map<std::uint64_t, CachedSpirv> spirv_cache;
  std::size_t pipelines_created = 0;

  std::uint32_t view = 0;
  std::uint32_t samples_done = 0;
  bool clear_pending = true;  // the image and counters are cleared at the next submission
  double gpu_ms = 0;
  double wall_ms = 0;
  std::uint32_t counters[shader_interface::kCounterCount] = {};

  // Records the pending clear of the image and the counters, if any. Returns whether it did.
  bool record_pending_clear(VkCommandBuffer cmd);
  void bind_resources();
};

}  // namespace procsdf::vk
