// The Vulkan state of a Renderer (private to vk_backend), so backend code that presents or blits
// the accumulation image (the viewer's swapchain path) can reach it without a public Vulkan type.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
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
  // The full image the camera sees; `image` holds its pixels from options.crop's corner on.
  std::int32_t full_width = 0;
  std::int32_t full_height = 0;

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
  // prepare_program may run on another thread than the render loop; these two are all it shares.
  std::mutex spirv_cache_mutex;
  std::unordered_map<std::uint64_t, CachedSpirv> spirv_cache;
  std::atomic<std::size_t> pipelines_created = 0;

  std::uint32_t view = 0;
  std::uint32_t samples_done = 0;
  // A pass that render_tiles has begun: the next tile to render (0 = none begun) and the samples
  // each of its tiles takes. samples_done counts the pass once its last tile is done.
  std::uint32_t partial_next = 0;
  std::uint32_t partial_samples = 0;
  bool clear_pending = true;  // the image and counters are cleared at the next submission
  double gpu_ms = 0;
  double wall_ms = 0;
  std::uint32_t counters[shader_interface::kCounterCount] = {};

  // Records the pending clear of the image and the counters, if any. Returns whether it did.
  bool record_pending_clear(VkCommandBuffer cmd);
  void bind_resources();
  std::uint32_t tile_count() const;
  // One submission of tiles [first, last) (row by row), each pixel taking `count` samples from
  // sample index samples_done: the pending clear, the dispatches, timestamps and the counters'
  // readback. Returns its wall time in ms. Does not advance samples_done.
  Result<double> submit_tiles(std::uint32_t first, std::uint32_t last, std::uint32_t count);
};

struct PreparedProgram::Internals {
  Renderer::Internals::Program program;
  ParamBlock params;  // the scene's values, written when the program becomes current
};

}  // namespace procsdf::vk
