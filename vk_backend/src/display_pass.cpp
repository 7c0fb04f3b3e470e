// The display kernel's pipeline, descriptors and recording; see display_pass.h.
#include "display_pass.h"

#include <array>
#include <cmath>

#include "kernel_pipeline.h"
#include "procsdf/glsl_templates.h"
#include "procsdf/shader_interface.h"
#include "procsdf/vk/shader_compiler.h"

namespace procsdf::vk {
namespace {

constexpr std::uint32_t kBindingAccumulation = 0;
constexpr std::uint32_t kBindingDisplay = 1;

// Mirrors `DisplayPush` in kernels/display_kernel.glsl.
struct DisplayPush {
  std::int32_t size[2];
  float exposure_scale;
  std::uint32_t tonemap;
  std::uint32_t encode_srgb;
};

}  // namespace

Result<std::unique_ptr<DisplayPass>> DisplayPass::create(VulkanContext::Internals& vk) {
  const char* text = find_glsl_template("kernels/display_kernel.glsl");
  if (text == nullptr) return make_error("internal: the display kernel template is not embedded");
  // The template is a complete kernel without a #version line (the template check supplies one);
  // #line names it, so a glslang error points at the template file.
  CompiledScene kernel;
  kernel.source_name = "kernels/display_kernel.glsl";
  kernel.source = std::string("#version 460\n#extension GL_GOOGLE_cpp_style_line_directive : require\n"
                              "#line 1 \"kernels/display_kernel.glsl\"\n") + text;
  Result<CompileResult> compiled = compile_glsl(kernel);
  if (!compiled) return compiled.errors();

  std::unique_ptr<DisplayPass> pass(new DisplayPass(vk));
  const VkDevice device = vk.vk_device();
  const std::array<LayoutBinding, 2> bindings = {{
      {kBindingAccumulation, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE},
      {kBindingDisplay, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE},
  }};
  Result<KernelLayout> layout = create_compute_layout(device, bindings, sizeof(DisplayPush));
  if (!layout) return layout.errors();
  pass->set_layout_ = std::move(layout->set_layout);
  pass->pipeline_layout_ = std::move(layout->pipeline_layout);
  pass->pool_ = std::move(layout->pool);
  pass->set_ = layout->set;
  const VkPipelineLayout pipeline_layout = pass->pipeline_layout_.get();

  Result<UniquePipeline> pipeline = create_compute_pipeline(device, pipeline_layout, compiled->spirv);
  if (!pipeline) return pipeline.errors();
  pass->pipeline_ = std::move(pipeline.value());
  return pass;
}

Status DisplayPass::prepare(Renderer::Internals& renderer) {
  const StorageImage& source = renderer.image;
  if (!target_.image || target_.width != source.width || target_.height != source.height) {
    Result<StorageImage> target =
        vk_.create_storage_image(source.width, source.height, VK_FORMAT_R8G8B8A8_UNORM);
    if (!target) return target.errors();
    target_ = std::move(target.value());
  }
  // Rewritten every time: the renderer reallocates its image on resize, and this costs nothing.
  const std::array<VkDescriptorImageInfo, 2> images = {{
      {VK_NULL_HANDLE, source.view.get(), VK_IMAGE_LAYOUT_GENERAL},
      {VK_NULL_HANDLE, target_.view.get(), VK_IMAGE_LAYOUT_GENERAL},
  }};
  std::array<VkWriteDescriptorSet, 2> writes{};
  for (std::uint32_t i = 0; i < writes.size(); ++i) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = set_;
    writes[i].dstBinding = i == 0 ? kBindingAccumulation : kBindingDisplay;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    writes[i].pImageInfo = &images[i];
  }
  vkUpdateDescriptorSets(vk_.vk_device(), static_cast<std::uint32_t>(writes.size()), writes.data(),
                         0, nullptr);
  return Ok{};
}

bool DisplayPass::record(VkCommandBuffer cmd, Renderer::Internals& renderer,
                         const OutputSettings& output, bool encode_srgb) {
  // A reset with no pass since (paused, or max samples reached) must show black, not old samples.
  const bool cleared = renderer.record_pending_clear(cmd);
  full_memory_barrier(cmd);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_.get());
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_layout_.get(), 0, 1, &set_,
                          0, nullptr);
  DisplayPush push{};
  push.size[0] = static_cast<std::int32_t>(target_.width);
  push.size[1] = static_cast<std::int32_t>(target_.height);
  // Exactly as encode_srgb8 computes it, so both sides multiply by the same float.
  push.exposure_scale = std::exp2(float(output.exposure));
  push.tonemap = output.tonemap == ToneMap::Filmic ? 1u : 0u;
  push.encode_srgb = encode_srgb ? 1u : 0u;
  vkCmdPushConstants(cmd, pipeline_layout_.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(push), &push);
  const std::uint32_t group = shader_interface::kWorkgroupSize;
  vkCmdDispatch(cmd, (target_.width + group - 1) / group, (target_.height + group - 1) / group, 1);
  full_memory_barrier(cmd);
  return cleared;
}

}  // namespace procsdf::vk
