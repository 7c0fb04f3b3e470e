// The renderer: one scene on one device. It owns the accumulation image (rgb = sum of samples,
// a = their count), the parameter buffer, the statistics counters and the current compute
// pipeline, and renders progressively: each pass adds a few samples to every pixel, tile by tile,
// and reports progress between passes so a caller can show it or cancel.
//
// Programs and parameters are kept apart on purpose: set_program() with the same source (equal
// structure) only rewrites the parameter buffer, and a SPIR-V cache keyed by source hash makes
// going back to an earlier structure skip glslang (a disk cache does the same for structures any
// earlier process compiled). Each dispatch's work is capped (RendererOptions::
// max_dispatch_samples). All work is submitted and waited for inside each call, so nothing is in
// flight between calls. The VulkanContext must outlive the Renderer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "procsdf/compiled_scene.h"
#include "procsdf/diagnostics.h"
#include "procsdf/image.h"
#include "procsdf/image_parts.h"
#include "procsdf/shader_interface.h"
#include "procsdf/vk/context.h"

namespace procsdf::vk {

// The most pixel-samples one dispatch takes by default: a 256x256 tile at 16 samples.
constexpr std::uint64_t kDefaultMaxDispatchSamples = 256u * 256u * 16u;
// The least a dispatch cap can be: one workgroup (8x8 pixels) at one sample.
constexpr std::uint64_t kMinDispatchSamples =
    shader_interface::kWorkgroupSize * shader_interface::kWorkgroupSize;

struct RendererOptions {
  int tile_size = 256;  // pixels per side of a tile; the last tiles are clipped
  // Only these pixels of the width x height image (empty: all of them). The accumulation image,
  // read_image() and width()/height() are then the crop's; each pixel is bit-identical to the
  // same pixel of the full render, whatever the tile size or pass sizes. resize() drops the crop.
  PixelRect crop;
  // Bounds one dispatch's work, so a heavy scene cannot hold a GPU past a driver's watchdog
  // (about 2 s on some systems resets the device). A dispatch takes at most this many
  // pixel-samples (pixels x samples; raised to kMinDispatchSamples): a tile of a pass with more
  // is dispatched as several, first by splitting its samples into runs (in order, so each pixel's
  // bits do not change), then its pixels into strips. The cap also adapts: a dispatch measured
  // (by timestamps) above target_dispatch_ms lowers it for the next ones in proportion, and
  // dispatches well under the target raise it again, up to this value. 0 = never adapt.
  std::uint64_t max_dispatch_samples = kDefaultMaxDispatchSamples;
  double target_dispatch_ms = 100;
  // The most samples a pixel takes in one dispatch; 0 = automatic: one on a CPU device, no
  // limit on others. lavapipe ends every loop of an invocation once its loops have run 65,535
  // iterations in all, so an invocation that takes several samples of a heavy scene loses some
  // (RenderStats counts kCounterLoopLimited). One sample per dispatch keeps each invocation's
  // loops to one path's; a pixel's bits do not depend on the split.
  std::uint32_t max_samples_per_dispatch = 0;
  // The SPIR-V disk cache (procsdf/vk/spirv_disk_cache.h): a structure compiled by any earlier
  // process skips glslang. cache_dir "" = default_cache_dir(); false = the memory cache only.
  bool disk_cache = true;
  std::string cache_dir;
  // The debug view the renderer starts in (set_view): its pipeline is the one prepared and
  // warmed, so a render of that view compiles nothing in its first pass.
  std::uint32_t view = 0;
  // The sky pass (docs/PERFORMANCE.md, "The sky pass"): before the path tracer, a small kernel
  // takes the samples of pixels whose camera rays all meet nothing by the scene's bounds, and
  // the path tracer takes the other pixels only. The image is the same to the bit either way;
  // false is for measuring what it gains.
  bool sky_pass = true;
};

struct RenderCallbacks {
  std::function<void(std::uint32_t done, std::uint32_t total)> progress;  // after each pass
  // Asked after each submission (a pass of a large image is several, of about 150 ms each);
  // true stops with what is done. A pass cut short is left half done as render_tiles leaves one:
  // its finished tiles hold one pass more, samples_done() counts whole passes only, and the next
  // render() completes it first.
  std::function<bool()> cancelled;
  // Samples per pixel in one pass. 0 = automatic: start at 1 and grow so a pass takes about
  // 100-250 ms, keeping progress reports (and cancellation) flowing.
  std::uint32_t samples_per_pass = 0;
};

// Where a program's SPIR-V came from.
enum class SpirvOrigin { Compiled, MemoryCache, DiskCache };
const char* spirv_origin_name(SpirvOrigin origin);  // "glslang", "memory cache", "disk cache"

// SPIR-V cache use since the renderer was created (every prepare_program).
struct SpirvCacheStats {
  std::uint32_t compiled = 0;       // by glslang
  std::uint32_t from_memory = 0;    // this renderer's in-memory cache
  std::uint32_t from_disk = 0;      // the disk cache
  std::uint32_t disk_writes = 0;    // files written to the disk cache
  std::uint32_t disk_rejected = 0;  // disk files that failed their checks (then recompiled)
  // Programs whose built pipeline was taken again: a structure this renderer had before (one of
  // the last four it replaced) needs no SPIR-V, no pipeline and no warm-up.
  std::uint32_t pipelines_reused = 0;
};

// What one Renderer::render_tiles call did.
struct TileProgress {
  std::uint32_t tiles = 0;       // tiles rendered by this call
  std::uint32_t samples = 0;     // samples each of their pixels took
  bool pass_complete = false;    // the last tile of the pass: samples_done() grew by `samples`
  double ms = 0;                 // wall time of the call's one submission
};

struct RenderStats {
  std::uint32_t samples_done = 0;  // per pixel, since the last reset of the accumulation
  double gpu_ms = 0;    // device time of the passes since the last reset (timestamp queries;
                        // 0 where the queue has no timestamps)
  double wall_ms = 0;   // host time of the same passes, submission and waiting included
  double glslang_ms = 0;         // compile of the current program (0 when it came from the cache)
  double pipeline_ms = 0;        // vkCreateComputePipelines of the current program
  double first_dispatch_ms = 0;  // its warm-up dispatch: where lavapipe really compiles (LLVM)
  SpirvOrigin spirv_origin = SpirvOrigin::Compiled;  // of the current program
  SpirvCacheStats spirv_cache;                        // since creation, not reset
  // Dispatches since the last reset, the most pixel-samples one of them took, the longest one
  // (timestamps: the time between the ends of consecutive dispatches, an estimate where they
  // overlap on a GPU; 0 without timestamps), and the per-dispatch cap now in force.
  std::uint64_t dispatches = 0;
  std::uint64_t max_dispatch_samples = 0;
  double max_dispatch_ms = 0;
  std::uint64_t dispatch_cap = 0;
  std::uint32_t counters[shader_interface::kCounterCount] = {};  // see shader_interface::Counter
  // Pixel-dispatches whose samples the sky pass took (every camera ray met nothing), which the
  // path tracer's dispatches then left out (RendererOptions::sky_pass).
  std::uint64_t sky_pixels = 0;
  // Dispatches the sky pass went before: all of a submission's, or none where the last one that
  // ran it found it did not pay (then one submission in eight tries it again).
  std::uint64_t sky_dispatches = 0;
};

// A program compiled (by glslang, or from a SPIR-V cache), checked against its layout, with its
// pipeline built, but not yet current: the slow half of a program switch, which a viewer runs on
// a worker thread while the old program keeps rendering. Move-only; Renderer::set_program takes it.
class PreparedProgram {
 public:
  PreparedProgram();
  ~PreparedProgram();
  PreparedProgram(PreparedProgram&&) noexcept;
  PreparedProgram& operator=(PreparedProgram&&) noexcept;
  std::uint64_t source_hash() const;
  double glslang_ms() const;  // 0 when the SPIR-V came from the cache

  struct Internals;

 private:
  friend class Renderer;
  std::unique_ptr<Internals> internals_;
};

class Renderer {
 public:
  // Compiles render_kernel (KernelKind::Render) and allocates a width x height image.
  static Result<std::unique_ptr<Renderer>> create(VulkanContext& context,
                                                  const CompiledScene& render_kernel, int width,
                                                  int height, RendererOptions options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Makes `scene` the current program. Same source as now: only its params are written. Otherwise
  // compile (or take the cached SPIR-V), check reflection, build the pipeline, run a warm-up
  // dispatch, and reset the accumulation. On error the previous program stays current.
  // Equivalent to prepare_program followed by set_program(PreparedProgram). The current source
  // with a block of another length (the generic program of another structure) takes a new
  // parameter buffer and nothing else.
  Status set_program(const CompiledScene& scene);
  // The slow half of set_program: glslang (or the cache), reflection check, pipeline creation and
  // a warm-up dispatch (where lavapipe really compiles, with LLVM). Safe to call from another
  // thread while this renderer is used (it shares only the locked SPIR-V cache and queue, and the
  // pipeline count); the warm-up holds the queue, so a caller's own submissions meanwhile wait
  // for it. Builds a new pipeline, even for the current source, except for a structure among the
  // last few this renderer replaced, whose pipeline it takes again (SpirvCacheStats::
  // pipelines_reused). The renderer must outlive the call.
  Result<PreparedProgram> prepare_program(const CompiledScene& scene);
  // The quick half, on the render thread: makes `prepared` current with its parameters and resets
  // the accumulation. On error the previous program stays current.
  Status set_program(PreparedProgram prepared);
  // Writes a new parameter block (its size must be the current layout's) and resets accumulation.
  Status update_params(const ParamBlock& params);
  // Keeps `prepared` warm without making it current: among the programs this renderer replaced,
  // so that a set_program of its source takes its pipeline (the viewer builds the generic
  // program this way, ahead of the first structural edit).
  void keep_warm(PreparedProgram prepared);
  // Whether set_program(scene) would need no compile: its source is current or kept warm.
  bool is_warm(const CompiledScene& scene) const;
  // Forgets every sample and zeroes the counters. The clear itself is recorded into the next
  // submission, so this never fails and costs nothing until then.
  void reset_accumulation();
  // Reallocates the image at the new size (and resets the accumulation).
  Status resize(int width, int height);
  // The debug view (push constant `view`; 0 = beauty) for the following passes. Resets accumulation
  // when it changes, as the views' samples must not mix.
  void set_view(std::uint32_t view);

  // Adds `samples` samples per pixel, progressively (see RenderCallbacks). Cancellation is not an
  // error: samples_done() says how far it got.
  Status render(std::uint32_t samples, const RenderCallbacks& callbacks = {});

  // Part of a pass, for a viewer whose frame budget is shorter than a whole pass: continues the
  // pass begun by an earlier call (tiles row by row) with up to `max_tiles` more tiles in one
  // submission, each pixel taking `samples` samples (fixed when a pass begins; later values wait
  // for the next pass). Pixels of a half-done pass already hold their new samples, which the
  // per-pixel count in the accumulation keeps exact; samples_done() counts whole passes only.
  // render() first completes a pass that is half done.
  Result<TileProgress> render_tiles(std::uint32_t samples, std::uint32_t max_tiles);
  std::uint32_t tile_count() const;  // tiles per pass, for the current size and tile size

  // The image so far: rgb = sum / count (black where the count is 0), alpha = 1.
  Result<ImageRGBA32F> read_image();
  // The raw accumulation: rgb = sum of samples, alpha = their count.
  Result<ImageRGBA32F> read_accumulation();

  std::uint32_t samples_done() const;
  RenderStats stats() const;
  // Warnings the caller may show once (the disk cache could not be written); taken, not kept.
  std::vector<std::string> take_warnings();
  // Pipelines made for programs' views (beauty, debug): what a new structure or view costs. A
  // beauty pipeline's sky pass is made with it and not counted apart.
  std::size_t pipelines_created() const;
  int width() const;   // of the accumulation image: the crop's when there is one
  int height() const;

  struct Internals;  // Vulkan objects; complete only inside vk_backend (for the viewer's blit)
  Internals& internals() { return *internals_; }

 private:
  explicit Renderer(std::unique_ptr<Internals> internals);
  // Writes `values` to the parameter buffer, first made `layout`'s size where it is not.
  Status write_params(const ParamLayout& layout, const ParamBlock& values);
  std::unique_ptr<Internals> internals_;
};

}  // namespace procsdf::vk
