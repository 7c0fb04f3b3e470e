// Owners for Vulkan handles (private to vk_backend). Every handle the backend creates lives in one
// of these move-only wrappers, so an early return on an error path never leaks and destruction
// order is the order of member declaration, reversed. Also vk_status(): VkResult -> readable text.
#pragma once

#include <vulkan/vulkan.h>

#include <string>
#include <utility>

namespace procsdf::vk {

// Owns a handle created from a VkDevice and destroyed by `Destroy(device, handle, nullptr)`.
// Nearly every Vulkan object has that destroy signature, so one template covers them all.
template <class Handle, void (*Destroy)(VkDevice, Handle, const VkAllocationCallbacks*)>
class DeviceHandle {
 public:
  DeviceHandle() = default;
  DeviceHandle(VkDevice device, Handle handle) : device_(device), handle_(handle) {}
  DeviceHandle(const DeviceHandle&) = delete;
  DeviceHandle& operator=(const DeviceHandle&) = delete;
  DeviceHandle(DeviceHandle&& other) noexcept
      : device_(other.device_), handle_(std::exchange(other.handle_, VK_NULL_HANDLE)) {}
  DeviceHandle& operator=(DeviceHandle&& other) noexcept {
    if (this != &other) {
      reset();
      device_ = other.device_;
      handle_ = std::exchange(other.handle_, VK_NULL_HANDLE);
    }
    return *this;
  }
  ~DeviceHandle() { reset(); }

  void reset() {
    if (handle_ != VK_NULL_HANDLE) Destroy(device_, handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }
  Handle get() const { return handle_; }
  explicit operator bool() const { return handle_ != VK_NULL_HANDLE; }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  Handle handle_ = VK_NULL_HANDLE;
};

using UniqueBuffer = DeviceHandle<VkBuffer, vkDestroyBuffer>;
using UniqueMemory = DeviceHandle<VkDeviceMemory, vkFreeMemory>;  // unmaps implicitly when freed
using UniqueImage = DeviceHandle<VkImage, vkDestroyImage>;
using UniqueImageView = DeviceHandle<VkImageView, vkDestroyImageView>;
using UniqueBufferView = DeviceHandle<VkBufferView, vkDestroyBufferView>;
using UniqueShaderModule = DeviceHandle<VkShaderModule, vkDestroyShaderModule>;
using UniquePipeline = DeviceHandle<VkPipeline, vkDestroyPipeline>;
using UniquePipelineLayout = DeviceHandle<VkPipelineLayout, vkDestroyPipelineLayout>;
using UniqueDescriptorSetLayout = DeviceHandle<VkDescriptorSetLayout, vkDestroyDescriptorSetLayout>;
using UniqueDescriptorPool = DeviceHandle<VkDescriptorPool, vkDestroyDescriptorPool>;  // frees its sets
using UniqueCommandPool = DeviceHandle<VkCommandPool, vkDestroyCommandPool>;  // frees its buffers
using UniqueQueryPool = DeviceHandle<VkQueryPool, vkDestroyQueryPool>;
using UniqueFence = DeviceHandle<VkFence, vkDestroyFence>;
using UniqueSemaphore = DeviceHandle<VkSemaphore, vkDestroySemaphore>;
using UniqueSwapchain = DeviceHandle<VkSwapchainKHR, vkDestroySwapchainKHR>;  // frees its images

// The instance and device are the roots and have their own destroy signatures.
class UniqueInstance {
 public:
  UniqueInstance() = default;
  explicit UniqueInstance(VkInstance instance) : instance_(instance) {}
  UniqueInstance(const UniqueInstance&) = delete;
  UniqueInstance& operator=(const UniqueInstance&) = delete;
  UniqueInstance(UniqueInstance&& o) noexcept : instance_(std::exchange(o.instance_, VK_NULL_HANDLE)) {}
  UniqueInstance& operator=(UniqueInstance&& o) noexcept {
    if (this != &o) {
      reset();
      instance_ = std::exchange(o.instance_, VK_NULL_HANDLE);
    }
    return *this;
  }
  ~UniqueInstance() { reset(); }
  void reset() {
    if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
    instance_ = VK_NULL_HANDLE;
  }
  VkInstance get() const { return instance_; }

 private:
  VkInstance instance_ = VK_NULL_HANDLE;
};

class UniqueDevice {
 public:
  UniqueDevice() = default;
  explicit UniqueDevice(VkDevice device) : device_(device) {}
  UniqueDevice(const UniqueDevice&) = delete;
  UniqueDevice& operator=(const UniqueDevice&) = delete;
  UniqueDevice(UniqueDevice&& o) noexcept : device_(std::exchange(o.device_, VK_NULL_HANDLE)) {}
  UniqueDevice& operator=(UniqueDevice&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    }
    return *this;
  }
  ~UniqueDevice() { reset(); }
  void reset() {
    if (device_ != VK_NULL_HANDLE) {
      // Destroying a device with work in flight is undefined; wait so an error path is safe.
      vkDeviceWaitIdle(device_);
      vkDestroyDevice(device_, nullptr);
    }
    device_ = VK_NULL_HANDLE;
  }
  VkDevice get() const { return device_; }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
};

// A window surface belongs to the instance, not the device.
class UniqueSurface {
 public:
  UniqueSurface() = default;
  UniqueSurface(VkInstance instance, VkSurfaceKHR surface) : instance_(instance), surface_(surface) {}
  UniqueSurface(const UniqueSurface&) = delete;
  UniqueSurface& operator=(const UniqueSurface&) = delete;
  UniqueSurface(UniqueSurface&& o) noexcept
      : instance_(o.instance_), surface_(std::exchange(o.surface_, VK_NULL_HANDLE)) {}
  UniqueSurface& operator=(UniqueSurface&& o) noexcept {
    if (this != &o) {
      reset();
      instance_ = o.instance_;
      surface_ = std::exchange(o.surface_, VK_NULL_HANDLE);
    }
    return *this;
  }
  ~UniqueSurface() { reset(); }
  void reset() {
    if (surface_ != VK_NULL_HANDLE) vkDestroySurfaceKHR(instance_, surface_, nullptr);
    surface_ = VK_NULL_HANDLE;
  }
  VkSurfaceKHR get() const { return surface_; }

 private:
  VkInstance instance_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
};

// The debug messenger is an instance-level extension object whose destroy function must be
// looked up at run time (it is not exported by the loader).
class UniqueDebugMessenger {
 public:
  UniqueDebugMessenger() = default;
  UniqueDebugMessenger(VkInstance instance, VkDebugUtilsMessengerEXT messenger,
                       PFN_vkDestroyDebugUtilsMessengerEXT destroy)
      : instance_(instance), messenger_(messenger), destroy_(destroy) {}
  UniqueDebugMessenger(const UniqueDebugMessenger&) = delete;
  UniqueDebugMessenger& operator=(const UniqueDebugMessenger&) = delete;
  UniqueDebugMessenger(UniqueDebugMessenger&& o) noexcept
      : instance_(o.instance_), messenger_(std::exchange(o.messenger_, VK_NULL_HANDLE)),
        destroy_(o.destroy_) {}
  UniqueDebugMessenger& operator=(UniqueDebugMessenger&& o) noexcept {
    if (this != &o) {
      reset();
      instance_ = o.instance_;
      messenger_ = std::exchange(o.messenger_, VK_NULL_HANDLE);
      destroy_ = o.destroy_;
    }
    return *this;
  }
  ~UniqueDebugMessenger() { reset(); }
  void reset() {
    if (messenger_ != VK_NULL_HANDLE && destroy_ != nullptr) destroy_(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }

 private:
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  PFN_vkDestroyDebugUtilsMessengerEXT destroy_ = nullptr;
};

// "VK_ERROR_OUT_OF_DEVICE_MEMORY" and the like, for error messages.
const char* vk_result_name(VkResult result);

// "<what> failed: VK_ERROR_..." for a failed call.
inline std::string vk_failure(const std::string& what, VkResult result) {
  return what + " failed: " + vk_result_name(result);
}

}  // namespace procsdf::vk
