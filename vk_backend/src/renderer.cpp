// The progressive tiled renderer: program switching (prepared on any thread, swapped in on the
// render thread) with SPIR-V caches (memory, then disk) and a warm-up dispatch, the parameter
// buffer, passes of tiles in bounded submissions and bounded dispatches with timestamps and
// counters, and image readback.
#include "procsdf/vk/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <utility>
#include <vector>

#include "procsdf/vk/shader_compiler.h"
#include "renderer_internals.h"

namespace procsdf::vk {
namespace {

namespace si = shader_interface;

constexpr double kTargetPassMs = 150;  // automatic pass size aims here (100-250 ms wanted), and
                                       // so does one submission of a pass split into several
constexpr VkDeviceSize kStatsBytes = si::kCounterCount * sizeof(std::uint32_t);

// One dispatch: a rectangle of accumulation pixels taking `samples` samples from sample index
// samples_done + sample_offset.
struct Dispatch {
  PixelRect rect;
  std::uint32_t sample_offset = 0;
  std::uint32_t samples = 0;
  std::uint64_t work() const { return std::uint64_t(rect.width()) * rect.height() * samples; }
};

// The dispatches of some tiles at `count` samples, each within `cap` pixel-samples (cap >=
// kMinDispatchSamples): a tile too big is cut into strips of whole rows (a multiple of the
// workgroup height where it can), or below one row into blocks one workgroup high; then each
// piece's samples into runs of at most `max_run`. waves[k] holds the k-th run of every piece:
// the pieces of a wave touch disjoint pixels, so only consecutive waves need a barrier between
// them, and each pixel takes its samples in order (the kernel adds them one at a time, so its
// bits do not depend on the split).
std::vector<std::vector<Dispatch>> plan_dispatches(const std::vector<PixelRect>& tiles,
                                                   std::uint32_t count, std::uint64_t cap,
                                                   std::uint32_t max_run) {
  const std::int32_t group = static_cast<std::int32_t>(si::kWorkgroupSize);
  std::vector<std::vector<Dispatch>> waves;
  auto add = [&](const PixelRect& piece) {
    const std::uint64_t pixels = std::uint64_t(piece.width()) * piece.height();
    const auto per_run =
        static_cast<std::uint32_t>(std::clamp<std::uint64_t>(cap / pixels, 1, std::min(count, max_run)));
    std::size_t wave = 0;
    for (std::uint32_t offset = 0; offset < count; offset += per_run, ++wave) {
      if (waves.size() <= wave) waves.emplace_back();
      waves[wave].push_back(Dispatch{piece, offset, std::min(per_run, count - offset)});
    }
  };
  for (const PixelRect& tile : tiles) {
    const std::int32_t w = tile.width();
    const std::int32_t h = tile.height();
    if (std::uint64_t(w) * h <= cap) {
      add(tile);
      continue;
    }
    std::int32_t piece_w = w;
    std::int32_t piece_h = 0;
    if (const auto rows = static_cast<std::int32_t>(cap / std::uint64_t(w)); rows >= 1) {
      piece_h = rows >= group ? rows - rows % group : rows;
    } else {
      piece_h = std::min(h, group);
      piece_w = static_cast<std::int32_t>(cap / std::uint64_t(piece_h));
      if (piece_w >= group) piece_w -= piece_w % group;
    }
    for (std::int32_t y = tile.y0; y < tile.y1; y += piece_h) {
      for (std::int32_t x = tile.x0; x < tile.x1; x += piece_w) {
        add(PixelRect{x, y, std::min(x + piece_w, tile.x1), std::min(y + piece_h, tile.y1)});
      }
    }
  }
  return waves;
}

// The next per-dispatch cap from a submission's measured dispatches (work in pixel-samples, ms):
// any dispatch over the target lowers the cap to what would have taken 80% of the target at its
// measured rate; when all were under a quarter of the target and the cap was what limited them,
// it doubles, up to `max_cap`. A target of 0 turns adaptation off.
std::uint64_t adapt_dispatch_cap(std::uint64_t cap, std::uint64_t max_cap, double target_ms,
                                 const std::vector<std::pair<std::uint64_t, double>>& measured) {
  if (target_ms <= 0 || measured.empty()) return cap;
  std::uint64_t next = cap;
  bool over = false;
  double longest = 0;
  std::uint64_t biggest = 0;
  for (const auto& [work, ms] : measured) {
    longest = std::max(longest, ms);
    biggest = std::max(biggest, work);
    if (ms > target_ms) {
      over = true;
      const double fits = static_cast<double>(work) * 0.8 * target_ms / ms;
      next = std::min(next, std::max<std::uint64_t>(kMinDispatchSamples, static_cast<std::uint64_t>(fits)));
    }
  }
  if (!over && longest < target_ms / 4 && biggest * 2 >= cap) next = std::min(max_cap, cap * 2);
  return next;
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::uint32_t groups_for(std::int32_t pixels) {
  return (static_cast<std::uint32_t>(pixels) + si::kWorkgroupSize - 1) / si::kWorkgroupSize;
}

Status check_size(int width, int height) {
  if (width <= 0 || height <= 0) {
    return make_error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                      " must be positive");
  }
  return Ok{};
}

constexpr VkDeviceSize kMomentBytes = 4 * sizeof(float);  // per pixel: a vec4, x used

// The accumulation image (rgba32f) of w x h pixels, the copy read_accumulation reads it back
// through, and the moments buffer of adaptive sampling fit the device: checked before any
// allocation, not after a long render.
Status check_accumulation_fits(VulkanContext::Internals& vk, int w, int h) {
  if (Status s = check_image_fits(w, h, 4 * sizeof(float), vk.limits, vk.info.name, "accumulation image",
                                  /*read_back=*/true);
      !s) {
    return s;
  }
  const std::uint64_t moments = std::uint64_t(w) * std::uint64_t(h) * kMomentBytes;
  if (vk.limits.max_storage_buffer_range > 0 && moments > vk.limits.max_storage_buffer_range) {
    return make_error("a " + std::to_string(w) + "x" + std::to_string(h) + " image's per-pixel moments need " +
                      std::to_string(moments) + " bytes, more than the " +
                      std::to_string(vk.limits.max_storage_buffer_range) + " one storage buffer may hold on " +
                      vk.info.name + " (maxStorageBufferRange); render the image in parts (crops or tiles, "
                      "each within the limit) and merge them");
  }
  return Ok{};
}

// The moments buffer of an accumulation image of w x h pixels.
Result<Buffer> create_moments(VulkanContext::Internals& vk, std::int32_t w, std::int32_t h) {
  return vk.create_buffer(VkDeviceSize(w) * VkDeviceSize(h) * kMomentBytes,
                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Device);
}

// A program's block must be as long as its layout says.
Status check_block_size(const CompiledScene& scene) {
  if (scene.params.size() == scene.layout.size_bytes()) return Ok{};
  return make_error("parameter block is " + std::to_string(scene.params.size()) + " bytes; its layout says " +
                        std::to_string(scene.layout.size_bytes()),
                    scene.source_name);
}

}  // namespace

const char* spirv_origin_name(SpirvOrigin origin) {
  switch (origin) {
    case SpirvOrigin::Compiled: return "glslang";
    case SpirvOrigin::MemoryCache: return "memory cache";
    case SpirvOrigin::DiskCache: return "disk cache";
  }
  return "?";
}

// lavapipe compiles the shader with LLVM at the first dispatch, not at pipeline creation (up to
// a second for a large scene). One workgroup with sample_count 0 (nothing touched) moves that
// cost here, out of the first pass, and off the render thread when prepare_program runs on a
// worker. It binds a descriptor set of its own with stand-in resources, as the renderer's set may
// be rewritten meanwhile (resize); a set from an identically defined layout is compatible.
// llvmpipe specialises the compiled code on the bound image's static state, which includes
// whether each dimension is a power of two: a stand-in of another kind makes the first real
// dispatch compile all over again (docs/PERFORMANCE.md). So the stand-in matches the
// accumulation image's power-of-two-ness, at 1 or 3 pixels a side.
Result<double> Renderer::Internals::warm_up(VkPipeline pipeline, VkDeviceSize param_bytes) {
  const auto dispatch_start = std::chrono::steady_clock::now();
  Result<KernelLayout> warm_layout = create_kernel_layout(vk.vk_device());
  if (!warm_layout) return warm_layout.errors();
  auto stand_in_extent = [](std::uint32_t n) {
    return (n & (n - 1)) == 0 ? 1u : 3u;
  };
  Result<StorageImage> warm_image =
      vk.create_storage_image(stand_in_extent(image.width), stand_in_extent(image.height), VK_FORMAT_R32G32B32A32_SFLOAT);
  if (!warm_image) return warm_image.errors();
  const VkDeviceSize scratch_bytes = std::max<VkDeviceSize>({param_bytes, kStatsBytes, 16});
  Result<ParamBuffer> scratch = create_param_buffer(vk, scratch_bytes);
  if (!scratch) return scratch.errors();
  KernelBindings stand_ins;
  stand_ins.accumulation = warm_image->view.get();
  bind_params(stand_ins, *scratch);
  stand_ins.stats = stand_ins.probe = stand_ins.lists = scratch->buffer.buffer.get();
  stand_ins.stats_size = stand_ins.probe_size = stand_ins.lists_size = scratch_bytes;
  write_kernel_bindings(vk.vk_device(), warm_layout->set, stand_ins);
  Status warmed = vk.submit_and_wait([&](VkCommandBuffer cmd) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout.pipeline_layout.get(), 0,
                            1, &warm_layout->set, 0, nullptr);
    si::PushConstants push{};
    push.tile_size[0] = push.tile_size[1] = 1;
    push.image_size[0] = push.image_size[1] = 1;
    push.list_slot = si::kNoList;
    vkCmdPushConstants(cmd, layout.pipeline_layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                       sizeof(push), &push);
    vkCmdDispatch(cmd, 1, 1, 1);
  });
  if (!warmed) return warmed.errors();
  return ms_since(dispatch_start);
}

// A pipeline of p's SPIR-V with the bool specialization constant `constant_id` on (32 bits),
// its creation's time booked to p.
Result<UniquePipeline> Renderer::Internals::specialized_pipeline(Program& p, std::uint32_t constant_id) {
  const VkBool32 on = VK_TRUE;
  const VkSpecializationMapEntry entry{constant_id, 0, sizeof(VkBool32)};
  VkSpecializationInfo info{};
  info.mapEntryCount = 1;
  info.pMapEntries = &entry;
  info.dataSize = sizeof on;
  info.pData = &on;
  const auto pipeline_start = std::chrono::steady_clock::now();
  Result<UniquePipeline> made = create_compute_pipeline(vk.vk_device(), layout.pipeline_layout.get(), p.spirv, &info);
  p.pipeline_ms += ms_since(pipeline_start);
  return made;
}

Status Renderer::Internals::add_debug_pipeline(Program& p) {
  // Specialization constant 0 is DEBUG_VIEWS (kernels/render_kernel.glsl).
  Result<UniquePipeline> debug = specialized_pipeline(p, 0);
  if (!debug) return debug.errors();
  ++pipelines_created;
  Result<double> warmed = warm_up(debug->get(), p.layout.size_bytes());
  if (!warmed) return warmed.errors();
  p.first_dispatch_ms += *warmed;
  p.debug_pipeline = std::move(debug.value());
  return Ok{};
}

Status Renderer::Internals::add_sky_pipeline(Program& p) {
  // Specialization constant 1 is SKY_PASS (kernels/render_kernel.glsl). A kernel without it
  // would run its whole main in the sky pass, and again in the path tracer's.
  constexpr std::uint32_t kSkyPassConstant = 1;
  if (!has_specialization_constant(p.spirv, kSkyPassConstant)) return Ok{};
  Result<UniquePipeline> sky = specialized_pipeline(p, kSkyPassConstant);
  if (!sky) return sky.errors();
  // pipelines_created counts the beauty pipeline alone.
  p.sky_pipeline = std::move(sky.value());
  return Ok{};
}

Status Renderer::Internals::ensure_warm(Program& p, VkPipeline pipeline, bool& warm) {
  if (warm) return Ok{};
  Result<double> warmed = warm_up(pipeline, p.layout.size_bytes());
  if (!warmed) return warmed.errors();
  p.first_dispatch_ms += *warmed;
  warm = true;
  return Ok{};
}

Status Renderer::Internals::make_lists(std::uint32_t slots) {
  const VkDeviceSize pixels = VkDeviceSize(image.width) * image.height;
  Result<Buffer> made = vk.create_buffer(
      (4 * VkDeviceSize(slots) + pixels) * sizeof(std::uint32_t),
      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
      MemoryUse::Device);
  if (!made) return made.errors();
  Result<Buffer> readback = vk.create_buffer(4 * VkDeviceSize(slots) * sizeof(std::uint32_t),
                                             VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Host);
  if (!readback) return readback.errors();
  lists = std::move(made.value());
  lists_readback = std::move(readback.value());
  list_slots = slots;
  list_pixels = pixels;
  return Ok{};
}

Status Renderer::Internals::reserve_lists(std::uint32_t slots) {
  if (slots <= list_slots && list_pixels == VkDeviceSize(image.width) * image.height) return Ok{};
  if (Status s = make_lists(std::max(slots, list_slots)); !s) return s;
  bind_resources();
  return Ok{};
}

// The pipeline of the current view, warmed: a view that was not the one prepare_program found
// (a key in the viewer) is made or warmed at its first pass.
Result<VkPipeline> Renderer::Internals::view_pipeline() {
  if (view == 0) {
    if (Status s = ensure_warm(program, program.pipeline.get(), program.pipeline_warm); !s) return s.errors();
    return program.pipeline.get();
  }
  if (!program.debug_pipeline)
    if (Status s = add_debug_pipeline(program); !s) return s.errors();
  return program.debug_pipeline.get();
}

Result<VkPipeline> Renderer::Internals::sky_pipeline_now() {
  if (!options.sky_pass || view != 0 || !program.sky_pipeline) return VkPipeline{VK_NULL_HANDLE};
  if (Status s = ensure_warm(program, program.sky_pipeline.get(), program.sky_warm); !s) return s.errors();
  return program.sky_pipeline.get();
}

void Renderer::Internals::reset_adaptive_sizes() {
  dispatch_cap = std::max(options.max_dispatch_samples, kMinDispatchSamples);
  submission_budget = std::uint64_t(options.tile_size) * std::uint64_t(options.tile_size);
}

bool Renderer::Internals::record_pending_clear(VkCommandBuffer cmd) {
  if (!clear_pending) return false;
  full_memory_barrier(cmd);  // earlier passes' writes finish before the clear overwrites them
  const VkClearColorValue zero{};
  const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdClearColorImage(cmd, image.image.get(), VK_IMAGE_LAYOUT_GENERAL, &zero, 1, &range);
  vkCmdFillBuffer(cmd, stats.buffer.get(), 0, VK_WHOLE_SIZE, 0);
  vkCmdFillBuffer(cmd, moments.buffer.get(), 0, VK_WHOLE_SIZE, 0);
  full_memory_barrier(cmd);
  return true;
}

void Renderer::Internals::bind_resources() {
  KernelBindings b;
  b.accumulation = image.view.get();
  bind_params(b, params);
  b.stats = stats.buffer.get();
  b.stats_size = stats.size;
  b.probe = moments.buffer.get();
  b.probe_size = moments.size;
  b.lists = lists.buffer.get();
  b.lists_size = lists.size;
  write_kernel_bindings(vk.vk_device(), layout.set, b);
}

Renderer::Renderer(std::unique_ptr<Internals> internals) : internals_(std::move(internals)) {}
Renderer::~Renderer() = default;

Result<std::unique_ptr<Renderer>> Renderer::create(VulkanContext& context,
                                                   const CompiledScene& render_kernel, int width,
                                                   int height, RendererOptions options) {
  if (Status s = check_size(width, height); !s) return s.errors();
  if (options.tile_size <= 0) {
    return make_error("tile size " + std::to_string(options.tile_size) + " must be positive");
  }
  if (!(options.target_dispatch_ms >= 0) || !std::isfinite(options.target_dispatch_ms)) {
    return make_error("target dispatch time " + std::to_string(options.target_dispatch_ms) +
                      " ms must be 0 (no adaptation) or positive");
  }
  if (options.crop.empty()) {
    options.crop = PixelRect{0, 0, width, height};
  } else if (Status s = check_crop(options.crop, width, height); !s) {
    return s.errors();
  }
  if (Status s = check_accumulation_fits(context.internals(), options.crop.width(), options.crop.height()); !s) {
    return s.errors();
  }
  auto in = std::make_unique<Internals>(context, options);
  in->view = options.view;
  in->full_width = width;
  in->full_height = height;
  in->reset_adaptive_sizes();
  if (options.disk_cache) {
    const std::string root = options.cache_dir.empty() ? default_cache_dir() : options.cache_dir;
    if (!root.empty()) in->disk_cache = std::make_unique<SpirvDiskCache>(root);
  }
  VulkanContext::Internals& vk = in->vk;

  Result<KernelLayout> layout = create_kernel_layout(vk.vk_device());
  if (!layout) return layout.errors();
  in->layout = std::move(layout.value());

  Result<StorageImage> image = vk.create_storage_image(static_cast<std::uint32_t>(options.crop.width()),
                                                       static_cast<std::uint32_t>(options.crop.height()),
                                                       VK_FORMAT_R32G32B32A32_SFLOAT);
  if (!image) return image.errors();
  in->image = std::move(image.value());

  Result<Buffer> stats = vk.create_buffer(kStatsBytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                          MemoryUse::Device);
  if (!stats) return stats.errors();
  in->stats = std::move(stats.value());
  Result<Buffer> readback =
      vk.create_buffer(kStatsBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Host);
  if (!readback) return readback.errors();
  in->stats_readback = std::move(readback.value());
  Result<Buffer> moments = create_moments(vk, options.crop.width(), options.crop.height());
  if (!moments) return moments.errors();
  in->moments = std::move(moments.value());
  // Bound with the rest when set_program makes the parameter buffer.
  constexpr std::uint32_t kInitialListSlots = 64;
  if (Status s = in->make_lists(kInitialListSlots); !s) return s.errors();

  std::unique_ptr<Renderer> renderer(new Renderer(std::move(in)));
  if (Status s = renderer->set_program(render_kernel); !s) return s.errors();
  return renderer;
}

Status Renderer::set_program(const CompiledScene& scene) {
  Internals& in = *internals_;
  const std::uint64_t key = scene.source_hash != 0 ? scene.source_hash : structure_hash(scene.source);
  if (in.has_program && key == in.program.key && scene.source == in.program.source &&
      scene.kind == KernelKind::Render) {
    if (scene.layout.size_bytes() == in.program.layout.size_bytes()) return update_params(scene.params);
    // The same kernel with a block of another length: the generic program given another
    // structure. Its values, in a larger buffer where they need one, and nothing for the compiler.
    if (Status s = check_block_size(scene); !s) return s.errors();
    if (Status s = write_params(scene.layout, scene.params); !s) return s.errors();
    in.program.layout = scene.layout;
    in.reset_adaptive_sizes();  // another structure, another cost per sample
    reset_accumulation();
    return Ok{};
  }
  Result<PreparedProgram> prepared = prepare_program(scene);
  if (!prepared) return prepared.errors();
  return set_program(std::move(prepared.value()));
}

Result<PreparedProgram> Renderer::prepare_program(const CompiledScene& scene) {
  Internals& in = *internals_;
  if (scene.kind != KernelKind::Render && scene.kind != KernelKind::Minimal) {
    return make_error("the renderer needs a render kernel (or the bench's minimal kernel); this is a probe or "
                      "material-test kernel",
                      scene.source_name);
  }
  if (Status s = check_block_size(scene); !s) return s.errors();
  // Hand-made scenes may leave source_hash unset; hash them here rather than treat them all alike.
  const std::uint64_t key = scene.source_hash != 0 ? scene.source_hash : structure_hash(scene.source);

  PreparedProgram out;
  out.internals_ = std::make_unique<PreparedProgram::Internals>();
  Internals::Program& next = out.internals_->program;
  next.key = key;
  next.source = scene.source;
  next.layout = scene.layout;
  out.internals_->params = scene.params;

  // A structure this renderer had a moment ago: its pipeline as it was, compiled and warm.
  {
    std::lock_guard lock(in.retired_mutex);
    for (auto it = in.retired.begin(); it != in.retired.end(); ++it) {
      if (it->key != key || it->source != scene.source) continue;
      next = std::move(*it);
      in.retired.erase(it);
      next.layout = scene.layout;
      next.glslang_ms = next.pipeline_ms = next.first_dispatch_ms = 0;
      next.spirv_origin = SpirvOrigin::MemoryCache;
      ++in.cache_stats.pipelines_reused;
      return out;
    }
  }

  // A copy, taken under the lock: another thread may be filling the cache meanwhile.
  std::optional<std::vector<std::uint32_t>> spirv;
  {
    std::lock_guard lock(in.spirv_cache_mutex);
    auto cached = in.spirv_cache.find(key);
    if (cached != in.spirv_cache.end() && cached->second.source == scene.source) {
      spirv = cached->second.spirv;
    }
  }
  if (spirv) {
    // The same source may come with another layout only through a generator bug; cheap to check.
    if (Status s = check_reflection(*spirv, scene); !s) return s.errors();
    next.spirv_origin = SpirvOrigin::MemoryCache;
    ++in.cache_stats.from_memory;
  } else {
    if (in.disk_cache) {
      std::vector<std::uint32_t> stored;
      const DiskLookup found = in.disk_cache->load(scene.source, stored);
      // A file that passed its checks but not reflection is as good as corrupt: recompile, which
      // reports the real error if there is one, and overwrite it.
      if (found == DiskLookup::Hit && check_reflection(stored, scene)) {
        spirv = std::move(stored);
        next.spirv_origin = SpirvOrigin::DiskCache;
        ++in.cache_stats.from_disk;
      } else if (found != DiskLookup::Miss) {
        ++in.cache_stats.disk_rejected;
      }
    }
    if (!spirv) {
      Result<CompileResult> compiled = compile_glsl(scene);
      if (!compiled) return compiled.errors();
      next.glslang_ms = compiled->glslang_ms;
      // Checked before caching, so the caches only hold SPIR-V that matched its layout.
      if (Status s = check_reflection(compiled->spirv, scene); !s) return s.errors();
      spirv = std::move(compiled->spirv);
      next.spirv_origin = SpirvOrigin::Compiled;
      ++in.cache_stats.compiled;
      if (in.disk_cache && in.disk_cache->store(scene.source, *spirv)) ++in.cache_stats.disk_writes;
    }
    std::lock_guard lock(in.spirv_cache_mutex);
    Internals::CachedSpirv& entry = in.spirv_cache[key];
    entry.source = scene.source;
    entry.spirv = *spirv;
  }

  // vkCreateComputePipelines needs no external synchronisation: only the device and the
  // pipeline layout, which never change after create().
  const auto pipeline_start = std::chrono::steady_clock::now();
  Result<UniquePipeline> pipeline =
      create_compute_pipeline(in.vk.vk_device(), in.layout.pipeline_layout.get(), *spirv);
  if (!pipeline) return pipeline.errors();
  next.pipeline_ms = ms_since(pipeline_start);
  next.pipeline = std::move(pipeline.value());
  next.spirv = std::move(*spirv);  // for the debug views' pipeline, made later
  ++in.pipelines_created;
  if (scene.kind == KernelKind::Render) {
    if (Status s = in.add_sky_pipeline(next); !s) return s.errors();
  }

  // Only the pipelines of the view now are warmed (or, for a debug view, made): a render of
  // another view would spend the compile for nothing.
  if (in.view == 0) {
    if (Status s = in.ensure_warm(next, next.pipeline.get(), next.pipeline_warm); !s) return s.errors();
    if (next.sky_pipeline && in.options.sky_pass) {
      if (Status s = in.ensure_warm(next, next.sky_pipeline.get(), next.sky_warm); !s) return s.errors();
    }
  } else if (Status s = in.add_debug_pipeline(next); !s) {
    return s.errors();
  }
  return out;
}

Status Renderer::set_program(PreparedProgram prepared) {
  Internals& in = *internals_;
  if (!prepared.internals_) return make_error("set_program: this PreparedProgram is empty");
  Internals::Program& next = prepared.internals_->program;
  const ParamBlock& values = prepared.internals_->params;

  // Everything that can fail happens before the current program is touched.
  if (Status s = write_params(next.layout, values); !s) return s.errors();
  if (in.has_program) in.retire(std::move(in.program));
  in.program = std::move(next);
  in.has_program = true;
  in.reset_adaptive_sizes();
  reset_accumulation();
  return Ok{};
}

Status Renderer::write_params(const ParamLayout& layout, const ParamBlock& values) {
  Internals& in = *internals_;
  // The buffer is a power of two (create_param_buffer): a block that fits keeps it.
  const VkDeviceSize params_bytes = std::max<VkDeviceSize>(layout.size_bytes(), 16);
  if (!in.params.buffer.buffer || in.params.buffer.size < params_bytes) {
    Result<ParamBuffer> params = create_param_buffer(in.vk, params_bytes);
    if (!params) return params.errors();
    in.params = std::move(params.value());
    in.bind_resources();
  }
  return in.vk.write_buffer(in.params.buffer, values.data(), values.size());
}

void Renderer::Internals::retire(Program retiring) {
  std::lock_guard lock(retired_mutex);
  const std::uint64_t key = retiring.key;
  std::erase_if(retired, [&](const Program& p) { return p.key == key; });
  retired.push_back(std::move(retiring));
  if (retired.size() > kRetiredPrograms) retired.erase(retired.begin());
}

void Renderer::keep_warm(PreparedProgram prepared) {
  if (prepared.internals_) internals_->retire(std::move(prepared.internals_->program));
}

bool Renderer::is_warm(const CompiledScene& scene) const {
  const Internals& in = *internals_;
  const std::uint64_t key = scene.source_hash != 0 ? scene.source_hash : structure_hash(scene.source);
  if (in.has_program && in.program.key == key && in.program.source == scene.source) return true;
  std::lock_guard lock(in.retired_mutex);
  return std::any_of(in.retired.begin(), in.retired.end(),
                     [&](const Internals::Program& p) { return p.key == key && p.source == scene.source; });
}

Status Renderer::update_params(const ParamBlock& params) {
  Internals& in = *internals_;
  if (!in.program.layout.accepts(params.size())) {
    return make_error("parameter block is " + std::to_string(params.size()) +
                      " bytes; the current program's layout is " +
                      std::to_string(in.program.layout.size_bytes()));
  }
  // No submitted work is ever in flight between calls, so the buffer can be written directly.
  // A block of another length (a runtime-sized array's, as a pruned fold's lists after a move)
  // takes a larger buffer where it needs one, and the same program.
  if (params.size() != in.program.layout.size_bytes()) {
    ParamLayout layout = in.program.layout;
    layout.resize_runtime_array(params.size());
    if (Status s = write_params(layout, params); !s) return s.errors();
    in.program.layout = std::move(layout);
  } else if (Status s = in.vk.write_buffer(in.params.buffer, params.data(), params.size()); !s) {
    return s.errors();
  }
  reset_accumulation();
  return Ok{};
}

void Renderer::reset_accumulation() {
  Internals& in = *internals_;
  in.clear_pending = true;
  in.samples_done = 0;
  in.partial_next = 0;
  in.gpu_ms = 0;
  in.wall_ms = 0;
  in.dispatches = 0;
  in.max_dispatch_samples = 0;
  in.max_dispatch_ms = 0;
  in.sky_pays = true;
  in.submissions_without_sky = 0;
  in.sky_pixels = 0;
  in.sky_dispatches = 0;
  std::fill(std::begin(in.counters), std::end(in.counters), 0u);
}

Status Renderer::resize(int width, int height) {
  if (Status s = check_size(width, height); !s) return s;
  Internals& in = *internals_;
  const PixelRect whole{0, 0, width, height};
  if (in.options.crop == whole && width == in.full_width && height == in.full_height) return Ok{};
  if (Status s = check_accumulation_fits(in.vk, width, height); !s) return s;
  Result<StorageImage> image = in.vk.create_storage_image(
      static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height),
      VK_FORMAT_R32G32B32A32_SFLOAT);
  if (!image) return image.errors();
  Result<Buffer> moments = create_moments(in.vk, width, height);
  if (!moments) return moments.errors();
  in.image = std::move(image.value());
  in.moments = std::move(moments.value());
  in.full_width = width;
  in.full_height = height;
  in.options.crop = whole;
  if (Status s = in.reserve_lists(in.list_slots); !s) return s;  // for the new image's pixels
  in.bind_resources();
  reset_accumulation();
  return Ok{};
}

void Renderer::set_view(std::uint32_t view) {
  if (view == internals_->view) return;
  internals_->view = view;
  reset_accumulation();
}

std::uint32_t Renderer::Internals::tile_count() const {
  const auto tile = static_cast<std::uint32_t>(options.tile_size);
  return ((image.width + tile - 1) / tile) * ((image.height + tile - 1) / tile);
}

PixelRect Renderer::Internals::tile_area(std::uint32_t t) const {
  const std::int32_t tile = options.tile_size;
  const std::uint32_t tiles_x = (image.width + static_cast<std::uint32_t>(tile) - 1) / tile;
  const std::int32_t x = static_cast<std::int32_t>(t % tiles_x) * tile;
  const std::int32_t y = static_cast<std::int32_t>(t / tiles_x) * tile;
  return PixelRect{x, y, std::min(x + tile, static_cast<std::int32_t>(image.width)),
                   std::min(y + tile, static_cast<std::int32_t>(image.height))};
}

Result<double> Renderer::Internals::submit_tiles(std::uint32_t first, std::uint32_t last,
                                                 std::uint32_t count) {
  const VkPipelineLayout pipeline_layout = layout.pipeline_layout.get();
  std::vector<PixelRect> tiles;
  for (std::uint32_t t = first; t < last; ++t) tiles.push_back(tile_area(t));
  const std::vector<std::vector<Dispatch>> waves = plan_dispatches(tiles, count, dispatch_cap, samples_per_dispatch);
  std::vector<const Dispatch*> order;  // in recorded order, for the timestamps after each
  for (const auto& wave : waves)
    for (const Dispatch& d : wave) order.push_back(&d);

  Result<VkPipeline> pipeline = view_pipeline();
  if (!pipeline) return pipeline.errors();
  Result<VkPipeline> sky = sky_pipeline_now();
  if (!sky) return sky.errors();
  if (!sky_pays && submissions_without_sky + 1 < kSkyRetrySubmissions) *sky = VK_NULL_HANDLE;
  if (*sky == VK_NULL_HANDLE) ++submissions_without_sky;
  else submissions_without_sky = 0;
  // The sky pass goes before each dispatch whose pixels an indirect dispatch of one dimension
  // can cover: 65,535 workgroups, the least any device allows. A larger one is dispatched whole.
  constexpr std::uint64_t kMaxListPixels = 65535ull * si::kWorkgroupSize * si::kWorkgroupSize;
  auto listed = [&](const Dispatch& d) {
    return *sky != VK_NULL_HANDLE && std::uint64_t(d.rect.width()) * d.rect.height() <= kMaxListPixels;
  };
  if (*sky != VK_NULL_HANDLE) {
    if (Status s = reserve_lists(static_cast<std::uint32_t>(order.size())); !s) return s.errors();
  }
  // Each list's header before its sky pass: no workgroups yet (x), y = z = 1, no entries.
  std::vector<std::uint32_t> headers;
  if (*sky != VK_NULL_HANDLE) {
    headers.reserve(4 * order.size());
    for (std::size_t i = 0; i < order.size(); ++i) headers.insert(headers.end(), {0u, 1u, 1u, 0u});
  }

  // Timestamp 0 before the first dispatch, then one after each dispatch of the path tracer and
  // one after each wave's sky passes. stamp_ends[i] is the dispatch (in `order`) that stamp i + 1
  // ends, or -1 for sky passes.
  std::vector<std::ptrdiff_t> stamp_ends;
  for (std::size_t w = 0, i = 0; w < waves.size(); ++w) {
    if (*sky != VK_NULL_HANDLE) stamp_ends.push_back(-1);
    for (std::size_t k = 0; k < waves[w].size(); ++k) stamp_ends.push_back(static_cast<std::ptrdiff_t>(i++));
  }
  const auto stamp_count = static_cast<std::uint32_t>(stamp_ends.size() + 1);
  if (vk.timestamp_valid_bits > 0 && stamp_count > timestamp_capacity) {
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = std::max(stamp_count, 2 * timestamp_capacity);
    VkQueryPool pool = VK_NULL_HANDLE;
    const VkResult result = vkCreateQueryPool(vk.vk_device(), &info, nullptr, &pool);
    if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateQueryPool", result));
    timestamps = UniqueQueryPool(vk.vk_device(), pool);  // nothing is in flight: safe to replace
    timestamp_capacity = info.queryCount;
  }

  bool cleared = false;
  const auto start = std::chrono::steady_clock::now();
  Status submitted = vk.submit_and_wait([&](VkCommandBuffer cmd) {
    cleared = record_pending_clear(cmd);
    // At most 65,536 bytes an update.
    constexpr std::size_t kUpdateWords = 65536 / sizeof(std::uint32_t);
    for (std::size_t at = 0; at < headers.size(); at += kUpdateWords) {
      const std::size_t words = std::min(kUpdateWords, headers.size() - at);
      vkCmdUpdateBuffer(cmd, lists.buffer.get(), at * sizeof(std::uint32_t), words * sizeof(std::uint32_t),
                        headers.data() + at);
    }
    // The previous pass (another submission) wrote the same pixels; a fence wait alone does not
    // make those writes visible to this pass's reads.
    full_memory_barrier(cmd);
    if (timestamps) {
      vkCmdResetQueryPool(cmd, timestamps.get(), 0, stamp_count);
      vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, timestamps.get(), 0);
    }
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_layout, 0, 1, &layout.set,
                            0, nullptr);
    auto push_for = [&](const Dispatch& d, std::uint32_t slot) {
      si::PushConstants push{};
      // Tiles cover the crop (the whole image when there is none); the camera sees the full
      // image.
      push.tile_origin[0] = options.crop.x0 + d.rect.x0;
      push.tile_origin[1] = options.crop.y0 + d.rect.y0;
      push.tile_size[0] = d.rect.width();
      push.tile_size[1] = d.rect.height();
      push.image_size[0] = full_width;
      push.image_size[1] = full_height;
      push.accumulation_origin[0] = options.crop.x0;
      push.accumulation_origin[1] = options.crop.y0;
      push.sample_base = samples_done + d.sample_offset;
      push.sample_count = d.samples;
      push.view = view;
      push.probe_count = 0;
      push.list_slot = slot;
      push.list_entries = 4 * list_slots;
      vkCmdPushConstants(cmd, pipeline_layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(push), &push);
    };
    // Dispatches of one wave touch disjoint pixels (and lists) and the counters only by
    // atomics, so they need no barriers between them and may overlap on a GPU; the next wave adds
    // further samples to the same pixels, so a barrier comes first. Within a wave, the sky passes
    // come first, then a barrier, then the path tracer's dispatches, each over its list. A
    // timestamp after each dispatch of the path tracer (it ends when the work before it has)
    // measures it for the cap's adaptation.
    std::uint32_t stamp = 1;
    std::uint32_t first_slot = 0;
    for (std::size_t w = 0; w < waves.size(); ++w) {
      if (w > 0) full_memory_barrier(cmd);
      if (*sky != VK_NULL_HANDLE) {
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, *sky);
        for (std::size_t k = 0; k < waves[w].size(); ++k) {
          const Dispatch& d = waves[w][k];
          if (!listed(d)) continue;
          push_for(d, first_slot + static_cast<std::uint32_t>(k));
          vkCmdDispatch(cmd, groups_for(d.rect.width()), groups_for(d.rect.height()), 1);
        }
        full_memory_barrier(cmd);  // the lists, and the indirect dispatches' workgroup counts
        if (timestamps) {
          vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, timestamps.get(), stamp++);
        }
      }
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, *pipeline);
      for (std::size_t k = 0; k < waves[w].size(); ++k) {
        const Dispatch& d = waves[w][k];
        const std::uint32_t slot = first_slot + static_cast<std::uint32_t>(k);
        if (listed(d)) {
          push_for(d, slot);
          vkCmdDispatchIndirect(cmd, lists.buffer.get(), VkDeviceSize(slot) * 4 * sizeof(std::uint32_t));
        } else {
          push_for(d, si::kNoList);
          // The kernel skips the invocations past tile_size in the last, partial workgroups.
          vkCmdDispatch(cmd, groups_for(d.rect.width()), groups_for(d.rect.height()), 1);
        }
        if (timestamps) {
          vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, timestamps.get(), stamp++);
        }
      }
      first_slot += static_cast<std::uint32_t>(waves[w].size());
    }
    full_memory_barrier(cmd);
    const VkBufferCopy region{0, 0, kStatsBytes};
    vkCmdCopyBuffer(cmd, stats.buffer.get(), stats_readback.buffer.get(), 1, &region);
    if (!headers.empty()) {
      const VkBufferCopy list_region{0, 0, headers.size() * sizeof(std::uint32_t)};
      vkCmdCopyBuffer(cmd, lists.buffer.get(), lists_readback.buffer.get(), 1, &list_region);
    }
    full_memory_barrier(cmd);
  });
  const double pass_ms = ms_since(start);
  if (!submitted) return submitted.errors();
  if (cleared) clear_pending = false;

  dispatches += order.size();
  for (const Dispatch* d : order) max_dispatch_samples = std::max(max_dispatch_samples, d->work());
  double sky_ms = 0, path_ms = 0;  // the submission's sky passes and path tracer's dispatches
  if (timestamps) {
    std::vector<std::uint64_t> stamps(stamp_count);
    const VkResult result = vkGetQueryPoolResults(
        vk.vk_device(), timestamps.get(), 0, stamp_count, stamps.size() * sizeof(std::uint64_t),
        stamps.data(), sizeof(std::uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT);
    if (result == VK_SUCCESS) {
      const std::uint32_t bits = vk.timestamp_valid_bits;
      const std::uint64_t mask = bits >= 64 ? ~0ull : (1ull << bits) - 1;
      auto ms_between = [&](std::size_t a, std::size_t b) {
        return static_cast<double>((stamps[b] - stamps[a]) & mask) * vk.timestamp_period_ns * 1e-6;
      };
      gpu_ms += ms_between(0, stamp_count - 1);
      std::vector<std::pair<std::uint64_t, double>> measured;
      for (std::size_t i = 0; i < stamp_ends.size(); ++i) {
        if (stamp_ends[i] < 0) {
          sky_ms += ms_between(i, i + 1);
          continue;
        }
        measured.emplace_back(order[static_cast<std::size_t>(stamp_ends[i])]->work(), ms_between(i, i + 1));
        max_dispatch_ms = std::max(max_dispatch_ms, measured.back().second);
        path_ms += measured.back().second;
      }
      dispatch_cap = adapt_dispatch_cap(dispatch_cap, std::max(options.max_dispatch_samples, kMinDispatchSamples),
                                        options.target_dispatch_ms, measured);
    }
  }
  std::memcpy(counters, stats_readback.mapped, kStatsBytes);
  if (*sky != VK_NULL_HANDLE) {
    // The sky pass took the pixels of each dispatch that it did not list.
    const auto* header = static_cast<const std::uint32_t*>(lists_readback.mapped);
    std::uint64_t listed_pixels = 0, taken = 0;
    for (std::size_t i = 0; i < order.size(); ++i) {
      if (!listed(*order[i])) continue;
      const std::uint64_t pixels = std::uint64_t(order[i]->rect.width()) * order[i]->rect.height();
      listed_pixels += pixels;
      taken += pixels - std::min<std::uint64_t>(pixels, header[4 * i + 3]);
      ++sky_dispatches;
    }
    sky_pixels += taken;
    // The sky pass pays where the path tracer's time it saves, that of the pixels it took (at
    // the cost per pixel of those it left), is more than its own. Without timestamps, where a
    // quarter of the pixels are sky.
    const double left = double(listed_pixels) - double(taken);
    if (timestamps && path_ms + sky_ms > 0) {
      sky_pays = left <= 0 || double(taken) * (path_ms / left) > sky_ms;
    } else {
      sky_pays = listed_pixels > 0 && double(taken) >= 0.25 * double(listed_pixels);
    }
  }
  wall_ms += pass_ms;
  return pass_ms;
}

std::uint32_t Renderer::Internals::tiles_within_budget(std::uint32_t first, std::uint32_t count) const {
  const std::uint32_t total = tile_count();
  std::uint64_t work = 0;
  std::uint32_t last = first;
  while (last < total) {
    const PixelRect r = tile_area(last);
    const std::uint64_t more = std::uint64_t(r.width()) * r.height() * count;
    if (last > first && work + more > submission_budget) break;
    work += more;
    ++last;
  }
  return last;
}

Result<std::uint32_t> Renderer::Internals::run_pass(std::uint32_t first, std::uint32_t count,
                                                    const std::function<bool()>& cancelled,
                                                    double* ms) {
  const std::uint32_t total = tile_count();
  while (first < total) {
    const std::uint32_t last = tiles_within_budget(first, count);
    Result<double> took = submit_tiles(first, last, count);
    if (!took) return took.errors();
    *ms += *took;
    std::uint64_t work = 0;
    for (std::uint32_t t = first; t < last; ++t) {
      const PixelRect r = tile_area(t);
      work += std::uint64_t(r.width()) * r.height() * count;
    }
    // Towards the pass target at the rate just measured: at most 4x larger (one quick submission
    // may be noise on a shared machine), smaller at once.
    const double ideal = *took > 0 ? static_cast<double>(work) * kTargetPassMs / *took
                                   : 4.0 * static_cast<double>(submission_budget);
    submission_budget = static_cast<std::uint64_t>(
        std::clamp(ideal, 1.0, 4.0 * static_cast<double>(submission_budget)));
    first = last;
    if (first < total && cancelled && cancelled()) break;
  }
  return first;
}

Status Renderer::render(std::uint32_t samples, const RenderCallbacks& callbacks) {
  Internals& in = *internals_;
  const std::uint32_t total = in.tile_count();
  if (in.partial_next != 0) {  // finish a pass left half done, so passes stay whole
    double ms = 0;
    Result<std::uint32_t> stopped = in.run_pass(in.partial_next, in.partial_samples, callbacks.cancelled, &ms);
    if (!stopped) return stopped.errors();
    if (*stopped < total) {
      in.partial_next = *stopped;
      return Ok{};
    }
    in.samples_done += in.partial_samples;
    in.partial_next = 0;
  }
  const bool automatic = callbacks.samples_per_pass == 0;
  std::uint32_t per_pass = automatic ? 1 : callbacks.samples_per_pass;
  std::uint32_t done = 0;

  while (done < samples) {
    const std::uint32_t count = std::min(per_pass, samples - done);
    double pass_ms = 0;
    Result<std::uint32_t> stopped = in.run_pass(0, count, callbacks.cancelled, &pass_ms);
    if (!stopped) return stopped.errors();
    if (*stopped < total) {  // cancelled between two submissions of the pass
      in.partial_next = *stopped;
      in.partial_samples = count;
      return Ok{};
    }
    in.samples_done += count;
    done += count;

    if (callbacks.progress) callbacks.progress(done, samples);
    if (callbacks.cancelled && callbacks.cancelled()) break;
    if (automatic) {
      // Grow towards the target (at most 4x a pass, as one fast pass may be noise on a shared
      // machine); shrink at once when a pass ran long.
      const double ideal = pass_ms > 0 ? count * kTargetPassMs / pass_ms : 4.0 * per_pass;
      per_pass = static_cast<std::uint32_t>(
          std::clamp(std::floor(ideal), 1.0, 4.0 * static_cast<double>(per_pass)));
    }
  }
  return Ok{};
}

Result<TileProgress> Renderer::render_tiles(std::uint32_t samples, std::uint32_t max_tiles) {
  Internals& in = *internals_;
  const std::uint32_t total = in.tile_count();
  if (in.partial_next == 0) in.partial_samples = std::max(samples, 1u);
  const std::uint32_t first = in.partial_next;
  const std::uint32_t last = std::min(total, first + std::max(max_tiles, 1u));
  Result<double> ms = in.submit_tiles(first, last, in.partial_samples);
  if (!ms) return ms.errors();
  TileProgress out;
  out.tiles = last - first;
  out.samples = in.partial_samples;
  out.ms = *ms;
  if (last == total) {
    in.samples_done += in.partial_samples;
    in.partial_next = 0;
    out.pass_complete = true;
  } else {
    in.partial_next = last;
  }
  return out;
}

std::uint32_t Renderer::tile_count() const { return internals_->tile_count(); }

Result<ImageRGBA32F> Renderer::read_accumulation() {
  Internals& in = *internals_;
  const VkDeviceSize bytes = VkDeviceSize(in.image.width) * in.image.height * 4 * sizeof(float);
  Result<Buffer> readback = in.vk.create_buffer(bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Host);
  if (!readback) return readback.errors();
  bool cleared = false;
  Status copied = in.vk.submit_and_wait([&](VkCommandBuffer cmd) {
    cleared = in.record_pending_clear(cmd);
    full_memory_barrier(cmd);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {in.image.width, in.image.height, 1};
    // Copying from GENERAL draws one performance warning from the validation layer; a layout
    // transition per readback is not worth it for an image that shaders use in GENERAL.
    vkCmdCopyImageToBuffer(cmd, in.image.image.get(), VK_IMAGE_LAYOUT_GENERAL,
                           readback->buffer.get(), 1, &region);
    full_memory_barrier(cmd);
  });
  if (!copied) return copied.errors();
  if (cleared) in.clear_pending = false;

  ImageRGBA32F out;
  out.width = static_cast<int>(in.image.width);
  out.height = static_cast<int>(in.image.height);
  out.pixels.resize(static_cast<std::size_t>(bytes / sizeof(float)));
  std::memcpy(out.pixels.data(), readback->mapped, bytes);
  return out;
}

Result<ImageRGBA32F> Renderer::read_image() {
  Result<ImageRGBA32F> image = read_accumulation();
  if (!image) return image;
  for (std::size_t i = 0; i < image->pixels.size(); i += 4) {
    float* p = &image->pixels[i];
    const float count = p[3];
    for (int c = 0; c < 3; ++c) p[c] = count > 0 ? p[c] / count : 0.0f;
    p[3] = 1.0f;
  }
  return image;
}

std::uint32_t Renderer::samples_done() const { return internals_->samples_done; }

RenderStats Renderer::stats() const {
  const Internals& in = *internals_;
  RenderStats s;
  s.samples_done = in.samples_done;
  s.gpu_ms = in.gpu_ms;
  s.wall_ms = in.wall_ms;
  s.glslang_ms = in.program.glslang_ms;
  s.pipeline_ms = in.program.pipeline_ms;
  s.first_dispatch_ms = in.program.first_dispatch_ms;
  s.spirv_origin = in.program.spirv_origin;
  s.spirv_cache.compiled = in.cache_stats.compiled;
  s.spirv_cache.from_memory = in.cache_stats.from_memory;
  s.spirv_cache.from_disk = in.cache_stats.from_disk;
  s.spirv_cache.disk_writes = in.cache_stats.disk_writes;
  s.spirv_cache.disk_rejected = in.cache_stats.disk_rejected;
  s.spirv_cache.pipelines_reused = in.cache_stats.pipelines_reused;
  s.dispatches = in.dispatches;
  s.max_dispatch_samples = in.max_dispatch_samples;
  s.max_dispatch_ms = in.max_dispatch_ms;
  s.dispatch_cap = in.dispatch_cap;
  std::copy(std::begin(in.counters), std::end(in.counters), s.counters);
  s.sky_pixels = in.sky_pixels;
  s.sky_dispatches = in.sky_dispatches;
  return s;
}

std::vector<std::string> Renderer::take_warnings() {
  std::vector<std::string> out;
  if (internals_->disk_cache) {
    if (std::optional<std::string> w = internals_->disk_cache->take_warning()) out.push_back(std::move(*w));
  }
  return out;
}

std::size_t Renderer::pipelines_created() const { return internals_->pipelines_created.load(); }
int Renderer::width() const { return static_cast<int>(internals_->image.width); }
int Renderer::height() const { return static_cast<int>(internals_->image.height); }


PreparedProgram::PreparedProgram() = default;
PreparedProgram::~PreparedProgram() = default;
PreparedProgram::PreparedProgram(PreparedProgram&&) noexcept = default;
PreparedProgram& PreparedProgram::operator=(PreparedProgram&&) noexcept = default;
std::uint64_t PreparedProgram::source_hash() const { return internals_ ? internals_->program.key : 0; }
double PreparedProgram::glslang_ms() const { return internals_ ? internals_->program.glslang_ms : 0; }

}  // namespace procsdf::vk
