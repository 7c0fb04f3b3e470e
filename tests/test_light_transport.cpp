// Light transport on lavapipe, held to independent truth: white furnaces (energy is neither lost
// nor made), a clear glass sphere that returns the sky, next-event estimation with MIS against
// material sampling alone and the CPU reference, and error that falls like 1/sqrt(samples). Tolerances come from the
// sample count or from the measured spread of the pixels, as stated at each check.
#include <doctest/doctest.h>

#include <cmath>

#include "procsdf/generator.h"
#include "procsdf/limits.h"
#include "procsdf/reference_tracer.h"
#include "procsdf/vk/renderer.h"
#include "test_support.h"

using namespace procsdf;

namespace {

ImageRGBA32F render(vk::VulkanContext& context, const Scene& scene, vk::RenderStats* stats = nullptr) {
  return test::render_scene(context, scene, stats);
}

// A closed shape of the given material under a uniform sky of radiance 1, filling most of a
// small image.
Scene furnace_scene(const std::string& material, const std::string& shape,
                    const std::string& extra_nodes = "") {
  Scene s = test::load_text(R"({
    "camera": { "position": [0, 1.5, 3.2], "target": [0, 0, 0], "fov_y": 45 },
    "world": { "sky_top": [1, 1, 1], "sky_bottom": [1, 1, 1], "sky_strength": 1 },
    "render": { "width": 40, "height": 30, "samples": 16, "max_bounces": 256, "seed": 5 },
    "materials": { "m": )" + material + R"( },
    "nodes": { )" + extra_nodes + R"( "shape": )" + shape + R"(, "obj": { "type": "object", "input": "shape", "material": "m" } },
    "objects": ["obj"] })");
  return s;
}

const char* kTorus = R"({ "type": "torus", "major_radius": 1, "minor_radius": 0.45 })";

// Without roulette, every path that escapes carries exactly 1: any pixel off 1 by more than float
// rounding is energy lost or made.
void check_exactly_one(const ImageRGBA32F& image, const vk::RenderStats& stats) {
  double worst = 0;
  for (std::size_t i = 0; i < image.pixels.size(); i += 4)
    for (int c = 0; c < 3; ++c) test::keep_worst(worst, std::abs(double(image.pixels[i + c]) - 1.0));
  INFO("worst |pixel - 1| = " << worst << ", paths cut by the bounce limit: "
                              << stats.counters[shader_interface::kCounterBouncesExhausted]);
  CHECK(stats.counters[shader_interface::kCounterBouncesExhausted] == 0);
  CHECK(worst < 1e-4);
}

double mean_channel(const ImageRGBA32F& image, int c = 0) {
  double sum = 0;
  for (std::size_t i = 0; i < image.pixels.size(); i += 4) sum += image.pixels[i + c];
  return sum / double(image.pixels.size() / 4);
}

// The Lights sample at a small size, with the given samples and seed.
Scene small_lights(int width, int height, int samples, std::uint32_t seed) {
  Scene scene = test::load_sample("lights.json");
  scene.render.width = width;
  scene.render.height = height;
  scene.render.samples = samples;
  scene.render.seed = seed;
  return scene;
}

}  // namespace

TEST_CASE("light transport: white furnace - a concave diffuse torus of albedo 1 gives 1 everywhere") {
  auto context = test::make_context();
  Scene scene = furnace_scene(R"({ "type": "diffuse", "color": [1, 1, 1] })", kTorus);
  scene.render.russian_roulette = false;
  vk::RenderStats stats;
  check_exactly_one(render(*context, scene, &stats), stats);

  // With roulette the paths are cut at random and survivors reweighted: the mean stays 1. Each
  // pixel's value has a spread we measure from the image itself; the image mean must lie within
  // 5 standard errors of 1.
  scene.render.russian_roulette = true;
  scene.render.samples = 32;
  const ImageRGBA32F rr = render(*context, scene);
  const double mean = mean_channel(rr);
  double var = 0;
  for (std::size_t i = 0; i < rr.pixels.size(); i += 4) var += (rr.pixels[i] - mean) * (rr.pixels[i] - mean);
  const double pixels = double(rr.pixels.size() / 4);
  const double standard_error = std::sqrt(var / (pixels - 1) / pixels);
  INFO("mean " << mean << ", standard error " << standard_error);
  CHECK(standard_error > 0);  // roulette really ran
  CHECK(std::abs(mean - 1.0) <= 5 * standard_error);
  test::check_validation_clean(*context);
}

TEST_CASE("light transport: white furnace - a mirror of colour 1 gives 1 everywhere") {
  auto context = test::make_context();
  // Two blended spheres: concave at the neck, and convex silhouettes where grazing rays must not
  // be taken as hits on the far side (which would trap a mirror's path inside it).
  Scene scene = furnace_scene(R"({ "type": "metal", "color": [1, 1, 1], "roughness": 0 })",
                              R"({ "type": "smooth_union", "inputs": ["a", "b"], "k": 0.4 })",
                              R"("a0": { "type": "sphere", "radius": 0.8 },
                                 "a": { "type": "translate", "input": "a0", "offset": [-0.6, 0, 0] },
                                 "b": { "type": "translate", "input": "a0", "offset": [0.6, 0, 0] },)");
  scene.render.russian_roulette = false;
  vk::RenderStats stats;
  check_exactly_one(render(*context, scene, &stats), stats);
  test::check_validation_clean(*context);
}

TEST_CASE("light transport: a clear glass sphere under a uniform sky returns the sky") {
  auto context = test::make_context();
  for (const char* ior : {"1.5", "2.4", "1.0"}) {
    CAPTURE(ior);
    Scene scene = furnace_scene(std::string(R"({ "type": "dielectric", "color": [1, 1, 1], "ior": )") + ior + " }",
                                R"({ "type": "sphere", "radius": 1.2 })");
    scene.render.russian_roulette = false;
    // A ray that enters near grazing meets the inside at the same angle every time, where
    // Fresnel reflects nearly all: it escapes after a geometric number of reflections, of mean
    // 1 / (1 - R), which near the silhouette outlasts any bounce limit now and then. Such a cut
    // path carries no light yet, and is given the sky's 1 as if it had escaped
    // (debug_bounces_color), so every other path is still checked to be exactly 1; the cut ones
    // must stay few.
    scene.render.max_bounces = limits::kMaxBounces;
    scene.render.debug_bounces_color = glm::dvec3(1.0);
    vk::RenderStats stats;
    const ImageRGBA32F image = render(*context, scene, &stats);
    double worst = 0;
    for (std::size_t i = 0; i < image.pixels.size(); i += 4)
      for (int c = 0; c < 3; ++c) test::keep_worst(worst, std::abs(double(image.pixels[i + c]) - 1.0));
    const std::uint32_t cut = stats.counters[shader_interface::kCounterBouncesExhausted];
    INFO("worst |pixel - 1| = " << worst << ", paths cut by the bounce limit: " << cut);
    CHECK(worst < 1e-4);
    CHECK(cut <= std::uint32_t(scene.render.width * scene.render.height * scene.render.samples) / 1000);
  }
  test::check_validation_clean(*context);
}

TEST_CASE("light transport: next-event estimation with MIS cuts the error of the Lights scene 4x") {
  auto context = test::make_context();
  // The reference: many samples, another seed, so its noise is independent of the test renders.
  const ImageRGBA32F reference = render(*context, small_lights(64, 40, 1024, 1000));
  Scene scene = small_lights(64, 40, 16, 1);
  const ImageRGBA32F with_nee = render(*context, scene);
  scene.render.next_event_estimation = false;
  const ImageRGBA32F without = render(*context, scene);
  const double e_nee = test::rmse(with_nee, reference), e_plain = test::rmse(without, reference);
  INFO("RMSE at 16 samples: with NEE+MIS " << e_nee << ", material sampling only " << e_plain);
  CHECK(e_plain >= 4 * e_nee);
  // Both estimate the same image: their means agree with the reference's.
  CHECK(mean_channel(with_nee) == doctest::Approx(mean_channel(reference)).epsilon(0.05));
  // And the reference is the truth: its mean agrees with the independent CPU path tracer's
  // (procsdf/reference_tracer.h) within 4 standard errors of the CPU's mean, measured from its
  // samples (the 1,024-sample render's own noise is a small part of it, and is left out).
  ReferenceOptions cpu;
  cpu.width = 64;
  cpu.height = 40;
  cpu.samples = 32;
  const Result<ReferenceImage> truth = render_reference(scene, cpu);
  REQUIRE(truth.ok());
  double variance_of_mean = 0;
  for (std::size_t i = 0; i < truth->variance.pixels.size(); i += 4) variance_of_mean += truth->variance.pixels[i];
  const double pixels = double(truth->variance.pixels.size() / 4);
  const double standard_error = std::sqrt(variance_of_mean) / pixels;
  MESSAGE("red mean: renderer " << mean_channel(reference) << ", CPU reference " << mean_channel(truth->image)
                                << " +- " << standard_error);
  CHECK(truth->dropped_samples == 0);
  CHECK(std::abs(mean_channel(reference) - mean_channel(truth->image)) <= 4 * standard_error);
  test::check_validation_clean(*context);
}

TEST_CASE("light transport: error against a converged reference falls like 1/sqrt(samples)") {
  auto context = test::make_context();
  const ImageRGBA32F reference = render(*context, small_lights(48, 30, 4096, 77));
  Scene scene = small_lights(48, 30, 4096, 77);
  // The slope of log(RMSE) against log(samples), over 8 to 128 samples.
  std::vector<double> samples, errors;
  scene.render.seed = 1;
  for (int n : {8, 16, 32, 64, 128}) {
    scene.render.samples = n;
    samples.push_back(double(n));
    errors.push_back(test::rmse(render(*context, scene), reference));
  }
  const double slope = test::log_slope(samples, errors);
  INFO("fitted slope " << slope);
  CHECK(slope >= -0.6);
  CHECK(slope <= -0.4);
  test::check_validation_clean(*context);
}
