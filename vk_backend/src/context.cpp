// Instance creation, device choice with reasons, the compute queue, validation message capture,
// and the buffer/image/submission helpers of VulkanContext::Internals.
#include <vulkan/vulkan.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "context_internals.h"
#include "procsdf/vk/context.h"

namespace procsdf::vk {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr std::uint32_t kRequiredApi = VK_API_VERSION_1_1;

std::string device_type_name(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete-gpu";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated-gpu";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual-gpu";
    default: return "other";
  }
}

// Lower is better for the automatic choice.
int automatic_rank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

std::string version_text(std::uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool instance_layer_available(const char* name) {
  std::uint32_t count = 0;
  vkEnumerateInstanceLayerProperties(&count, nullptr);
  std::vector<VkLayerProperties> layers(count);
  vkEnumerateInstanceLayerProperties(&count, layers.data());
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

bool instance_extension_available(const char* name, const char* layer = nullptr) {
  std::uint32_t count = 0;
  vkEnumerateInstanceExtensionProperties(layer, &count, nullptr);
  std::vector<VkExtensionProperties> extensions(count);
  vkEnumerateInstanceExtensionProperties(layer, &count, extensions.data());
  return std::any_of(extensions.begin(), extensions.end(), [&](const VkExtensionProperties& e) {
    return std::strcmp(e.extensionName, name) == 0;
  });
}

bool device_extension_available(VkPhysicalDevice device, const char* name) {
  std::uint32_t count = 0;
  vkEnumerateDeviceExtensionProperties(device, nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> extensions(count);
  vkEnumerateDeviceExtensionProperties(device, nullptr, &count, extensions.data());
  return std::any_of(extensions.begin(), extensions.end(), [&](const VkExtensionProperties& e) {
    return std::strcmp(e.extensionName, name) == 0;
  });
}

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT /*types*/,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* store = static_cast<ValidationMessages*>(user);
  std::string text;
  if (data->pMessageIdName != nullptr) text = std::string(data->pMessageIdName) + ": ";
  if (data->pMessage != nullptr) text += data->pMessage;
  std::lock_guard lock(store->mutex);
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
    store->errors.push_back(std::move(text));
  } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    store->warnings.push_back(std::move(text));
  }
  return VK_FALSE;  // never abort the call that triggered the message
}

VkDebugUtilsMessengerCreateInfoEXT messenger_info(ValidationMessages* store) {
  VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  info.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = on_validation_message;
  info.pUserData = store;
  return info;
}

// Creates the instance with `wanted_extensions` (each must exist); with `store`, also enables
// validation if the layer is installed and reports whether it did through `validation_on`.
Result<UniqueInstance> create_instance(ValidationMessages* store, bool* validation_on,
                                       const std::vector<std::string>& wanted_extensions = {}) {
  std::uint32_t loader_version = VK_API_VERSION_1_0;
  vkEnumerateInstanceVersion(&loader_version);
  if (loader_version < kRequiredApi) {
    return make_error("the Vulkan loader supports Vulkan " + version_text(loader_version) +
                      "; procsdf needs 1.1");
  }

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "procsdf";
  app.pEngineName = "procsdf";
  app.apiVersion = kRequiredApi;

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  // Lists devices that only conform to the portability subset (MoltenVK) too.
  if (instance_extension_available(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME)) {
    extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    info.flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  }
  for (const std::string& name : wanted_extensions) {
    if (!instance_extension_available(name.c_str())) {
      return make_error("the Vulkan instance lacks the extension " + name +
                        ", which showing a window needs");
    }
    extensions.push_back(name.c_str());
  }
  VkDebugUtilsMessengerCreateInfoEXT debug_info{};
  if (store != nullptr && instance_layer_available(kValidationLayer) &&
      (instance_extension_available(VK_EXT_DEBUG_UTILS_EXTENSION_NAME) ||
       instance_extension_available(VK_EXT_DEBUG_UTILS_EXTENSION_NAME, kValidationLayer))) {
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    // Chained here, the messenger also covers vkCreateInstance and vkDestroyInstance.
    debug_info = messenger_info(store);
    info.pNext = &debug_info;
    *validation_on = true;
  }
  info.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();

  VkInstance instance = VK_NULL_HANDLE;
  VkResult result = vkCreateInstance(&info, nullptr, &instance);
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER) {
    return make_error("no Vulkan driver found; install mesa-vulkan-drivers");
  }
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateInstance", result));
  return UniqueInstance(instance);
}

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  std::uint32_t count = 0;
  vkEnumeratePhysicalDevices(instance, &count, nullptr);
  std::vector<VkPhysicalDevice> devices(count);
  vkEnumeratePhysicalDevices(instance, &count, devices.data());
  devices.resize(count);
  return devices;
}

DeviceInfo describe(VkPhysicalDevice device, std::uint32_t index) {
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(device, &props);
  DeviceInfo info;
  info.index = index;
  info.name = props.deviceName;
  info.type = device_type_name(props.deviceType);
  info.api_version = props.apiVersion;
  info.is_cpu = props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
  // Driver name and info are core in 1.2 and an extension before; ask only where known.
  if (props.apiVersion >= VK_API_VERSION_1_2 ||
      device_extension_available(device, VK_KHR_DRIVER_PROPERTIES_EXTENSION_NAME)) {
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    props2.pNext = &driver;
    vkGetPhysicalDeviceProperties2(device, &props2);
    info.driver = driver.driverName;
    if (driver.driverInfo[0] != '\0') info.driver += std::string(" ") + driver.driverInfo;
  }
  if (info.driver.empty()) info.driver = "driver version " + std::to_string(props.driverVersion);
  return info;
}

// The queue family to use: compute is required; a family that also does graphics is preferred,
// because the viewer presents and blits from the same queue.
std::optional<std::uint32_t> pick_queue_family(VkPhysicalDevice device) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, families.data());
  std::optional<std::uint32_t> compute_only;
  for (std::uint32_t i = 0; i < count; ++i) {
    if (!(families[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
    if (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) return i;
    if (!compute_only) compute_only = i;
  }
  return compute_only;
}

// Why a device cannot be used, or "" when it can. `presentation`: it must also have swapchains.
std::string rejection_reason(VkPhysicalDevice device, bool presentation) {
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(device, &props);
  if (props.apiVersion < kRequiredApi) {
    return "supports Vulkan " + version_text(props.apiVersion) + "; procsdf needs 1.1";
  }
  if (!pick_queue_family(device)) return "has no queue family with compute";
  VkFormatProperties format;
  vkGetPhysicalDeviceFormatProperties(device, VK_FORMAT_R32G32B32A32_SFLOAT, &format);
  if (!(format.optimalTilingFeatures & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT)) {
    return "cannot use rgba32f as a storage image";
  }
  // The render kernel sums its counters over a subgroup before one atomic add (lavapipe runs an
  // atomic lane by lane), and the generic program takes its branches by subgroup votes.
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props2.pNext = &subgroup;
  vkGetPhysicalDeviceProperties2(device, &props2);
  const VkSubgroupFeatureFlags needed =
      VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_VOTE_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT;
  if (!(subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) || (subgroup.supportedOperations & needed) != needed) {
    return "has no subgroup votes and arithmetic in compute shaders";
  }
  if (presentation && !device_extension_available(device, VK_KHR_SWAPCHAIN_EXTENSION_NAME)) {
    return "has no VK_KHR_swapchain, so it cannot show a window";
  }
  return {};
}

std::string device_list(const std::vector<DeviceInfo>& infos, const std::vector<std::string>& reasons) {
  std::string out = "devices available:";
  for (std::size_t i = 0; i < infos.size(); ++i) {
    out += "\n  " + std::to_string(infos[i].index) + ": " + infos[i].name + " [" + infos[i].type + "]";
    if (!reasons[i].empty()) out += " (rejected: " + reasons[i] + ")";
  }
  return out;
}

bool all_digits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// Picks the device per `wanted` (see ContextOptions::device). Returns its index.
Result<std::uint32_t> choose_device(const std::vector<DeviceInfo>& infos,
                                    const std::vector<std::string>& reasons,
                                    const std::vector<VkPhysicalDeviceType>& types,
                                    const std::string& wanted) {
  std::vector<std::uint32_t> candidates;
  if (wanted.empty()) {
    for (std::uint32_t i = 0; i < infos.size(); ++i) candidates.push_back(i);
  } else if (all_digits(wanted)) {
    const unsigned long index = std::strtoul(wanted.c_str(), nullptr, 10);
    if (index >= infos.size()) {
      return make_error("no Vulkan device has index " + wanted + "; " + device_list(infos, reasons));
    }
    candidates.push_back(static_cast<std::uint32_t>(index));
  } else {
    for (std::uint32_t i = 0; i < infos.size(); ++i) {
      if (lower(infos[i].name).find(lower(wanted)) != std::string::npos) candidates.push_back(i);
    }
    if (candidates.empty()) {
      return make_error("no Vulkan device name contains '" + wanted + "'; " +
                        device_list(infos, reasons));
    }
  }
  std::optional<std::uint32_t> best;
  for (std::uint32_t i : candidates) {
    if (!reasons[i].empty()) continue;
    if (!best || automatic_rank(types[i]) < automatic_rank(types[*best])) best = i;
  }
  if (!best) {
    const std::string what = wanted.empty() ? "no Vulkan device is usable"
                                            : "no usable Vulkan device matches '" + wanted + "'";
    return make_error(what + "; " + device_list(infos, reasons));
  }
  return *best;
}

std::optional<std::uint32_t> find_memory_type(const VkPhysicalDeviceMemoryProperties& props,
                                              std::uint32_t type_bits, VkMemoryPropertyFlags flags) {
  for (std::uint32_t i = 0; i < props.memoryTypeCount; ++i) {
    if ((type_bits & (1u << i)) && (props.memoryTypes[i].propertyFlags & flags) == flags) return i;
  }
  return std::nullopt;
}

}  // namespace

Result<std::vector<DeviceInfo>> list_vulkan_devices() {
  Result<UniqueInstance> instance = create_instance(nullptr, nullptr);
  if (!instance) return instance.errors();
  std::vector<DeviceInfo> infos;
  const std::vector<VkPhysicalDevice> devices = physical_devices(instance->get());
  for (std::uint32_t i = 0; i < devices.size(); ++i) infos.push_back(describe(devices[i], i));
  return infos;
}

VulkanContext::VulkanContext(std::unique_ptr<Internals> internals)
    : internals_(std::move(internals)) {}

VulkanContext::~VulkanContext() = default;

Result<std::unique_ptr<VulkanContext>> VulkanContext::create(const ContextOptions& options) {
  auto in = std::make_unique<Internals>();

  bool validation_on = false;
  Result<UniqueInstance> instance =
      create_instance(options.validation ? &in->validation_messages : nullptr, &validation_on,
                      options.instance_extensions);
  if (!instance) return instance.errors();
  in->instance = std::move(instance.value());
  in->validation = validation_on;
  if (validation_on) {
    auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(in->instance.get(), "vkCreateDebugUtilsMessengerEXT"));
    auto destroy_messenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(in->instance.get(), "vkDestroyDebugUtilsMessengerEXT"));
    VkDebugUtilsMessengerCreateInfoEXT info = messenger_info(&in->validation_messages);
    VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
    if (create_messenger == nullptr || destroy_messenger == nullptr ||
        create_messenger(in->instance.get(), &info, nullptr, &messenger) != VK_SUCCESS) {
      return make_error("the validation layer is installed but its debug messenger failed");
    }
    in->messenger = UniqueDebugMessenger(in->instance.get(), messenger, destroy_messenger);
  }

  const std::vector<VkPhysicalDevice> devices = physical_devices(in->instance.get());
  if (devices.empty()) {
    return make_error("no Vulkan driver found (the loader lists no devices); install "
                      "mesa-vulkan-drivers");
  }
  std::vector<DeviceInfo> infos;
  std::vector<std::string> reasons;
  std::vector<VkPhysicalDeviceType> types;
  for (std::uint32_t i = 0; i < devices.size(); ++i) {
    infos.push_back(describe(devices[i], i));
    reasons.push_back(rejection_reason(devices[i], options.presentation));
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(devices[i], &props);
    types.push_back(props.deviceType);
  }
  std::string wanted = options.device;
  bool from_environment = false;
  if (wanted.empty()) {
    if (const char* env = std::getenv("PROCSDF_DEVICE")) wanted = env, from_environment = true;
  }
  Result<std::uint32_t> chosen = choose_device(infos, reasons, types, wanted);
  if (!chosen) {
    if (!from_environment) return chosen.errors();
    // The user may not know the variable is set: say where the request came from.
    Diagnostics errors = chosen.errors();
    for (Diagnostic& d : errors) d.message = "PROCSDF_DEVICE='" + wanted + "' (the environment): " + d.message;
    return errors;
  }

  in->physical_device = devices[*chosen];
  in->info = infos[*chosen];
  in->queue_family = *pick_queue_family(in->physical_device);
  vkGetPhysicalDeviceMemoryProperties(in->physical_device, &in->memory_properties);
  {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(in->physical_device, &props);
    in->timestamp_period_ns = props.limits.timestampPeriod;
    std::uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(in->physical_device, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(in->physical_device, &count, families.data());
    in->timestamp_valid_bits = families[in->queue_family].timestampValidBits;
    in->limits.max_image_dimension_2d = props.limits.maxImageDimension2D;
    in->limits.max_storage_buffer_range = props.limits.maxStorageBufferRange;
    const VkPhysicalDeviceMemoryProperties& memory = in->memory_properties;
    std::optional<std::uint32_t> device_heap, host_heap;
    for (std::uint32_t h = 0; h < memory.memoryHeapCount; ++h) {
      const VkDeviceSize size = memory.memoryHeaps[h].size;
      if ((memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) &&
          (!device_heap || size > memory.memoryHeaps[*device_heap].size))
        device_heap = h;
    }
    for (std::uint32_t t = 0; t < memory.memoryTypeCount; ++t) {
      const std::uint32_t h = memory.memoryTypes[t].heapIndex;
      if ((memory.memoryTypes[t].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) &&
          (!host_heap || memory.memoryHeaps[h].size > memory.memoryHeaps[*host_heap].size))
        host_heap = h;
    }
    if (device_heap) in->limits.device_memory_bytes = memory.memoryHeaps[*device_heap].size;
    if (host_heap) in->limits.host_visible_bytes = memory.memoryHeaps[*host_heap].size;
    in->limits.one_heap = device_heap && host_heap && *device_heap == *host_heap;
    VkPhysicalDeviceMaintenance3Properties maintenance3{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    props2.pNext = &maintenance3;
    vkGetPhysicalDeviceProperties2(in->physical_device, &props2);  // core in 1.1, which we require
    in->limits.max_allocation_bytes = maintenance3.maxMemoryAllocationSize;
  }

  // Double precision is enabled where the device has it: a double reference kernel can then run
  // on the device (lavapipe has it, slower than float: docs/PERFORMANCE.md).
  VkPhysicalDeviceFeatures supported;
  vkGetPhysicalDeviceFeatures(in->physical_device, &supported);
  VkPhysicalDeviceFeatures enabled{};
  enabled.shaderFloat64 = supported.shaderFloat64;
  enabled.shaderInt64 = supported.shaderInt64;

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue_info.queueFamilyIndex = in->queue_family;
  queue_info.queueCount = 1;
  queue_info.pQueuePriorities = &priority;
  VkDeviceCreateInfo device_info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  device_info.queueCreateInfoCount = 1;
  device_info.pQueueCreateInfos = &queue_info;
  device_info.pEnabledFeatures = &enabled;
  const char* swapchain_extension = VK_KHR_SWAPCHAIN_EXTENSION_NAME;
  if (options.presentation) {
    device_info.enabledExtensionCount = 1;
    device_info.ppEnabledExtensionNames = &swapchain_extension;
  }
  VkDevice device = VK_NULL_HANDLE;
  VkResult result = vkCreateDevice(in->physical_device, &device_info, nullptr, &device);
  if (result != VK_SUCCESS) {
    return make_error(vk_failure("vkCreateDevice on '" + in->info.name + "'", result));
  }
  in->device = UniqueDevice(device);
  vkGetDeviceQueue(device, in->queue_family, 0, &in->queue);

  VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool_info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
  pool_info.queueFamilyIndex = in->queue_family;
  VkCommandPool pool = VK_NULL_HANDLE;
  result = vkCreateCommandPool(device, &pool_info, nullptr, &pool);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateCommandPool", result));
  in->command_pool = UniqueCommandPool(device, pool);

  VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  result = vkCreateFence(device, &fence_info, nullptr, &fence);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateFence", result));
  in->fence = UniqueFence(device, fence);

  return std::unique_ptr<VulkanContext>(new VulkanContext(std::move(in)));
}

const DeviceInfo& VulkanContext::device() const { return internals_->info; }
const DeviceLimits& VulkanContext::limits() const { return internals_->limits; }

Status check_image_fits(int width, int height, std::uint32_t bytes_per_pixel, const DeviceLimits& limits,
                        const std::string& device_name, const std::string& what, bool read_back) {
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (width <= 0 || height <= 0) return make_error(what + " size " + size + " must be positive");
  const std::string parts = "; render the image in parts (crops or tiles, each within the limit) and merge them";
  const std::uint32_t side = limits.max_image_dimension_2d;
  if (side > 0 && (static_cast<std::uint32_t>(width) > side || static_cast<std::uint32_t>(height) > side)) {
    return make_error("a " + size + " " + what + " is too large for " + device_name +
                      ": its images may be at most " + std::to_string(side) + " pixels a side (maxImageDimension2D)" +
                      parts);
  }
  const std::uint64_t bytes = std::uint64_t(width) * std::uint64_t(height) * bytes_per_pixel;
  auto mib = [](std::uint64_t b) { return std::to_string((b + (1u << 20) - 1) >> 20) + " MiB"; };
  const std::string subject = "a " + size + " " + what + (read_back ? " and its read-back copy need " : " needs ");
  if (read_back && limits.one_heap) {
    if (limits.device_memory_bytes > 0 && 2 * bytes > limits.device_memory_bytes) {
      return make_error(subject + mib(2 * bytes) + ", more than the " + mib(limits.device_memory_bytes) + " of " +
                        device_name + "'s memory heap" + parts);
    }
  } else {
    if (limits.device_memory_bytes > 0 && bytes > limits.device_memory_bytes) {
      return make_error(subject + mib(bytes) + (read_back ? " each" : "") + ", more than the " +
                        mib(limits.device_memory_bytes) + " of " + device_name + "'s largest memory heap" + parts);
    }
    if (read_back && limits.host_visible_bytes > 0 && bytes > limits.host_visible_bytes) {
      return make_error(subject + mib(bytes) + " each, more than the " + mib(limits.host_visible_bytes) + " of " +
                        device_name + "'s largest host-visible memory heap" + parts);
    }
  }
  if (limits.max_allocation_bytes > 0 && bytes > limits.max_allocation_bytes) {
    return make_error("a " + size + " " + what + " needs " + mib(bytes) + ", more than one allocation may hold on " +
                      device_name + " (" + mib(limits.max_allocation_bytes) + ", maxMemoryAllocationSize)" + parts);
  }
  return Ok{};
}

bool VulkanContext::validation_enabled() const { return internals_->validation; }

std::size_t VulkanContext::validation_error_count() const {
  std::lock_guard lock(internals_->validation_messages.mutex);
  return internals_->validation_messages.errors.size();
}

std::vector<std::string> VulkanContext::validation_errors() const {
  std::lock_guard lock(internals_->validation_messages.mutex);
  return internals_->validation_messages.errors;
}

std::vector<std::string> VulkanContext::validation_warnings() const {
  std::lock_guard lock(internals_->validation_messages.mutex);
  return internals_->validation_messages.warnings;
}

// ---- Internals helpers ----

Result<Buffer> VulkanContext::Internals::create_buffer(VkDeviceSize size, VkBufferUsageFlags usage,
                                                       MemoryUse use) {
  Buffer out;
  out.size = size;
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = size;
  // Device buffers may be filled or read back by copies, so they can always be copy endpoints.
  info.usage = usage | (use == MemoryUse::Device
                            ? VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT
                            : 0);
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer buffer = VK_NULL_HANDLE;
  VkResult result = vkCreateBuffer(vk_device(), &info, nullptr, &buffer);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateBuffer", result));
  out.buffer = UniqueBuffer(vk_device(), buffer);

  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(vk_device(), buffer, &req);
  const VkMemoryPropertyFlags host = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                     VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  std::optional<std::uint32_t> type;
  if (use == MemoryUse::Device) {
    type = find_memory_type(memory_properties, req.memoryTypeBits,
                            VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | host);
    if (!type) type = find_memory_type(memory_properties, req.memoryTypeBits,
                                       VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    if (!type) type = find_memory_type(memory_properties, req.memoryTypeBits, 0);
  } else {
    type = find_memory_type(memory_properties, req.memoryTypeBits,
                            host | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
    if (!type) type = find_memory_type(memory_properties, req.memoryTypeBits, host);
  }
  if (!type) return make_error("no suitable memory type for a buffer of " + std::to_string(size) + " bytes");

  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = *type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  result = vkAllocateMemory(vk_device(), &alloc, nullptr, &memory);
  if (result != VK_SUCCESS) {
    return make_error(vk_failure("allocating " + std::to_string(req.size) + " bytes", result));
  }
  out.memory = UniqueMemory(vk_device(), memory);
  result = vkBindBufferMemory(vk_device(), buffer, memory, 0);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkBindBufferMemory", result));

  const VkMemoryPropertyFlags flags = memory_properties.memoryTypes[*type].propertyFlags;
  if ((flags & host) == host) {
    result = vkMapMemory(vk_device(), memory, 0, VK_WHOLE_SIZE, 0, &out.mapped);
    if (result != VK_SUCCESS) return make_error(vk_failure("vkMapMemory", result));
  }
  return out;
}

Status VulkanContext::Internals::write_buffer(Buffer& buffer, const void* data, VkDeviceSize size) {
  if (size > buffer.size) return make_error("write of " + std::to_string(size) +
                                            " bytes into a buffer of " + std::to_string(buffer.size));
  if (size == 0) return Ok{};
  if (buffer.mapped != nullptr) {
    std::memcpy(buffer.mapped, data, size);  // coherent memory: no flush needed
    return Ok{};
  }
  Result<Buffer> staging = create_buffer(size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Host);
  if (!staging) return staging.errors();
  std::memcpy(staging->mapped, data, size);
  return submit_and_wait([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, 0, size};
    vkCmdCopyBuffer(cmd, staging->buffer.get(), buffer.buffer.get(), 1, &region);
  });
}

Result<StorageImage> VulkanContext::Internals::create_storage_image(std::uint32_t width,
                                                                    std::uint32_t height,
                                                                    VkFormat format) {
  std::uint32_t texel_bytes = 4;
  if (format == VK_FORMAT_R32G32B32A32_SFLOAT) texel_bytes = 16;
  if (width > 0x7fffffffu || height > 0x7fffffffu) return make_error("image size out of range");
  if (Status s = check_image_fits(static_cast<int>(width), static_cast<int>(height), texel_bytes, limits,
                                  this->info.name, "image");
      !s) {
    return s.errors();
  }
  StorageImage out;
  out.width = width;
  out.height = height;
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = format;
  info.extent = {width, height, 1};
  info.mipLevels = 1;
  info.arrayLayers = 1;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
               VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImage image = VK_NULL_HANDLE;
  VkResult result = vkCreateImage(vk_device(), &info, nullptr, &image);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateImage", result));
  out.image = UniqueImage(vk_device(), image);

  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(vk_device(), image, &req);
  std::optional<std::uint32_t> type =
      find_memory_type(memory_properties, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  if (!type) type = find_memory_type(memory_properties, req.memoryTypeBits, 0);
  if (!type) return make_error("no suitable memory type for a storage image");
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = *type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  result = vkAllocateMemory(vk_device(), &alloc, nullptr, &memory);
  if (result != VK_SUCCESS) {
    return make_error(vk_failure("allocating a " + std::to_string(width) + "x" +
                                     std::to_string(height) + " image",
                                 result));
  }
  out.memory = UniqueMemory(vk_device(), memory);
  result = vkBindImageMemory(vk_device(), image, memory, 0);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkBindImageMemory", result));

  VkImageViewCreateInfo view_info{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  view_info.image = image;
  view_info.viewType = VK_IMAGE_VIEW_TYPE_2D;
  view_info.format = format;
  view_info.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  VkImageView view = VK_NULL_HANDLE;
  result = vkCreateImageView(vk_device(), &view_info, nullptr, &view);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateImageView", result));
  out.view = UniqueImageView(vk_device(), view);

  // GENERAL is the one layout that allows storage access, clears and copies alike, so the image
  // is moved there once and never leaves it; no per-use layout transitions to get wrong.
  Status transitioned = submit_and_wait([&](VkCommandBuffer cmd) {
    VkImageMemoryBarrier barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    barrier.srcAccessMask = 0;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                            VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    barrier.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    barrier.newLayout = VK_IMAGE_LAYOUT_GENERAL;
    barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    barrier.image = image;
    barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0,
                         nullptr, 0, nullptr, 1, &barrier);
  });
  if (!transitioned) return transitioned.errors();
  return out;
}

Status VulkanContext::Internals::submit_and_wait(const std::function<void(VkCommandBuffer)>& record,
                                                 const SubmitSemaphores& semaphores) {
  std::lock_guard lock(submit_mutex);
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = command_pool.get();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkResult result = vkAllocateCommandBuffers(vk_device(), &alloc, &cmd);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkAllocateCommandBuffers", result));
  // Frees the command buffer on every path out of this function.
  struct FreeOnExit {
    VkDevice device;
    VkCommandPool pool;
    VkCommandBuffer cmd;
    ~FreeOnExit() { vkFreeCommandBuffers(device, pool, 1, &cmd); }
  } free_on_exit{vk_device(), command_pool.get(), cmd};

  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  result = vkBeginCommandBuffer(cmd, &begin);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkBeginCommandBuffer", result));
  record(cmd);
  result = vkEndCommandBuffer(cmd);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkEndCommandBuffer", result));

  VkFence f = fence.get();
  vkResetFences(vk_device(), 1, &f);
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  if (semaphores.wait != VK_NULL_HANDLE) {
    submit.waitSemaphoreCount = 1;
    submit.pWaitSemaphores = &semaphores.wait;
    submit.pWaitDstStageMask = &semaphores.wait_stage;
  }
  if (semaphores.signal != VK_NULL_HANDLE) {
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = &semaphores.signal;
  }
  result = vkQueueSubmit(queue, 1, &submit, f);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkQueueSubmit", result));
  // No timeout: a long pass on a slow CPU device is legitimate; a hung GPU reports device loss.
  result = vkWaitForFences(vk_device(), 1, &f, VK_TRUE, UINT64_MAX);
  if (result != VK_SUCCESS) return make_error(vk_failure("waiting for the device", result));
  return Ok{};
}

VkResult VulkanContext::Internals::queue_present(const VkPresentInfoKHR& info) {
  std::lock_guard lock(submit_mutex);
  return vkQueuePresentKHR(queue, &info);
}

void full_memory_barrier(VkCommandBuffer cmd) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                          VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT |
                          VK_ACCESS_HOST_READ_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
  const VkPipelineStageFlags stages =
      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  // DRAW_INDIRECT: the sky pass's lists give the next dispatches their workgroup counts.
  vkCmdPipelineBarrier(cmd, stages,
                       stages | VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, 0, 1,
                       &barrier, 0, nullptr, 0, nullptr);
}

}  // namespace procsdf::vk
