// Adaptive sampling (render.adaptive_threshold): converged pixels stop taking samples, the
// decision depends on nothing but the pixel's own samples, and the image keeps to its threshold
// against a converged reference.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "procsdf/generator.h"
#include "procsdf/scene.h"
#include "test_support.h"

namespace procsdf {
namespace {

namespace si = shader_interface;

// A diffuse sphere on a diffuse ground under the sky: the sky's pixels are exact from the first
// sample, the lit surfaces are noisy.
Scene sphere_under_sky(int width, int height, double threshold, int min_samples) {
  Scene s = test::load_text(R"({"procsdf": 1,
    "camera": {"position": [0, 0.8, 4], "target": [0, 0.3, 0], "fov_y": 45},
    "render": {"width": 48, "height": 32, "samples": 64, "max_bounces": 4},
    "materials": {"clay": {"type": "diffuse", "color": [0.8, 0.6, 0.4]},
                  "floor": {"type": "diffuse", "color": [0.5, 0.5, 0.5]}},
    "nodes": {"ball": {"type": "sphere", "radius": 0.6},
              "ground": {"type": "plane", "offset": -0.6},
              "o1": {"type": "object", "input": "ball", "material": "clay"},
              "o2": {"type": "object", "input": "ground", "material": "floor"}},
    "objects": ["o1", "o2"]})");
  s.render.width = width;
  s.render.height = height;
  s.render.adaptive_threshold = threshold;
  s.render.adaptive_min_samples = min_samples;
  return s;
}

struct Rendered {
  ImageRGBA32F accumulation;  // raw sums: rgb, count
  vk::RenderStats stats;
};

Rendered render_raw(vk::VulkanContext& context, const Scene& scene, std::uint32_t samples,
                    std::uint32_t samples_per_pass = 0) {
  auto renderer = test::make_renderer(context, scene);
  vk::RenderCallbacks callbacks;
  callbacks.samples_per_pass = samples_per_pass;
  REQUIRE(renderer->render(samples, callbacks).ok());
  auto raw = renderer->read_accumulation();
  REQUIRE(raw.ok());
  return {std::move(raw).value(), renderer->stats()};
}

// A pixel stops when its test passes at two checkpoints in a row: at 2 min_samples at the earliest.
TEST_CASE("adaptive sampling: sky pixels stop at twice min_samples - noisy ones go on - and the skipped count adds up") {
  auto context = test::make_context();
  const Scene scene = sphere_under_sky(48, 32, 0.03, 8);
  const std::uint32_t samples = 128;
  const Rendered r = render_raw(*context, scene, samples);
  std::size_t at_first = 0, at_full = 0;
  double taken = 0;
  for (std::size_t i = 0; i < r.accumulation.pixels.size(); i += 4) {
    const float n = r.accumulation.pixels[i + 3];
    CHECK(n >= 16);
    CHECK(n <= float(samples));
    // Tested at 8, 16, 32, ...: a pixel stops at one of those (16 on) or takes every sample.
    const float doublings = std::log2(n / 8.0f);
    CHECK((n == float(samples) || doublings == std::round(doublings)));
    at_first += n == 16;
    at_full += n == float(samples);
    taken += n;
  }
  const std::size_t pixels = r.accumulation.pixels.size() / 4;
  MESSAGE(at_first << " pixels stopped at 16 samples, " << at_full << " took all " << samples << ", of " << pixels);
  // The top rows are sky: they stop first.
  for (int x = 0; x < 48; ++x) CHECK(r.accumulation.pixels[std::size_t(x) * 4 + 3] == 16.0f);
  CHECK(at_first >= pixels / 8);
  CHECK(at_full >= 1);  // some lit pixels never get there at this threshold
  CHECK(double(r.stats.counters[si::kCounterAdaptiveSkipped]) == double(pixels) * samples - taken);
  CHECK(r.stats.counters[si::kCounterNanDropped] == 0);
  test::check_validation_clean(*context);
}

TEST_CASE("adaptive sampling: off - every pixel takes every sample") {
  auto context = test::make_context();
  const Rendered r = render_raw(*context, sphere_under_sky(24, 16, 0, 8), 20);
  for (std::size_t i = 3; i < r.accumulation.pixels.size(); i += 4) CHECK(r.accumulation.pixels[i] == 20.0f);
  CHECK(r.stats.counters[si::kCounterAdaptiveSkipped] == 0);
}

TEST_CASE("adaptive sampling: which samples a pixel takes does not depend on how passes are split") {
  auto context = test::make_context();
  const Scene scene = sphere_under_sky(32, 24, 0.05, 4);
  const Rendered whole = render_raw(*context, scene, 48, 48);
  const Rendered split = render_raw(*context, scene, 48, 5);
  REQUIRE(whole.accumulation.pixels.size() == split.accumulation.pixels.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < whole.accumulation.pixels.size(); ++i)
    differing += whole.accumulation.pixels[i] != split.accumulation.pixels[i];
  CHECK(differing == 0);
  CHECK(whole.stats.counters[si::kCounterAdaptiveSkipped] > 0);
  CHECK(whole.stats.counters[si::kCounterAdaptiveSkipped] == split.stats.counters[si::kCounterAdaptiveSkipped]);
}

// Each pixel stops when its estimated standard error is under the threshold relative to its
// mean, so the relative MSE of the image against a converged reference is about threshold^2.
// Allowed: twice that (the estimate of each pixel's error is itself noisy, and a pixel may stop
// on a run of samples that agree by chance), with far fewer samples than the uniform render.
TEST_CASE("adaptive sampling: the image keeps to its threshold against a converged reference with fewer samples") {
  auto context = test::make_context();
  const double threshold = 0.05;
  const Scene adaptive = sphere_under_sky(48, 32, threshold, 16);
  Scene reference_scene = sphere_under_sky(48, 32, 0, 16);
  reference_scene.render.seed = 977;
  const Rendered reference = render_raw(*context, reference_scene, 4096);
  auto relmse_of = [&](const Rendered& r) {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < r.accumulation.pixels.size(); i += 4)
      for (std::size_t c = 0; c < 3; ++c) {
        const double x = r.accumulation.pixels[i + c] / r.accumulation.pixels[i + 3];
        const double ref = reference.accumulation.pixels[i + c] / reference.accumulation.pixels[i + 3];
        sum += (x - ref) * (x - ref) / (ref * ref + 0.01);
        ++n;
      }
    return sum / double(n);
  };
  const std::uint32_t samples = 2048;
  const Rendered r = render_raw(*context, adaptive, samples);
  double taken = 0;
  for (std::size_t i = 3; i < r.accumulation.pixels.size(); i += 4) taken += r.accumulation.pixels[i];
  const double pixels = double(r.accumulation.pixels.size() / 4);
  const double fraction = taken / (pixels * samples);
  // Every pixel takes at least min_samples: the uniform render at that count is the floor that
  // the extra samples, spent where the error was, must clearly improve on.
  const Rendered floor = render_raw(*context, sphere_under_sky(48, 32, 0, 16), 16);
  const double relmse = relmse_of(r), floor_relmse = relmse_of(floor);
  MESSAGE("relMSE " << relmse << " (threshold^2 " << threshold * threshold << ", 16 samples everywhere "
                    << floor_relmse << "), " << fraction << " of the uniform render's samples");
  CHECK(relmse <= 2 * threshold * threshold);
  CHECK(relmse < floor_relmse / 2);
  CHECK(fraction < 0.5);
}

TEST_CASE("adaptive sampling: its settings are parameters - a change never recompiles - and bad values are located errors") {
  const Scene a = sphere_under_sky(24, 16, 0, 8);
  Scene b = a;
  b.render.adaptive_threshold = 0.02;
  b.render.adaptive_min_samples = 32;
  auto ca = compile_scene(a);
  auto cb = compile_scene(b);
  REQUIRE(ca.ok());
  REQUIRE(cb.ok());
  CHECK(ca->source == cb->source);
  CHECK(ca->params != cb->params);

  for (const char* bad : {R"("adaptive_threshold": -0.1)", R"("adaptive_threshold": 2)", R"("adaptive_min_samples": 1)"}) {
    CAPTURE(bad);
    const std::string text = std::string(R"({"procsdf": 1,
      "render": {)") + bad + R"(},
      "materials": {"c": {"type": "diffuse"}},
      "nodes": {"s": {"type": "sphere"}, "o": {"type": "object", "input": "s", "material": "c"}},
      "objects": ["o"]})";
    const auto loaded = load_scene_from_string(text, "adaptive.json");
    REQUIRE_FALSE(loaded.ok());
    CHECK(loaded.error_text().find("adaptive.json:2:") != std::string::npos);
    CHECK(loaded.error_text().find("adaptive") != std::string::npos);
  }
}

}  // namespace
}  // namespace procsdf
