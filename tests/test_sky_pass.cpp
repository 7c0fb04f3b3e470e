// The sky pass (kernels/render_kernel.glsl, RendererOptions::sky_pass): a small kernel takes the
// samples of the pixels whose camera rays all meet nothing, and the path tracer takes only the
// other pixels, from a list. The image must be the same to the bit as without it, whatever the
// scene (planes, a camera inside the bounds, depth of field, glass), the split into tiles, crops
// and passes, adaptive sampling, or the kernel (the scene's own or the generic program); and the
// pass must really take the sky: its count of pixels is checked against the view.
#include <doctest/doctest.h>

#include <cstring>
#include <string>

#include "procsdf/generator.h"
#include "procsdf/shader_interface.h"
#include "test_support.h"

namespace procsdf {
namespace {

namespace si = shader_interface;

struct Rendered {
  ImageRGBA32F raw;
  vk::RenderStats stats;
};

Rendered render(vk::VulkanContext& context, const Scene& scene, bool sky_pass, const GeneratorOptions& generator,
                vk::RendererOptions options, std::uint32_t samples, std::uint32_t view = 0,
                std::uint32_t samples_per_pass = 3) {
  Result<CompiledScene> kernel = compile_scene(scene, generator);
  INFO(kernel.error_text());
  REQUIRE(kernel.ok());
  options.sky_pass = sky_pass;
  options.view = view;
  auto made = vk::Renderer::create(context, *kernel, scene.render.width, scene.render.height, options);
  INFO(made.error_text());
  REQUIRE(made.ok());
  vk::RenderCallbacks callbacks;
  callbacks.samples_per_pass = samples_per_pass;  // 3: passes that split the samples unevenly
  Status s = (*made)->render(samples, callbacks);
  INFO(s.error_text());
  REQUIRE(s.ok());
  Result<ImageRGBA32F> raw = (*made)->read_accumulation();
  REQUIRE(raw.ok());
  return Rendered{std::move(raw).value(), (*made)->stats()};
}

bool same_bits(const ImageRGBA32F& a, const ImageRGBA32F& b) {
  return a.width == b.width && a.height == b.height && a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

// Renders with and without the sky pass and checks they agree: the bits, and every counter but
// the sky pass's own. Returns the statistics with it.
vk::RenderStats check_same(vk::VulkanContext& context, const Scene& scene, const GeneratorOptions& generator = {},
                         const vk::RendererOptions& options = {}, std::uint32_t samples = 7, std::uint32_t view = 0) {
  const Rendered with = render(context, scene, true, generator, options, samples, view);
  const Rendered without = render(context, scene, false, generator, options, samples, view);
  CHECK(same_bits(with.raw, without.raw));
  for (std::uint32_t c = 0; c < si::kCounterCount; ++c) {
    CAPTURE(c);
    CHECK(with.stats.counters[c] == without.stats.counters[c]);
  }
  CHECK(without.stats.sky_pixels == 0u);
  CHECK(with.stats.counters[si::kCounterNanDropped] == 0);
  CHECK(with.stats.counters[si::kCounterLoopLimited] == 0);
  return with.stats;
}

std::uint64_t sky_pixels(const vk::RenderStats& stats) { return stats.sky_pixels; }

// A ball and a box above the sky, no plane: most of the view is sky.
Scene floating(int width, int height) {
  Scene scene = test::load_text(R"({
    "procsdf": 1,
    "camera": { "position": [0, 0.5, 5], "target": [0, 0.3, 0], "fov_y": 45 },
    "world": { "sky_top": [0.5, 0.7, 1.0], "sky_bottom": [1, 0.9, 0.8] },
    "render": { "samples": 8, "max_bounces": 4, "seed": 3 },
    "materials": {
      "clay": { "type": "diffuse", "color": [0.8, 0.3, 0.2] },
      "glass": { "type": "dielectric", "ior": 1.5 }
    },
    "nodes": {
      "ball": { "type": "sphere", "radius": 0.6 },
      "left": { "type": "translate", "input": "ball", "offset": [-0.8, 0.2, 0] },
      "cube": { "type": "box", "size": [0.4, 0.4, 0.4] },
      "right": { "type": "translate", "input": "cube", "offset": [0.9, 0.3, 0] },
      "ball_obj": { "type": "object", "input": "left", "material": "clay" },
      "cube_obj": { "type": "object", "input": "right", "material": "glass" }
    },
    "objects": ["ball_obj", "cube_obj"]
  })");
  scene.render.width = width;
  scene.render.height = height;
  return scene;
}

}  // namespace

TEST_CASE("sky pass: the same bits and counters with and without it - on scenes - splits - kernels and settings") {
  auto context = test::make_context();
  const int w = 70, h = 45;  // uneven workgroups and tiles
  vk::RendererOptions tiles;
  tiles.tile_size = 32;

  SUBCASE("a floating ball and glass box: the sky pass takes the pixels that see only sky") {
    const Scene scene = floating(w, h);
    const std::uint64_t sky = sky_pixels(check_same(*context, scene, {}, tiles));
    // Some pixels take sky in every pass, and never all: the objects fill part of the view.
    CHECK(sky > 0u);
    CHECK(sky < std::uint64_t(w * h) * 7u);
  }
  SUBCASE("the default sample: a plane under the sky") {
    Scene scene = test::load_sample("default.json");
    scene.render.width = w;
    scene.render.height = h;
    CHECK(sky_pixels(check_same(*context, scene, {}, tiles)) > 0u);
  }
  SUBCASE("depth of field, adaptive sampling and a crop") {
    Scene scene = floating(w, h);
    scene.camera.aperture = 0.2;
    scene.camera.focus_distance = 5;
    scene.render.adaptive_threshold = 0.05;
    scene.render.adaptive_min_samples = 2;
    vk::RendererOptions crop = tiles;
    crop.crop = PixelRect{5, 3, 61, 40};
    CHECK(sky_pixels(check_same(*context, scene, {}, crop, 16)) > 0u);
  }
  SUBCASE("the generic program") {
    const Scene scene = floating(w, h);
    CHECK(sky_pixels(check_same(*context, scene, GeneratorOptions{KernelKind::Render, true}, tiles)) > 0u);
  }
  SUBCASE("a camera inside the bounds: no ray can be known to miss") {
    Scene scene = floating(w, h);
    scene.camera.position = glm::dvec3(0, 0.3, 0.0);
    scene.camera.target = glm::dvec3(0, 0.3, -1);
    CHECK(sky_pixels(check_same(*context, scene, {}, tiles)) == 0u);
  }
  SUBCASE("a camera turned to the sky above a plane: the sky pass takes every pixel of every dispatch") {
    Scene scene = test::load_sample("default.json");
    scene.render.width = w;
    scene.render.height = h;
    scene.camera.target = scene.camera.position + glm::dvec3(0, 10, -0.01);
    const vk::RenderStats stats = check_same(*context, scene, {}, tiles);
    CHECK(stats.dispatches > 0u);
    CHECK(sky_pixels(stats) == stats.dispatches / 6 * std::uint64_t(w * h));  // 6 tiles
  }
  SUBCASE("a debug view has no sky pass") {
    const Scene scene = floating(w, h);
    CHECK(sky_pixels(check_same(*context, scene, {}, tiles, 2, 1)) == 0u);
  }
  test::check_validation_clean(*context);
}

TEST_CASE("sky pass: it stops where it takes nothing and tries again - and stays where it takes everything") {
  auto context = test::make_context();
  const int w = 70, h = 45;
  vk::RendererOptions options;
  options.tile_size = 32;
  // 24 passes of a sample, each a submission or more.
  auto render_stats = [&](Scene scene) {
    scene.render.width = w;
    scene.render.height = h;
    return render(*context, scene, true, {}, options, 24, 0, 1).stats;
  };
  SUBCASE("from inside the bounds no ray can be known to miss: after its first submission the pass runs in one in eight") {
    Scene scene = floating(w, h);
    scene.camera.position = glm::dvec3(0, 0.3, 0.0);
    scene.camera.target = glm::dvec3(0, 0.3, -1);
    const vk::RenderStats stats = render_stats(scene);
    INFO(stats.sky_dispatches << " of " << stats.dispatches << " dispatches after a sky pass");
    CHECK(stats.sky_pixels == 0u);
    CHECK(stats.sky_dispatches > 0u);
    CHECK(stats.sky_dispatches * 3 < stats.dispatches);
  }
  SUBCASE("looking up at the sky every pixel is the sky pass's, in every submission") {
    Scene scene = test::load_sample("default.json");
    scene.camera.target = scene.camera.position + glm::dvec3(0, 10, -0.01);
    const vk::RenderStats stats = render_stats(scene);
    CHECK(stats.sky_dispatches == stats.dispatches);
    CHECK(stats.sky_pixels == std::uint64_t(w * h) * 24u);
    CHECK(stats.counters[si::kCounterSteps] == 0u);
  }
  test::check_validation_clean(*context);
}

}  // namespace procsdf
