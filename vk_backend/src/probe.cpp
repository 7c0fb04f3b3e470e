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

Result<std::vector<std::array<float, 4>>> run_buffer_kernel(VulkanContext& context,
                                                            const CompiledScene& kernel,
                                                            std::vector<std::array<float, 4>> buffer,
                                                            std::uint32_t invocations,
                                                            std::uint32_t view,
                                                            std::uint32_t* loop_limited) {
  if (kernel.kind == KernelKind::Render) {
    return make_error("run_buffer_kernel needs a probe or material-test kernel; this is a render kernel",
                      kernel.source_name);
  }
  if (kernel.params.size() != kernel.layout.size_bytes()) {
    return make_error("parameter block is " + std::to_string(kernel.params.size()) +
                          " bytes; its layout says " + std::to_string(kernel.layout.size_bytes()),
                      kernel.source_name);
  }
  Result<CompileResult> compiled = compile_glsl(kernel);
  if (!compiled) return compiled.errors();
  if (Status s = check_reflection(compiled->spirv, kernel); !s) return s.errors();
  if (buffer.empty() || invocations == 0) return buffer;

  VulkanContext::Internals& vk = context.internals();
  Result<KernelLayout> layout = create_kernel_layout(vk.vk_device());
  if (!layout) return layout.errors();
  Result<UniquePipeline> pipeline =
      create_compute_pipeline(vk.vk_device(), layout->pipeline_layout.get(), compiled->spirv);
  if (!pipeline) return pipeline.errors();

  // Every binding must be valid, so the kernel gets a 1x1 image and counters it does not read back.
  Result<StorageImage> image = vk.create_storage_image(1, 1, VK_FORMAT_R32G32B32A32_SFLOAT);
  if (!image) return image.errors();
  const VkDeviceSize stats_bytes = si::kCounterCount * sizeof(std::uint32_t);
  // Host-visible, read back for its loop-limit count; zeroed by a fill, hence TRANSFER_DST.
  Result<Buffer> stats = vk.create_buffer(stats_bytes,
                                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                          MemoryUse::Host);
  if (!stats) return stats.errors();
  const VkDeviceSize params_bytes = std::max<VkDeviceSize>(kernel.layout.size_bytes(), 16);
  Result<ParamBuffer> params = create_param_buffer(vk, params_bytes);
  if (!params) return params.errors();
  if (Status s = vk.write_buffer(params->buffer, kernel.params.data(), kernel.params.size()); !s) {
    return s.errors();
  }
  // Data goes in and comes out through the same host-visible buffer: these kernels move little,
  // so reading it over the bus on a discrete GPU costs less than two staging copies.
  const VkDeviceSize buffer_bytes = buffer.size() * sizeof(buffer[0]);
  Result<Buffer> probe = vk.create_buffer(buffer_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                          MemoryUse::Host);
  if (!probe) return probe.errors();
  std::memcpy(probe->mapped, buffer.data(), buffer_bytes);

  KernelBindings bindings;
  bindings.accumulation = image->view.get();
  bind_params(bindings, *params);
  bindings.stats = stats->buffer.get();
  bindings.stats_size = stats->size;
  bindings.probe = probe->buffer.get();
  bindings.probe_size = probe->size;
  bindings.lists = probe->buffer.get();  // a stand-in: probe kernels have no pixel lists
  bindings.lists_size = probe->size;
  write_kernel_bindings(vk.vk_device(), layout->set, bindings);

  constexpr std::uint32_t kInvocationsPerGroup = si::kWorkgroupSize * si::kWorkgroupSize;
  Status ran = vk.submit_and_wait([&](VkCommandBuffer cmd) {
    vkCmdFillBuffer(cmd, stats->buffer.get(), 0, VK_WHOLE_SIZE, 0);
    full_memory_barrier(cmd);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline->get());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout->pipeline_layout.get(), 0,
                            1, &layout->set, 0, nullptr);
    si::PushConstants push{};
    push.tile_size[0] = static_cast<std::int32_t>(invocations);
    push.tile_size[1] = 1;
    push.image_size[0] = static_cast<std::int32_t>(invocations);
    push.image_size[1] = 1;
    push.probe_count = invocations;
    push.view = view;
    vkCmdPushConstants(cmd, layout->pipeline_layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                       sizeof(push), &push);
    vkCmdDispatch(cmd, (invocations + kInvocationsPerGroup - 1) / kInvocationsPerGroup, 1, 1);
    full_memory_barrier(cmd);
  });
  if (!ran) return ran.errors();
  std::memcpy(buffer.data(), probe->mapped, buffer_bytes);
  if (loop_limited) {
    std::uint32_t counters[si::kCounterCount];
    std::memcpy(counters, stats->mapped, sizeof counters);
    *loop_limited = counters[si::kCounterLoopLimited];
  }
  return buffer;
}

Result<std::vector<float>> probe_distances(VulkanContext& context, const CompiledScene& probe_kernel,
                                           const std::vector<std::array<float, 3>>& points,
                                           std::uint32_t* loop_limited) {
  if (probe_kernel.kind != KernelKind::Probe) {
    return make_error("probe_distances needs a probe kernel; this is a render kernel",
                      probe_kernel.source_name);
  }
  std::vector<std::array<float, 4>> buffer(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    buffer[i] = {points[i][0], points[i][1], points[i][2], 0.0f};
  std::uint32_t cut = 0;
  auto out = run_buffer_kernel(context, probe_kernel, std::move(buffer),
                               static_cast<std::uint32_t>(points.size()), 0, &cut);
  if (!out) return out.errors();
  if (loop_limited) {
    *loop_limited = cut;
  } else if (cut > 0) {
    return make_error("the device's loop limit cut " + std::to_string(cut) + " of " + std::to_string(points.size()) +
                          " probes short: their distances are wrong (docs/RENDERING.md, \"lavapipe's loop limit\")",
                      probe_kernel.source_name);
  }
  std::vector<float> distances(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) distances[i] = (*out)[i][3];
  return distances;
}

ProbeFunction field_check_probe(VulkanContext& context) {
  return [&context](const CompiledScene& kernel, const std::vector<std::array<float, 3>>& points) -> Result<ProbeResult> {
    ProbeResult out;
    Result<std::vector<float>> distances = probe_distances(context, kernel, points, &out.loop_limited);
    if (!distances) return distances.errors();
    out.distances = std::move(*distances);
    return out;
  };
}

}  // namespace procsdf::vk
