// The Vulkan instance and the one device procsdf renders on. Choosing the device is where most
// "it doesn't run" reports start, so every choice is explained: an unknown --device lists the
// devices there are, and each rejected device says why. Validation (VK_LAYER_KHRONOS_validation)
// is optional and its messages are collected, not printed, so tests can assert there are none.
//
// This header shows only procsdf types; the Vulkan handles live in VulkanContext::Internals
// (src/context_internals.h), which only vk_backend code sees.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "procsdf/diagnostics.h"

namespace procsdf::vk {

struct DeviceInfo {
  std::uint32_t index = 0;  // position in vkEnumeratePhysicalDevices, what --device accepts
  std::string name;
  std::string type;    // "cpu", "discrete-gpu", "integrated-gpu", "virtual-gpu" or "other"
  std::string driver;  // driver name and info where the device reports them
  std::uint32_t api_version = 0;  // VK_MAKE_API_VERSION-encoded
  bool is_cpu = false;            // lavapipe/llvmpipe and other software rasterisers
};

// What a device can hold, read once when the context is created; image sizes are checked
// against it before anything is allocated.
struct DeviceLimits {
  std::uint32_t max_image_dimension_2d = 0;  // VkPhysicalDeviceLimits::maxImageDimension2D
  std::uint64_t device_memory_bytes = 0;     // the largest device-local memory heap
  std::uint64_t host_visible_bytes = 0;      // the largest heap with host-visible memory (readback)
  bool one_heap = false;  // those two are the same heap (lavapipe, integrated GPUs): both draw on it
  std::uint64_t max_allocation_bytes = 0;    // maxMemoryAllocationSize (Vulkan 1.1); 0: not known
  std::uint64_t max_storage_buffer_range = 0;  // maxStorageBufferRange; 0: not known
};

// Ok when a width x height image of bytes_per_pixel fits `limits`, together with a host-visible
// copy of the same size when `read_back` (reading an image back needs one, and a render that
// could not be read back would be lost at the end); otherwise an error that names the size, the
// limit it breaks and the way out (rendering the image in parts). `what` names the image in the
// message ("accumulation image"). Allocates nothing.
Status check_image_fits(int width, int height, std::uint32_t bytes_per_pixel, const DeviceLimits& limits,
                        const std::string& device_name, const std::string& what, bool read_back = false);

// Every Vulkan device the loader sees. Fails only when there is no Vulkan driver at all.
Result<std::vector<DeviceInfo>> list_vulkan_devices();

struct ContextOptions {
  // "" = automatic (discrete GPU, then integrated, then virtual, then CPU); otherwise a device
  // index ("0") or a case-insensitive substring of the device name. When empty, the environment
  // variable PROCSDF_DEVICE is used in its place.
  std::string device;
  // Enable VK_LAYER_KHRONOS_validation when installed; when it is not, the context is created
  // without it and validation_enabled() says so.
  bool validation = false;
  // Instance extensions a window system needs for its surface (the viewer passes what
  // glfwGetRequiredInstanceExtensions names). Each must be available, or creation fails naming it.
  std::vector<std::string> instance_extensions;
  // Enable VK_KHR_swapchain on the device, and reject devices without it, so a Presenter can show
  // the image in a window. Headless use (render, tests) leaves it off and needs no window system.
  bool presentation = false;
};

class VulkanContext {
 public:
  static Result<std::unique_ptr<VulkanContext>> create(const ContextOptions& options);
  ~VulkanContext();
  VulkanContext(const VulkanContext&) = delete;
  VulkanContext& operator=(const VulkanContext&) = delete;

  const DeviceInfo& device() const;
  const DeviceLimits& limits() const;
  bool validation_enabled() const;
  // Messages of severity ERROR from the validation layer since creation.
  std::size_t validation_error_count() const;
  std::vector<std::string> validation_errors() const;
  // Messages of severity WARNING, performance warnings included (a clean lavapipe run gives one:
  // copying from an image in GENERAL layout). Kept apart so they never count as errors.
  std::vector<std::string> validation_warnings() const;

  // The Vulkan objects and helpers, for vk_backend code only (the type is complete only in
  // src/context_internals.h).
  struct Internals;
  Internals& internals() { return *internals_; }
  const Internals& internals() const { return *internals_; }

 private:
  explicit VulkanContext(std::unique_ptr<Internals> internals);
  std::unique_ptr<Internals> internals_;
};

}  // namespace procsdf::vk
