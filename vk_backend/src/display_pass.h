// The display conversion (private to vk_backend): glsl_templates/kernels/display_kernel.glsl run
// over a renderer's accumulation image into an rgba8 image of the same size, ready to be blitted
// into a swapchain image (Presenter) or read back (render_display_pixels). One place records it,
// so the window and the headless check of the window's pixels cannot drift apart.
#pragma once

#include <vulkan/vulkan.h>

#include <memory>

#include "context_internals.h"
#include "procsdf/image.h"
#include "renderer_internals.h"

namespace procsdf::vk {

class DisplayPass {
 public:
  // Compiles the display kernel and builds its pipeline and descriptor set.
  static Result<std::unique_ptr<DisplayPass>> create(VulkanContext::Internals& vk);

  // Points the kernel at `renderer`'s accumulation image and makes the rgba8 target its size.
  // Only when no submitted work uses either (every procsdf submission is waited for).
  Status prepare(Renderer::Internals& renderer);

  // Records the renderer's pending clear (if any), then the conversion, then a barrier that makes
  // the target readable by transfers. Returns whether it recorded the clear: the caller must then
  // mark it done once the submission succeeded (renderer.clear_pending = false).
  // `encode_srgb` false: the destination encodes sRGB on write (an _SRGB swapchain), so the kernel
  // stops after exposure and tone mapping.
  bool record(VkCommandBuffer cmd, Renderer::Internals& renderer, const OutputSettings& output,
              bool encode_srgb);

  // The rgba8 result, GENERAL layout for its whole life (like every procsdf storage image).
  const StorageImage& target() const { return target_; }

 private:
  explicit DisplayPass(VulkanContext::Internals& vk) : vk_(vk) {}

  VulkanContext::Internals& vk_;
  UniqueDescriptorSetLayout set_layout_;
  UniquePipelineLayout pipeline_layout_;
  UniqueDescriptorPool pool_;
  VkDescriptorSet set_ = VK_NULL_HANDLE;  // freed with the pool
  UniquePipeline pipeline_;
  StorageImage target_;
};

}  // namespace procsdf::vk
