// The swapchain and its per-frame work: acquire, display conversion, blit, present. See
// procsdf/vk/presenter.h. Every submission is waited for (as everywhere in procsdf), so one
// acquire semaphore suffices; the render-finished semaphores are per swapchain image because the
// presentation engine may still hold one when the next frame signals.
#include "procsdf/vk/presenter.h"

#include <algorithm>
#include <cstring>

#include "context_internals.h"
#include "display_pass.h"
#include "renderer_internals.h"

namespace procsdf::vk {
namespace {

// Acquire waits at most this long: a window system that stops handing out images must not hang
// the viewer (the frame is skipped instead).
constexpr std::uint64_t kAcquireTimeoutNs = 1'000'000'000;

const char* format_name(VkFormat format) {
  switch (format) {
    case VK_FORMAT_B8G8R8A8_UNORM: return "B8G8R8A8_UNORM";
    case VK_FORMAT_R8G8B8A8_UNORM: return "R8G8B8A8_UNORM";
    case VK_FORMAT_B8G8R8A8_SRGB: return "B8G8R8A8_SRGB";
    case VK_FORMAT_R8G8B8A8_SRGB: return "R8G8B8A8_SRGB";
    default: return "another format";
  }
}

const char* present_mode_name(VkPresentModeKHR mode) {
  switch (mode) {
    case VK_PRESENT_MODE_MAILBOX_KHR: return "mailbox";
    case VK_PRESENT_MODE_IMMEDIATE_KHR: return "immediate";
    case VK_PRESENT_MODE_FIFO_KHR: return "fifo";
    default: return "other";
  }
}

Result<UniqueSemaphore> create_semaphore(VkDevice device) {
  VkSemaphoreCreateInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VkSemaphore semaphore = VK_NULL_HANDLE;
  const VkResult result = vkCreateSemaphore(device, &info, nullptr, &semaphore);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateSemaphore", result));
  return UniqueSemaphore(device, semaphore);
}

void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                   VkAccessFlags src_access, VkAccessFlags dst_access, VkPipelineStageFlags src_stage,
                   VkPipelineStageFlags dst_stage) {
  VkImageMemoryBarrier barrier{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  barrier.srcAccessMask = src_access;
  barrier.dstAccessMask = dst_access;
  barrier.oldLayout = from;
  barrier.newLayout = to;
  barrier.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  barrier.image = image;
  barrier.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &barrier);
}

}  // namespace

struct Presenter::Internals {
  explicit Internals(VulkanContext& context) : vk(context.internals()) {}

  VulkanContext::Internals& vk;
  UniqueSurface surface;
  std::unique_ptr<DisplayPass> display;
  VkSurfaceFormatKHR format{};
  bool encode_srgb = true;  // false for an _SRGB swapchain, which encodes on write itself
  VkPresentModeKHR present_mode = VK_PRESENT_MODE_FIFO_KHR;
  UniqueSwapchain swapchain;  // after `surface`, so it is destroyed first
  std::vector<VkImage> images;  // owned by the swapchain
  VkExtent2D extent{0, 0};
  UniqueSemaphore acquired;
  std::vector<UniqueSemaphore> finished;  // one per swapchain image

  Status build(std::uint32_t width, std::uint32_t height);
};

Status Presenter::Internals::build(std::uint32_t width, std::uint32_t height) {
  const VkDevice device = vk.vk_device();
  // The old swapchain may still be presenting; nothing may be in flight when it is replaced.
  vkQueueWaitIdle(vk.queue);
  VkSurfaceCapabilitiesKHR caps;
  VkResult result = vkGetPhysicalDeviceSurfaceCapabilitiesKHR(vk.physical_device, surface.get(), &caps);
  if (result != VK_SUCCESS) {
    return make_error(vk_failure("vkGetPhysicalDeviceSurfaceCapabilitiesKHR", result));
  }
  if (!(caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_DST_BIT)) {
    return make_error("the window's swapchain images cannot be transfer destinations, so procsdf "
                      "cannot blit into them");
  }
  // 0xFFFFFFFF: the surface takes the swapchain's size; else the window's size rules.
  if (caps.currentExtent.width != 0xFFFFFFFFu) {
    extent = caps.currentExtent;
  } else {
    extent.width = std::clamp(width, caps.minImageExtent.width, caps.maxImageExtent.width);
    extent.height = std::clamp(height, caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  if (extent.width == 0 || extent.height == 0) {
    swapchain.reset();  // minimised: nothing to present into until the window comes back
    images.clear();
    return Ok{};
  }
  std::uint32_t image_count = caps.minImageCount + 1;
  if (caps.maxImageCount > 0) image_count = std::min(image_count, caps.maxImageCount);
  VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  if (!(caps.supportedCompositeAlpha & alpha)) {
    for (std::uint32_t bit = 1; bit != 0; bit <<= 1) {
      if (caps.supportedCompositeAlpha & bit) {
        alpha = static_cast<VkCompositeAlphaFlagBitsKHR>(bit);
        break;
      }
    }
  }

  VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  info.surface = surface.get();
  info.minImageCount = image_count;
  info.imageFormat = format.format;
  info.imageColorSpace = format.colorSpace;
  info.imageExtent = extent;
  info.imageArrayLayers = 1;
  info.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.preTransform = caps.currentTransform;
  info.compositeAlpha = alpha;
  info.presentMode = present_mode;
  info.clipped = VK_TRUE;
  info.oldSwapchain = swapchain.get();
  VkSwapchainKHR created = VK_NULL_HANDLE;
  result = vkCreateSwapchainKHR(device, &info, nullptr, &created);
  if (result != VK_SUCCESS) return make_error(vk_failure("vkCreateSwapchainKHR", result));
  swapchain = UniqueSwapchain(device, created);  // destroys the old one, now retired

  std::uint32_t count = 0;
  vkGetSwapchainImagesKHR(device, created, &count, nullptr);
  images.resize(count);
  vkGetSwapchainImagesKHR(device, created, &count, images.data());
  finished.clear();
  for (std::uint32_t i = 0; i < count; ++i) {
    Result<UniqueSemaphore> s = create_semaphore(device);
    if (!s) return s.errors();
    finished.push_back(std::move(s.value()));
  }
  // A fresh acquire semaphore too: one left signalled by an acquire that was then abandoned
  // (out of date) must not be waited on again.
  Result<UniqueSemaphore> a = create_semaphore(device);
  if (!a) return a.errors();
  acquired = std::move(a.value());
  return Ok{};
}

Presenter::Presenter(std::unique_ptr<Internals> internals) : internals_(std::move(internals)) {}

Presenter::~Presenter() {
  // Presentation may still read a swapchain image; the swapchain and surface go after it is done.
  if (internals_) vkQueueWaitIdle(internals_->vk.queue);
}

Result<std::unique_ptr<Presenter>> Presenter::create(VulkanContext& context,
                                                     const SurfaceFactory& make_surface, int width,
                                                     int height) {
  auto in = std::make_unique<Internals>(context);
  VulkanContext::Internals& vk = in->vk;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  VkResult result = make_surface(vk.instance.get(), &surface);
  if (result != VK_SUCCESS) return make_error(vk_failure("creating the window's Vulkan surface", result));
  in->surface = UniqueSurface(vk.instance.get(), surface);

  VkBool32 supported = VK_FALSE;
  vkGetPhysicalDeviceSurfaceSupportKHR(vk.physical_device, vk.queue_family, surface, &supported);
  if (!supported) {
    return make_error("device '" + vk.info.name + "' cannot present to this window from queue family " +
                      std::to_string(vk.queue_family) + "; choose another with --device");
  }

  std::uint32_t count = 0;
  vkGetPhysicalDeviceSurfaceFormatsKHR(vk.physical_device, surface, &count, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(count);
  vkGetPhysicalDeviceSurfaceFormatsKHR(vk.physical_device, surface, &count, formats.data());
  // UNORM first: the display kernel then encodes sRGB itself, bit for bit as the PNG output does.
  const VkFormat preferred[] = {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM,
                                VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB};
  bool found = false;
  for (VkFormat want : preferred) {
    for (const VkSurfaceFormatKHR& f : formats) {
      if (f.format == want && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR && !found) {
        in->format = f;
        found = true;
      }
    }
  }
  if (!found) return make_error("the window offers no 8-bit BGRA or RGBA swapchain format");
  in->encode_srgb = in->format.format == VK_FORMAT_B8G8R8A8_UNORM ||
                    in->format.format == VK_FORMAT_R8G8B8A8_UNORM;

  // Mailbox or immediate where offered: a progressive image gains nothing from waiting for a
  // vertical blank, and frames are paced by the render budget anyway. FIFO is always there.
  vkGetPhysicalDeviceSurfacePresentModesKHR(vk.physical_device, surface, &count, nullptr);
  std::vector<VkPresentModeKHR> modes(count);
  vkGetPhysicalDeviceSurfacePresentModesKHR(vk.physical_device, surface, &count, modes.data());
  for (VkPresentModeKHR want : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR}) {
    if (std::find(modes.begin(), modes.end(), want) != modes.end()) {
      in->present_mode = want;
      break;
    }
  }

  Result<std::unique_ptr<DisplayPass>> display = DisplayPass::create(vk);
  if (!display) return display.errors();
  in->display = std::move(display.value());
  if (Status s = in->build(static_cast<std::uint32_t>(std::max(width, 0)),
                           static_cast<std::uint32_t>(std::max(height, 0)));
      !s) {
    return s.errors();
  }
  return std::unique_ptr<Presenter>(new Presenter(std::move(in)));
}

Status Presenter::resize(int width, int height) {
  return internals_->build(static_cast<std::uint32_t>(std::max(width, 0)),
                           static_cast<std::uint32_t>(std::max(height, 0)));
}

Status Presenter::present(Renderer& renderer, const OutputSettings& output) {
  Internals& in = *internals_;
  if (!in.swapchain) return Ok{};
  const VkDevice device = in.vk.vk_device();
  std::uint32_t index = 0;
  VkResult result = vkAcquireNextImageKHR(device, in.swapchain.get(), kAcquireTimeoutNs,
                                          in.acquired.get(), VK_NULL_HANDLE, &index);
  if (result == VK_ERROR_OUT_OF_DATE_KHR) return in.build(in.extent.width, in.extent.height);
  if (result == VK_TIMEOUT || result == VK_NOT_READY) return Ok{};  // skip this frame
  if (result != VK_SUCCESS && result != VK_SUBOPTIMAL_KHR) {
    return make_error(vk_failure("vkAcquireNextImageKHR", result));
  }

  Renderer::Internals& source = renderer.internals();
  if (Status s = in.display->prepare(source); !s) return s;
  const StorageImage& target = in.display->target();
  const VkImage image = in.images[index];
  bool cleared = false;
  SubmitSemaphores semaphores;
  semaphores.wait = in.acquired.get();
  semaphores.wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;  // the blit is the image's first use
  semaphores.signal = in.finished[index].get();
  Status submitted = in.vk.submit_and_wait(
      [&](VkCommandBuffer cmd) {
        cleared = in.display->record(cmd, source, output, in.encode_srgb);
        // The source stage is the semaphore's wait stage, so the transition waits for the acquire.
        image_barrier(cmd, image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0,
                      VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_PIPELINE_STAGE_TRANSFER_BIT);
        VkImageBlit blit{};
        blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.srcOffsets[1] = {static_cast<std::int32_t>(target.width),
                              static_cast<std::int32_t>(target.height), 1};
        blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.dstOffsets[1] = {static_cast<std::int32_t>(in.extent.width),
                              static_cast<std::int32_t>(in.extent.height), 1};
        // A blit, not a copy: it swaps RGBA into the swapchain's BGRA, and it scales for the
        // frames between a window resize and the renderer's.
        vkCmdBlitImage(cmd, target.image.get(), VK_IMAGE_LAYOUT_GENERAL, image,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_NEAREST);
        image_barrier(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
                      VK_ACCESS_TRANSFER_WRITE_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT,
                      VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT);
      },
      semaphores);
  if (!submitted) return submitted;
  if (cleared) source.clear_pending = false;

  VkPresentInfoKHR present{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  present.waitSemaphoreCount = 1;
  const VkSemaphore wait = in.finished[index].get();
  present.pWaitSemaphores = &wait;
  present.swapchainCount = 1;
  const VkSwapchainKHR swapchain = in.swapchain.get();
  present.pSwapchains = &swapchain;
  present.pImageIndices = &index;
  result = in.vk.queue_present(present);
  if (result == VK_ERROR_OUT_OF_DATE_KHR || result == VK_SUBOPTIMAL_KHR) {
    return in.build(in.extent.width, in.extent.height);
  }
  if (result != VK_SUCCESS) return make_error(vk_failure("vkQueuePresentKHR", result));
  return Ok{};
}

int Presenter::width() const { return static_cast<int>(internals_->extent.width); }
int Presenter::height() const { return static_cast<int>(internals_->extent.height); }

std::string Presenter::describe() const {
  const Internals& in = *internals_;
  return std::string(format_name(in.format.format)) + ", " + std::to_string(in.images.size()) +
         " images, " + present_mode_name(in.present_mode);
}

Result<std::vector<std::uint8_t>> read_display_pixels(Renderer& renderer,
                                                      const OutputSettings& output) {
  Renderer::Internals& source = renderer.internals();
  VulkanContext::Internals& vk = source.vk;
  Result<std::unique_ptr<DisplayPass>> display = DisplayPass::create(vk);
  if (!display) return display.errors();
  if (Status s = (*display)->prepare(source); !s) return s.errors();
  const StorageImage& target = (*display)->target();
  const VkDeviceSize bytes = VkDeviceSize(target.width) * target.height * 4;
  Result<Buffer> readback = vk.create_buffer(bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Host);
  if (!readback) return readback.errors();
  bool cleared = false;
  Status copied = vk.submit_and_wait([&](VkCommandBuffer cmd) {
    cleared = (*display)->record(cmd, source, output, true);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {target.width, target.height, 1};
    vkCmdCopyImageToBuffer(cmd, target.image.get(), VK_IMAGE_LAYOUT_GENERAL, readback->buffer.get(), 1,
                           &region);
    full_memory_barrier(cmd);
  });
  if (!copied) return copied.errors();
  if (cleared) source.clear_pending = false;
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(bytes));
  std::memcpy(pixels.data(), readback->mapped, pixels.size());
  return pixels;
}

}  // namespace procsdf::vk
