// Shared helpers for the test suite: sample scenes, a Vulkan context per test (with the validation
// layer when the environment asks for it and it is installed), and checks on its messages.
#pragma once

#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "procsdf/generator.h"
#include "procsdf/node_table.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/renderer.h"
#include "procsdf/vk/context.h"

namespace procsdf::test {

inline std::string source_path(const std::string& relative) {
  return std::string(PROCSDF_SOURCE_DIR) + "/" + relative;
}

inline Scene load_sample(const std::string& name) {
  Result<Scene> s = load_scene_file(source_path("samples/scenes/" + name));
  INFO(s.error_text());
  REQUIRE(s.ok());
  return std::move(s).value();
}

// Keeps the largest error seen, a NaN counting as infinitely bad: std::max(worst, NaN) keeps
// worst, which would let a NaN pass a later `worst <= tolerance`.
inline void keep_worst(double& worst, double error) {
  if (!(error <= worst)) worst = std::isnan(error) ? INFINITY : error;
}

// A parameter value in the row's typical range (node_table.h, test_range): one source for every
// test that samples parameters, in the few-units scale of the test volumes.
inline glm::dvec3 random_param_value(const ParamSpec& spec, std::mt19937& rng) {
  const auto [lo, hi] = test_range(spec);
  std::uniform_real_distribution<double> u(lo, hi);
  glm::dvec3 v(u(rng), u(rng), u(rng));
  if (spec.kind == ParamKind::Float) v.y = v.z = 0;
  return v;
}

inline Scene load_text(const std::string& text) {
  Result<Scene> s = load_scene_from_string(text, "test.json");
  INFO(s.error_text());
  REQUIRE(s.ok());
  return std::move(s).value();
}

// The Vulkan context of a test: lavapipe here, and validation on when PROCSDF_TEST_VALIDATION=1
// (ctest sets it). A validation error anywhere in the test fails it at the end (see
// ValidationGuard).
inline std::unique_ptr<vk::VulkanContext> make_context() {
  vk::ContextOptions options;
  const char* v = std::getenv("PROCSDF_TEST_VALIDATION");
  options.validation = v && std::string(v) == "1";
  auto context = vk::VulkanContext::create(options);
  INFO(context.error_text());
  REQUIRE(context.ok());
  return std::move(context).value();
}

inline void check_validation_clean(const vk::VulkanContext& context) {
  const auto errors = context.validation_errors();
  std::string all;
  for (const std::string& e : errors) all += e + "\n";
  INFO(all);
  CHECK(context.validation_error_count() == 0);
}

// A renderer of `scene`'s kernel (or the bench's minimal kernel, KernelKind::Minimal) at the
// scene's own size.
inline std::unique_ptr<vk::Renderer> make_renderer(vk::VulkanContext& context, const Scene& scene,
                                                   KernelKind kind = KernelKind::Render) {
  auto compiled = compile_scene(scene, GeneratorOptions{kind});
  INFO(compiled.error_text());
  REQUIRE(compiled.ok());
  auto renderer = vk::Renderer::create(context, *compiled, scene.render.width, scene.render.height);
  INFO(renderer.error_text());
  REQUIRE(renderer.ok());
  return std::move(renderer).value();
}

// Renders `scene` at its own size and sample count with debug view `view` (0 = beauty), checking
// that no sample was NaN; optionally returns the renderer's statistics.
inline ImageRGBA32F render_scene(vk::VulkanContext& context, const Scene& scene,
                                 vk::RenderStats* stats = nullptr, std::uint32_t view = 0) {
  auto renderer = make_renderer(context, scene);
  renderer->set_view(view);
  REQUIRE(renderer->render(std::uint32_t(scene.render.samples)).ok());
  auto image = renderer->read_image();
  REQUIRE(image.ok());
  if (stats) *stats = renderer->stats();
  CHECK(renderer->stats().counters[shader_interface::kCounterNanDropped] == 0);
  CHECK(renderer->stats().counters[shader_interface::kCounterLoopLimited] == 0);
  return std::move(image).value();
}

// The least-squares slope of log(y) against log(x): how an error falls with the samples.
inline double log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += std::log(x[i]) / double(x.size());
    my += std::log(y[i]) / double(y.size());
  }
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (std::log(x[i]) - mx) * (std::log(y[i]) - my);
    sxx += (std::log(x[i]) - mx) * (std::log(x[i]) - mx);
  }
  return sxy / sxx;
}

// Root-mean-square difference over the colour channels (alpha left out).
inline double rmse(const ImageRGBA32F& a, const ImageRGBA32F& b) {
  REQUIRE(a.pixels.size() == b.pixels.size());
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = double(a.pixels[i]) - double(b.pixels[i]);
    sum += d * d;
    ++n;
  }
  return std::sqrt(sum / double(n));
}

}  // namespace procsdf::test
