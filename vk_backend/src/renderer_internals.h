// The Vulkan state of a Renderer (private to vk_backend), so backend code that presents or blits
// the accumulation image (the viewer's swapchain path) can reach it without a public Vulkan type.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "context_internals.h"
#include "kernel_pipeline.h"
#include "procsdf/vk/renderer.h"
#include "procsdf/vk/spirv_disk_cache.h"

namespace procsdf::vk {

struct Renderer::Internals {
  Internals(VulkanContext& context, RendererOptions renderer_options)
      : vk(context.internals()), options(renderer_options),
        samples_per_dispatch(options.max_samples_per_dispatch != 0 ? options.max_samples_per_dispatch
                             : vk.info.is_cpu                      ? 1u
                                                                   : ~0u) {}

  VulkanContext::Internals& vk;
  RendererOptions options;
  // options.max_samples_per_dispatch, resolved for this device.
  std::uint32_t samples_per_dispatch;
  // The full image the camera sees; `image` holds its pixels from options.crop's corner on.
  std::int32_t full_width = 0;
  std::int32_t full_height = 0;

  KernelLayout layout;
  StorageImage image;             // rgba32f, GENERAL layout for its whole life
  ParamBuffer params;             // the current program's parameter block, and its texel view
  Buffer stats;                   // kCounterCount uints, written by shaders with atomics
  Buffer stats_readback;          // host copy of `stats`, refreshed at the end of every pass
  Buffer moments;                 // binding 3: a vec4 per image pixel, x = sum of squared luminance
  // Binding 5: the sky pass's pixel lists, list_slots headers of four words and then a word per
  // accumulation pixel (shader_interface::kBindingLists). Grown (recreated) when a submission
  // has more dispatches than it has slots.
  Buffer lists;
  Buffer lists_readback;  // host copy of the lists' headers, refreshed at the end of every pass
  std::uint32_t list_slots = 0;
  VkDeviceSize list_pixels = 0;  // the accumulation pixels `lists` has entries for
  std::uint64_t sky_pixels = 0;      // RenderStats::sky_pixels
  std::uint64_t sky_dispatches = 0;  // RenderStats::sky_dispatches
  // Whether the sky pass pays for itself (submit_tiles judges it from each submission that ran
  // it): true after every reset of the accumulation (a new view); while false, the pass is tried
  // again every kSkyRetrySubmissions submissions.
  static constexpr std::uint32_t kSkyRetrySubmissions = 8;
  bool sky_pays = true;
  std::uint32_t submissions_without_sky = 0;
  // One timestamp before a submission's dispatches and one after each; empty where the queue has
  // no timestamps. Grown (recreated) when a submission has more dispatches than it holds.
  UniqueQueryPool timestamps;
  std::uint32_t timestamp_capacity = 0;

  struct Program {
    UniquePipeline pipeline;        // the beauty view's: no debug code (DEBUG_VIEWS false)
    bool pipeline_warm = false;     // its warm-up dispatch is done (warm_up)
    // The debug views' (DEBUG_VIEWS true), made from `spirv` and warmed when a debug view is the
    // view at prepare_program, or else when one first renders.
    UniquePipeline debug_pipeline;
    // The sky pass's (SKY_PASS true): made and warmed with the beauty pipeline when the kernel
    // has that constant (the generator's render kernels); null otherwise, and then the path
    // tracer's dispatches take every pixel.
    UniquePipeline sky_pipeline;
    bool sky_warm = false;
    std::vector<std::uint32_t> spirv;
    std::uint64_t key = 0;  // source hash
    std::string source;     // compared too, so a hash collision (or an unset hash) is harmless
    ParamLayout layout;
    double glslang_ms = 0;
    double pipeline_ms = 0;
    double first_dispatch_ms = 0;
    SpirvOrigin spirv_origin = SpirvOrigin::Compiled;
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
  // Programs that set_program replaced, newest last: going back to one of these structures (an
  // undo in the viewer) takes its pipeline again, built and already compiled by lavapipe, where
  // otherwise it would be built again (even from the SPIR-V cache and Mesa's: docs/PERFORMANCE.md)
  // and compiled at its first dispatch. prepare_program may take one on another thread.
  static constexpr std::size_t kRetiredPrograms = 4;
  mutable std::mutex retired_mutex;
  std::vector<Program> retired;
  // Adds `program` to the retired ones, newest, in place of any of its key, dropping the oldest
  // past kRetiredPrograms.
  void retire(Program program);
  std::unique_ptr<SpirvDiskCache> disk_cache;  // null when RendererOptions::disk_cache is off
  struct AtomicCacheStats {
    std::atomic<std::uint32_t> compiled = 0, from_memory = 0, from_disk = 0, disk_writes = 0,
                               disk_rejected = 0, pipelines_reused = 0;
  };
  AtomicCacheStats cache_stats;  // prepare_program may run on another thread

  // The debug view; prepare_program (on any thread) warms the pipeline of the view it finds.
  std::atomic<std::uint32_t> view = 0;
  std::uint32_t samples_done = 0;
  // A pass that render_tiles has begun: the next tile to render (0 = none begun) and the samples
  // each of its tiles takes. samples_done counts the pass once its last tile is done.
  std::uint32_t partial_next = 0;
  std::uint32_t partial_samples = 0;
  bool clear_pending = true;  // the image and counters are cleared at the next submission
  double gpu_ms = 0;
  double wall_ms = 0;
  std::uint32_t counters[shader_interface::kCounterCount] = {};

  // The per-dispatch cap now (adapted from options.max_dispatch_samples by measured dispatch
  // times), and what the dispatches since the last reset did.
  std::uint64_t dispatch_cap = 0;
  std::uint64_t dispatches = 0;
  std::uint64_t max_dispatch_samples = 0;
  double max_dispatch_ms = 0;
  // How many pixel-samples one of render()'s submissions takes: grown or shrunk from the measured
  // rate so a submission lasts about a pass's target time; whole tiles, at least one.
  std::uint64_t submission_budget = 0;
  // Back to the starting values for a new program (whose cost may be anything).
  void reset_adaptive_sizes();

  // The pipeline for the current view: the debug one, created on first use, for any view but 0.
  Result<VkPipeline> view_pipeline();
  // The sky pass's pipeline, warmed, when this render has one (the beauty view, a kernel with
  // the pass, RendererOptions::sky_pass); else VK_NULL_HANDLE.
  Result<VkPipeline> sky_pipeline_now();
  Result<UniquePipeline> specialized_pipeline(Program& p, std::uint32_t constant_id);
  // Makes and warms `p`'s debug-views pipeline, booking its times to p.
  Status add_debug_pipeline(Program& p);
  // Makes `p`'s sky-pass pipeline where its kernel has one (see Program::sky_pipeline), booking
  // its time to p.
  Status add_sky_pipeline(Program& p);
  // The warm-up dispatch of p's `pipeline` unless `warm` says it is done, booking its time to p.
  Status ensure_warm(Program& p, VkPipeline pipeline, bool& warm);
  // The lists buffer and its readback for `slots` dispatches of the current accumulation image
  // (not bound).
  Status make_lists(std::uint32_t slots);
  // The lists for `slots` dispatches of the current accumulation image, made anew (and bound)
  // when they hold fewer or another image's pixels. Only when no submitted work uses them.
  Status reserve_lists(std::uint32_t slots);
  // One dispatch of `pipeline` that touches nothing, on stand-in resources: where lavapipe
  // compiles it (see renderer.cpp). Its milliseconds.
  Result<double> warm_up(VkPipeline pipeline, VkDeviceSize param_bytes);
  // Records the pending clear of the image, the moments and the counters, if any. Returns
  // whether it did.
  bool record_pending_clear(VkCommandBuffer cmd);
  void bind_resources();
  std::uint32_t tile_count() const;
  // The rectangle of tile t (row by row) in accumulation-image pixels.
  PixelRect tile_area(std::uint32_t t) const;
  // One submission of tiles [first, last) (row by row), each pixel taking `count` samples from
  // sample index samples_done: the pending clear, the dispatches (each within dispatch_cap),
  // timestamps and the counters' readback. Adapts dispatch_cap from the measured dispatch times.
  // Returns its wall time in ms. Does not advance samples_done.
  Result<double> submit_tiles(std::uint32_t first, std::uint32_t last, std::uint32_t count);
  // Tiles [first, result) take about submission_budget pixel-samples at `count` samples: at
  // least one tile.
  std::uint32_t tiles_within_budget(std::uint32_t first, std::uint32_t count) const;
  // Runs tiles [first, tile_count()) at `count` samples in submissions of submission_budget,
  // asking `cancelled` between them. Returns the tile it stopped before (tile_count() when done)
  // and adds the submissions' wall time to *ms.
  Result<std::uint32_t> run_pass(std::uint32_t first, std::uint32_t count,
                                 const std::function<bool()>& cancelled, double* ms);
};

struct PreparedProgram::Internals {
  Renderer::Internals::Program program;
  ParamBlock params;  // the scene's values, written when the program becomes current
};

}  // namespace procsdf::vk
