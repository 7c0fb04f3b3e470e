// What the render and probe kernels share (private to vk_backend): the one descriptor set layout
// and pipeline layout of shader_interface (bindings 0-5 of set 0, its push constants),
// a descriptor set for them, and compute pipeline creation from checked SPIR-V.
#pragma once

#include <span>

#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

#include "context_internals.h"
#include "procsdf/diagnostics.h"

namespace procsdf::vk {

struct KernelLayout {
  UniqueDescriptorSetLayout set_layout;
  UniquePipelineLayout pipeline_layout;
  UniqueDescriptorPool pool;
  VkDescriptorSet set = VK_NULL_HANDLE;  // freed with the pool
};

// One binding of a compute layout's descriptor set.
struct LayoutBinding {
  std::uint32_t binding;
  VkDescriptorType type;
};

// A pipeline layout with one descriptor set of these bindings (compute stage) and a push
// constant range of push_bytes, and that set allocated from a pool of its own.
Result<KernelLayout> create_compute_layout(VkDevice device, std::span<const LayoutBinding> bindings,
                                           std::uint32_t push_bytes);

// The layout of procsdf kernels: the bindings and push constants of shader_interface.h.
Result<KernelLayout> create_kernel_layout(VkDevice device);

// The resources bound at each shader_interface binding.
struct KernelBindings {
  VkImageView accumulation = VK_NULL_HANDLE;
  VkBuffer params = VK_NULL_HANDLE;
  VkDeviceSize params_size = 0;
  VkBufferView params_texels = VK_NULL_HANDLE;  // the texel view of `params` (ParamBuffer)
  VkBuffer stats = VK_NULL_HANDLE;
  VkDeviceSize stats_size = 0;
  VkBuffer probe = VK_NULL_HANDLE;
  VkDeviceSize probe_size = 0;
  VkBuffer lists = VK_NULL_HANDLE;  // the sky pass's pixel lists (a probe kernel never reads them)
  VkDeviceSize lists_size = 0;
};

// A parameter buffer (device memory) and its rgba32ui texel view, which the kernels read it by
// (shader_interface::kBindingParamTexels). The buffer is also usable as a storage buffer.
struct ParamBuffer {
  Buffer buffer;
  UniqueBufferView texels;
};
// One of at least `bytes`: the next power of two from 16 (see kernel_pipeline.cpp).
Result<ParamBuffer> create_param_buffer(VulkanContext::Internals& vk, VkDeviceSize bytes);
// Binds `params` (the buffer and its texel view) in `bindings`.
void bind_params(KernelBindings& bindings, const ParamBuffer& params);

// Points every binding of `set` at `bindings`. Only when no submitted work uses the set.
void write_kernel_bindings(VkDevice device, VkDescriptorSet set, const KernelBindings& bindings);

// A compute pipeline for SPIR-V that check_reflection has accepted (and check_spirv_containment, which it runs again), with `specialization` (may
// be null) for its specialization constants.
Result<UniquePipeline> create_compute_pipeline(VkDevice device, VkPipelineLayout layout,
                                               const std::vector<std::uint32_t>& spirv,
                                               const VkSpecializationInfo* specialization = nullptr);

}  // namespace procsdf::vk
