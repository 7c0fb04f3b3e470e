// Distance probes: a one-off compute pipeline that evaluates a probe kernel at a list of points.
#include "procsdf/vk/probe.h"

#include <algorithm>
#include <cstring>

#include "context_internals.h"
#include "kernel_pipeline.h"
#include "procsdf/shader_interface.h"
#include "procsdf/vk/shader_compiler.h"

namespace procsdf::vk {

namespace si = shader_interface;

Result<std::vector<float>> probe_distances(VulkanContext& context, const CompiledScene& probe_kernel,
                                           const std::vector<std::array<float, 3>>& points) {
  if (probe_kernel.kind != KernelKind::Probe) {
    return make_error("probe_distances needs a probe kernel; this is a render kernel",
                      probe_kernel.source_name);
  }
  if (probe_kernel.params.size() != probe_kernel.layout.size_bytes()) {
    return make_error("parameter block is " + std::to_string(probe_kernel.params.size()) +
                          " bytes; its layout says " +
                          std::to_string(probe_kernel.layout.size_bytes()),
                      probe_kernel.source_name);
  }
  Result<CompileResult> compiled = compile_glsl(probe_kernel);
  if (!compiled) return compiled.errors();
  if (Status s = check_reflection(compiled->spirv, probe_kernel); !s) return s.errors();
  if (points.empty()) return std::vector<float>{};

  VulkanContext::Internals& vk = context.internals();
  Result<KernelLayout> layout = create_kernel_layout(vk.vk_device());
  if (!layout) return layout.errors();
  Result<UniquePipeline> pipeline =
      create_compute_pipeline(vk.vk_device(), layout->pipeline_layout.get(), compiled->spirv);
  if (!pipeline) return pipeline.errors();

  // Every binding must be valid, so the probe gets a 1x1 image and counters it does not read back.
  Result<StorageImage> image = vk.create_storage_image(1, 1, VK_FORMAT_R32G32B32A32_SFLOAT);
  if (!image) return image.errors();
  const VkDeviceSize stats_bytes = si::kCounterCount * sizeof(std::uint32_t);
  Result<Buffer> stats = vk.create_buffer(stats_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                          MemoryUse::Device);
  if (!stats) return stats.errors();
  const VkDeviceSize params_bytes = std::max<VkDeviceSize>(probe_kernel.layout.size_bytes(), 16);
  Result<Buffer> params =
      vk.create_buffer(params_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryUse::Device);
  if (!params) return params.errors();
  if (Status s = vk.write_buffer(*params, probe_kernel.params.data(), probe_kernel.params.size()); !s) {
    return s.errors();
  }
  // Points go in and distances come out through the same host-visible buffer: probes are few,
  // so reading it over the bus on a discrete GPU costs less than two staging copies.
  const VkDeviceSize points_bytes = points.size() * 4 * sizeof(float);
  Result<Buffer> probe = vk.create_buffer(points_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                          MemoryUse::Host);
  if (!probe) return probe.errors();
  std::vector<float> packed(points.size() * 4, 0.0f);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::memcpy(&packed[i * 4], points[i].data(), 3 * sizeof(float));
  }
  std::memcpy(probe->mapped, packed.data(), points_bytes);

  KernelBindings bindings;
  bindings.accumulation = image->view.get();
  bindings.params = params->buffer.get();
  bindings.params_size = params->size;
  bindings.stats = stats->buffer.get();
  bindings.stats_size = stats->size;
  bindings.probe = probe->buffer.get();
  bindings.probe_size = probe->size;
  write_kernel_bindings(vk.vk_device(), layout->set, bindings);

  const auto count = static_cast<std::uint32_t>(points.size());
  constexpr std::uint32_t kInvocationsPerGroup = si::kWorkgroupSize * si::kWorkgroupSize;
  Status ran = vk.submit_and_wait([&](VkCommandBuffer cmd) {
    vkCmdFillBuffer(cmd, stats->buffer.get(), 0, VK_WHOLE_SIZE, 0);
    full_memory_barrier(cmd);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline->get());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout->pipeline_layout.get(), 0,
                            1, &layout->set, 0, nullptr);
    si::PushConstants push{};
    push.tile_size[0] = static_cast<std::int32_t>(count);
    push.tile_size[1] = 1;
    push.image_size[0] = static_cast<std::int32_t>(count);
    push.image_size[1] = 1;
    push.probe_count = count;
    vkCmdPushConstants(cmd, layout->pipeline_layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                       sizeof(push), &push);
    vkCmdDispatch(cmd, (count + kInvocationsPerGroup - 1) / kInvocationsPerGroup, 1, 1);
    full_memory_barrier(cmd);
  });
  if (!ran) return ran.errors();

  std::memcpy(packed.data(), probe->mapped, points_bytes);
  std::vector<float> distances(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) distances[i] = packed[i * 4 + 3];
  return distances;
}

}  // namespace procsdf::vk
