// The Vulkan side of VulkanContext (private to vk_backend): instance, device, compute queue, and
// the small helpers every other part of the backend builds on: buffers with the right memory,
// storage images, and one-shot command submission. Declaration order of the members is their
// destruction order reversed, and it matters: the validation message store must outlive the
// instance, because the layer still reports while vkDestroyInstance runs.
#pragma once

#include <vulkan/vulkan.h>

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "procsdf/vk/context.h"
#include "vk_handles.h"

namespace procsdf::vk {

// What validation reported; written from the layer's callback, read by the accessors.
struct ValidationMessages {
  mutable std::mutex mutex;
  std::vector<std::string> errors;
  std::vector<std::string> warnings;
};

struct Buffer {
  UniqueBuffer buffer;
  UniqueMemory memory;
  void* mapped = nullptr;  // persistently mapped when the memory is host-visible (and coherent)
  VkDeviceSize size = 0;
};

struct StorageImage {
  UniqueImage image;
  UniqueMemory memory;
  UniqueImageView view;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
};

// Semaphores a submission waits on and signals: how presentation orders itself against the
// swapchain (acquire -> our copy -> present). Empty for every other submission.
struct SubmitSemaphores {
  VkSemaphore wait = VK_NULL_HANDLE;
  VkPipelineStageFlags wait_stage = 0;  // where the commands first need what `wait` guards
  VkSemaphore signal = VK_NULL_HANDLE;
};

enum class MemoryUse {
  // Read and written by shaders. Device-local; also mapped when the device-local memory is
  // host-visible (lavapipe, integrated GPUs, resizable BAR), so uploads skip a staging copy.
  Device,
  // Written or read by the host: host-visible and coherent (cached preferred, for readback).
  Host,
};

struct VulkanContext::Internals {
  ValidationMessages validation_messages;  // first: destroyed last
  UniqueInstance instance;
  UniqueDebugMessenger messenger;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  UniqueDevice device;
  VkQueue queue = VK_NULL_HANDLE;
  std::uint32_t queue_family = 0;
  std::uint32_t timestamp_valid_bits = 0;  // 0: the queue cannot write timestamps
  float timestamp_period_ns = 1.0f;
  VkPhysicalDeviceMemoryProperties memory_properties{};
  DeviceInfo info;
  DeviceLimits limits;
  bool validation = false;

  std::mutex submit_mutex;  // the queue and the command pool need external synchronisation
  UniqueCommandPool command_pool;
  UniqueFence fence;

  VkDevice vk_device() const { return device.get(); }

  Result<Buffer> create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use);
  // Writes bytes at the start of a buffer: memcpy when mapped, else through a staging buffer.
  // Call only when no submitted work uses the buffer (every submission here waits to finish).
  Status write_buffer(Buffer& buffer, const void* data, VkDeviceSize size);
  // A 2D storage image of `format`, usable as transfer source and destination, already in
  // VK_IMAGE_LAYOUT_GENERAL (the layout it keeps for its whole life). A size beyond the device's
  // limits is refused (check_image_fits) before vkCreateImage, where it would be invalid usage.
  Result<StorageImage> create_storage_image(std::uint32_t width, std::uint32_t height,
                                            VkFormat format);
  // Records commands into a fresh primary command buffer, submits it and waits for it.
  Status submit_and_wait(const std::function<void(VkCommandBuffer)>& record,
                         const SubmitSemaphores& semaphores = {});
  // vkQueuePresentKHR on the one queue, under the same lock as submissions (the queue needs
  // external synchronisation). Returns the VkResult, as OUT_OF_DATE/SUBOPTIMAL are not errors.
  VkResult queue_present(const VkPresentInfoKHR& info);
};

// A barrier making every earlier shader or transfer write visible to every later shader or
// transfer access, indirect dispatches' workgroup counts among them. procsdf submissions are
// tiny and few, so one coarse barrier kind is enough.
void full_memory_barrier(VkCommandBuffer cmd);

}  // namespace procsdf::vk
