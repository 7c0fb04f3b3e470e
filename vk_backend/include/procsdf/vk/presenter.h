// Showing a Renderer's image in a window: a swapchain on the renderer's own device and queue, and
// the display conversion (kernels/display_kernel.glsl: sum / count, exposure, tone map, sRGB,
// exactly as the PNG output) blitted into each swapchain image. vk_backend knows no window system: the
// caller creates the VkSurfaceKHR (the viewer does it through GLFW) in a factory called with the
// context's instance, and the Presenter owns the surface from then on.
//
// This is the one public header with Vulkan types, because a window system's surface call
// (glfwCreateWindowSurface) speaks them; everything else stays behind procsdf types.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "procsdf/diagnostics.h"
#include "procsdf/image.h"
#include "procsdf/vk/context.h"
#include "procsdf/vk/renderer.h"

namespace procsdf::vk {

// Creates a surface for `instance` into `*surface`; returns VK_SUCCESS or the failure.
using SurfaceFactory = std::function<VkResult(VkInstance instance, VkSurfaceKHR* surface)>;

class Presenter {
 public:
  // The context must have been created with ContextOptions::presentation and the window system's
  // instance extensions. Fails, saying why, when its queue cannot present to the surface or the
  // surface offers no 8-bit BGRA/RGBA format. `width` x `height`: the window's framebuffer, used
  // where the surface leaves the extent to the application.
  static Result<std::unique_ptr<Presenter>> create(VulkanContext& context,
                                                   const SurfaceFactory& make_surface, int width,
                                                   int height);
  ~Presenter();
  Presenter(const Presenter&) = delete;
  Presenter& operator=(const Presenter&) = delete;

  // Converts the renderer's image and presents it (blocking until shown, as every procsdf
  // submission). A swapchain that went out of date is rebuilt and the frame skipped; that is not
  // an error. A zero-sized (minimised) window presents nothing.
  Status present(Renderer& renderer, const OutputSettings& output);
  // The window's framebuffer is now width x height: rebuilds the swapchain.
  Status resize(int width, int height);

  int width() const;
  int height() const;
  std::string describe() const;  // "B8G8R8A8_UNORM, 3 images, mailbox", for the viewer's log

  struct Internals;

 private:
  explicit Presenter(std::unique_ptr<Internals> internals);
  std::unique_ptr<Internals> internals_;
};

// What a Presenter would show for `renderer` now, without a window: the display conversion read
// back as rgba8, row 0 at the top. Tests compare it with encode_srgb8 of Renderer::read_image.
Result<std::vector<std::uint8_t>> read_display_pixels(Renderer& renderer,
                                                      const OutputSettings& output);

}  // namespace procsdf::vk
