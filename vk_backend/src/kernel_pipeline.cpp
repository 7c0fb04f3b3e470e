// The shared descriptor/pipeline layout of procsdf kernels and compute pipeline creation.
#include "kernel_pipeline.h"

#include <array>
#include <map>
#include <vector>

#include "procsdf/shader_interface.h"
#include "procsdf/vk/spirv_containment.h"

namespace procsdf::vk {

namespace si = shader_interface;

Result<KernelLayout> create_compute_layout(VkDevice device, std::span<const LayoutBinding> kinds,
                                           std::uint32_t push_bytes) {
  KernelLayout out;
  std::vector<VkDescriptorSetLayoutBinding> bindings(kinds.size());
  std::map<VkDescriptorType, std::uint32_t> per_type;
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    bindings[i].binding = kinds[i].binding;
    bindings[i].descriptorType = kinds[i].type;
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    ++per_type[kinds[i].type];
  }
  VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.bindingCount = static_cast<std::uint32_t>(bindings.size());
  set_info.pBindings = bindings.data();
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  VkResult result = vkCreateDescriptorSetLayout(device, &set_info, nullptr, &set_layout);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateDescriptorSetLayout", result));
  out.set_layout = UniqueDescriptorSetLayout(device, set_layout);

  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
  VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &set_layout;
  layout_info.pushConstantRangeCount = 1;
  layout_info.pPushConstantRanges = &push;
  VkPipelineLayout pipeline_layout = VK_NULL_HANDLE;
  result = vkCreatePipelineLayout(device, &layout_info, nullptr, &pipeline_layout);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreatePipelineLayout", result));
  out.pipeline_layout = UniquePipelineLayout(device, pipeline_layout);

  std::vector<VkDescriptorPoolSize> sizes;
  for (const auto& [type, count] : per_type) sizes.push_back({type, count});
  VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pool_info.maxSets = 1;
  pool_info.poolSizeCount = static_cast<std::uint32_t>(sizes.size());
  pool_info.pPoolSizes = sizes.data();
  VkDescriptorPool pool = VK_NULL_HANDLE;
  result = vkCreateDescriptorPool(device, &pool_info, nullptr, &pool);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateDescriptorPool", result));
  out.pool = UniqueDescriptorPool(device, pool);

  VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  alloc.descriptorPool = pool;
  alloc.descriptorSetCount = 1;
  alloc.pSetLayouts = &set_layout;
  result = vkAllocateDescriptorSets(device, &alloc, &out.set);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkAllocateDescriptorSets", result));
  return out;
}

Result<KernelLayout> create_kernel_layout(VkDevice device) {
  const std::array<LayoutBinding, 6> kinds = {{
      {si::kBindingAccumulation, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE},
      {si::kBindingParams, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
      {si::kBindingStats, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
      {si::kBindingProbe, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
      {si::kBindingParamTexels, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER},
      {si::kBindingLists, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
  }};
  return create_compute_layout(device, kinds, sizeof(si::PushConstants));
}

void write_kernel_bindings(VkDevice device, VkDescriptorSet set, const KernelBindings& b) {
  VkDescriptorImageInfo image{VK_NULL_HANDLE, b.accumulation, VK_IMAGE_LAYOUT_GENERAL};
  const std::array<VkDescriptorBufferInfo, 4> buffers = {{
      {b.params, 0, b.params_size},
      {b.stats, 0, b.stats_size},
      {b.probe, 0, b.probe_size},
      {b.lists, 0, b.lists_size},
  }};
  const std::array<std::uint32_t, 4> buffer_bindings = {si::kBindingParams, si::kBindingStats,
                                                        si::kBindingProbe, si::kBindingLists};
  std::array<VkWriteDescriptorSet, 6> writes{};
  writes[0] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  writes[0].dstSet = set;
  writes[0].dstBinding = si::kBindingAccumulation;
  writes[0].descriptorCount = 1;
  writes[0].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
  writes[0].pImageInfo = &image;
  for (std::size_t i = 0; i < buffers.size(); ++i) {
    VkWriteDescriptorSet& w = writes[i + 1];
    w = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = set;
    w.dstBinding = buffer_bindings[i];
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w.pBufferInfo = &buffers[i];
  }
  VkWriteDescriptorSet& texels = writes[buffers.size() + 1];
  texels = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  texels.dstSet = set;
  texels.dstBinding = si::kBindingParamTexels;
  texels.descriptorCount = 1;
  texels.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
  texels.pTexelBufferView = &b.params_texels;
  vkUpdateDescriptorSets(device, static_cast<std::uint32_t>(writes.size()), writes.data(), 0,
                         nullptr);
}

Result<ParamBuffer> create_param_buffer(VulkanContext::Internals& vk, VkDeviceSize bytes) {
  // A power of two, always: llvmpipe compiles a kernel for whether each bound resource's size is
  // a power of two, a texel buffer's too. The generic program's block changes length with the
  // structure, and a warm-up with a block of the other kind left the first real dispatch to
  // compile the kernel again (seconds, in the viewer, where a structural edit should cost
  // nothing; docs/PERFORMANCE.md).
  VkDeviceSize size = 16;
  while (size < bytes) size *= 2;
  // Bound whole as a storage buffer: past the device's range the descriptor would be invalid.
  if (vk.limits.max_storage_buffer_range > 0 && size > vk.limits.max_storage_buffer_range)
    return make_error("the scene's parameter block takes " + std::to_string(size) + " bytes (" + std::to_string(bytes) +
                      " rounded up to a power of two); " + vk.info.name + " binds at most " +
                      std::to_string(vk.limits.max_storage_buffer_range) +
                      " in one storage buffer (maxStorageBufferRange)");
  Result<Buffer> buffer = vk.create_buffer(
      size, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
      MemoryUse::Device);
  if (!buffer) return buffer.errors();
  VkBufferViewCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  info.buffer = buffer->buffer.get();
  info.format = VK_FORMAT_R32G32B32A32_UINT;
  info.offset = 0;
  info.range = size;
  VkBufferView view = VK_NULL_HANDLE;
  const VkResult result = vkCreateBufferView(vk.vk_device(), &info, nullptr, &view);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateBufferView", result));
  return ParamBuffer{std::move(buffer.value()), UniqueBufferView(vk.vk_device(), view)};
}

void bind_params(KernelBindings& bindings, const ParamBuffer& params) {
  bindings.params = params.buffer.buffer.get();
  bindings.params_size = params.buffer.size;
  bindings.params_texels = params.texels.get();
}

Result<UniquePipeline> create_compute_pipeline(VkDevice device, VkPipelineLayout layout,
                                               const std::vector<std::uint32_t>& spirv,
                                               const VkSpecializationInfo* specialization) {
  // The last gate before the driver, for modules that skip check_reflection (the display pass).
  if (Status contained = check_spirv_containment(spirv); !contained) return contained.errors();
  VkShaderModuleCreateInfo module_info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  module_info.codeSize = spirv.size() * sizeof(std::uint32_t);
  module_info.pCode = spirv.data();
  VkShaderModule module = VK_NULL_HANDLE;
  VkResult result = vkCreateShaderModule(device, &module_info, nullptr, &module);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateShaderModule", result));
  // The module is only needed while the pipeline is created.
  UniqueShaderModule owned_module(device, module);

  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = specialization;
  info.layout = layout;
  VkPipeline pipeline = VK_NULL_HANDLE;
  result = vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateComputePipelines", result));
  return UniquePipeline(device, pipeline);
}

}  // namespace procsdf::vk
