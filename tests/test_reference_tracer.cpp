// The CPU reference (procsdf/reference_tracer.h) held to analytic truth, and the device renderer
// held to it: every bench and sample scene of built-in types, rendered small by both, agrees
// within the noise of the two. The renderer runs at its most accurate settings (the fixed near
// hit threshold, no over-relaxation, no adaptive stopping); culling stays on, since it cannot
// change the minimum of exact fields.
#include <doctest/doctest.h>

#include <cmath>

#include "procsdf/generator.h"
#include "procsdf/reference_tracer.h"
#include "procsdf/vk/renderer.h"
#include "test_support.h"

using namespace procsdf;

namespace {

ReferenceImage reference(const Scene& scene, const ReferenceOptions& options) {
  auto r = render_reference(scene, options);
  INFO(r.error_text());
  REQUIRE(r.ok());
  CHECK(r->dropped_samples == 0);
  return std::move(r).value();
}

// How far two estimates of one image lie apart, in units of their combined standard error. Per
// colour value, z = (reference - renderer) / sqrt(var_ref + var_renderer + floor²), with the
// reference's variance of its mean from its own samples, the renderer's from the spread of its
// renders under independent seeds, and a floor of 1e-4 of the value for float rounding (a sky
// pixel has no noise at all).
struct Agreement {
  // The mean of z², each clipped at 25 (|z| = 5): ~1 when the two agree (a little above, as the
  // renderer's variance is an estimate from few seeds, which makes z heavy-tailed). The clip
  // keeps out the few values whose variance its samples underestimate: a pixel that a bright
  // sliver (the sun's edge) covers by 1% has no hit among 256 random samples one time in 13, and
  // then a variance of 0 and a z of 10 or more. A wrong model moves many values, not a few.
  double mean_z2 = 0;
  double beyond_4 = 0;  // the fraction of |z| over 4: 0.5% for Student's t with 7 degrees of freedom
  // Per channel, the summed difference over the image against its standard error: a bias spread
  // thinly over many pixels shows here; each ~N(0, 1) when the two agree (pixels are independent,
  // the channels of one pixel are not, hence one figure per channel).
  glm::dvec3 image_z{0.0};
  double worst_z = 0;
  double mean_reference = 0, mean_renderer = 0;
  std::size_t values = 0;
};

Agreement compare(const ReferenceImage& ref, const std::vector<ImageRGBA32F>& renders) {
  Agreement a;
  const double k = double(renders.size());
  glm::dvec3 sum_d(0.0), sum_var(0.0);
  double sum_z2 = 0;
  for (std::size_t i = 0; i < ref.image.pixels.size(); ++i) {
    const std::size_t c = i % 4;
    if (c == 3) continue;
    double mean = 0;
    for (const ImageRGBA32F& r : renders) mean += r.pixels[i] / k;
    double spread = 0;
    for (const ImageRGBA32F& r : renders) spread += (r.pixels[i] - mean) * (r.pixels[i] - mean);
    const double var_renderer = spread / (k - 1) / k;
    const double floor = 1e-4 * (std::abs(mean) + 1e-3);
    const double var = double(ref.variance.pixels[i]) + var_renderer + floor * floor;
    const double d = double(ref.image.pixels[i]) - mean;
    const double z = d / std::sqrt(var);
    sum_z2 += std::isnan(z) ? z : std::min(z * z, 25.0);  // a NaN stays, and fails the check
    if (!(std::abs(z) <= 4)) a.beyond_4 += 1;
    sum_d[int(c)] += d;
    sum_var[int(c)] += var;
    a.worst_z = std::max(a.worst_z, std::abs(z));  // NaN-blind here; mean_z2 carries a NaN
    a.mean_reference += ref.image.pixels[i];
    a.mean_renderer += mean;
    ++a.values;
  }
  a.mean_z2 = sum_z2 / double(a.values);
  a.beyond_4 /= double(a.values);
  a.image_z = sum_d / glm::sqrt(sum_var);
  a.mean_reference /= double(a.values);
  a.mean_renderer /= double(a.values);
  return a;
}

struct Sizes {
  int width = 24, height = 16;
  int reference_samples = 256;
  int seeds = 8, samples_per_seed = 64;
  KernelKind kind = KernelKind::Render;  // or the bench's minimal kernel
};

// The scene at a small size, rendered by both, compared. The thresholds: mean clipped z² under 2
// and at most 3% of |z| over 4 (measured: 0.78-1.19 and at most 0.8% on every scene but
// grid_thousand, whose 12x8 pixels each hold several spheres: 1.49 and 1.7%), and |image z| of
// each channel under 4 (measured: at most 2.2).
void check_agreement(Scene scene, const std::string& name, const Sizes& sizes = {}) {
  CAPTURE(name);
  scene.render.width = sizes.width;
  scene.render.height = sizes.height;
  scene.render.footprint_threshold = false;
  scene.render.relaxation = 1;
  scene.render.adaptive_threshold = 0;

  ReferenceOptions options;
  options.width = sizes.width;
  options.height = sizes.height;
  options.samples = sizes.reference_samples;
  options.seed = 1;
  const ReferenceImage ref = reference(scene, options);

  auto context = test::make_context();
  auto renderer = test::make_renderer(*context, scene, sizes.kind);
  auto compiled = compile_scene(scene, GeneratorOptions{sizes.kind});
  REQUIRE(compiled.ok());
  std::vector<ImageRGBA32F> renders;
  std::uint64_t out_of_steps = 0;
  for (int s = 0; s < sizes.seeds; ++s) {
    scene.render.seed = std::uint32_t(100 + s);
    auto params = pack_parameters(scene, *compiled);
    REQUIRE(params.ok());
    REQUIRE(renderer->update_params(*params).ok());
    renderer->reset_accumulation();
    REQUIRE(renderer->render(std::uint32_t(sizes.samples_per_seed)).ok());
    auto image = renderer->read_image();
    REQUIRE(image.ok());
    renders.push_back(std::move(image).value());
    CHECK(renderer->stats().counters[shader_interface::kCounterNanDropped] == 0);
    CHECK(renderer->stats().counters[shader_interface::kCounterLoopLimited] == 0);
    out_of_steps += renderer->stats().counters[shader_interface::kCounterStepsExhausted];
  }
  const Agreement a = compare(ref, renders);
  const double samples = double(sizes.width) * sizes.height * sizes.reference_samples;
  MESSAGE(name << ": mean clipped z² " << a.mean_z2 << ", |z| > 4 " << 100 * a.beyond_4 << "%, image z (r, g, b) " << a.image_z.x << ", " << a.image_z.y
               << ", " << a.image_z.z << ", worst |z| " << a.worst_z
               << "; image means " << a.mean_reference << " (CPU) and " << a.mean_renderer << " (renderer)"
               << "; reference samples with a ray out of steps " << ref.rays_out_of_steps << " of " << samples
               << ", renderer rays out of steps " << out_of_steps);
  CHECK(double(ref.rays_out_of_steps) <= 1e-3 * samples);
  CHECK(a.mean_z2 <= 2.0);
  CHECK(a.beyond_4 <= 0.03);
  for (int c = 0; c < 3; ++c) CHECK(std::abs(a.image_z[c]) <= 4.0);
  test::check_validation_clean(*context);
}

// A bench scene; the bench's custom files lie in samples/custom/, beside its folder.
Scene bench(const std::string& name) {
  LoadOptions load;
  load.allow_custom_outside = true;
  Result<Scene> s = load_scene_file(test::source_path("samples/bench/" + name), load);
  INFO(s.error_text());
  REQUIRE(s.ok());
  return std::move(s).value();
}

// A 12x9 image of 8 samples a pixel: enough for scenes whose every pixel is known exactly.
ReferenceOptions small_options() {
  ReferenceOptions options;
  options.width = 12;
  options.height = 9;
  options.samples = 8;
  return options;
}

// The largest |value - 1| over an image's colour values, for a scene that is 1 everywhere;
// infinity where a value is NaN.
double worst_distance_from_one(const ImageRGBA32F& image) {
  double worst = 0;
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    if (i % 4 != 3) test::keep_worst(worst, std::abs(double(image.pixels[i]) - 1.0));
  return worst;
}

}  // namespace

TEST_CASE("reference tracer: a diffuse torus of albedo 1 under a uniform sky of 1 is 1 everywhere") {
  Scene scene = test::load_text(R"({
    "camera": { "position": [0, 1.5, 3.2], "target": [0, 0, 0], "fov_y": 45 },
    "world": { "sky_top": [1, 1, 1], "sky_bottom": [1, 1, 1] },
    "render": { "max_bounces": 256 },
    "materials": { "m": { "type": "diffuse", "color": [1, 1, 1] } },
    "nodes": { "t": { "type": "torus", "major_radius": 1, "minor_radius": 0.45 },
               "o": { "type": "object", "input": "t", "material": "m" } },
    "objects": ["o"] })");
  const ReferenceImage ref = reference(scene, small_options());
  const double worst = worst_distance_from_one(ref.image);
  INFO("worst |pixel - 1| " << worst);
  CHECK(worst <= 1e-6);
  CHECK(ref.rays_out_of_steps == 0);
}

TEST_CASE("reference tracer: a clear glass sphere under a uniform sky returns the sky") {
  for (const char* ior : {"1.5", "2.4"}) {
    CAPTURE(ior);
    Scene scene = test::load_text(std::string(R"({
      "camera": { "position": [0, 1.5, 3.2], "target": [0, 0, 0], "fov_y": 45 },
      "world": { "sky_top": [1, 1, 1], "sky_bottom": [1, 1, 1] },
      "render": { "max_bounces": 256 },
      "materials": { "m": { "type": "dielectric", "color": [1, 1, 1], "ior": )") + ior + R"( } },
      "nodes": { "s": { "type": "sphere", "radius": 1.2 },
                 "o": { "type": "object", "input": "s", "material": "m" } },
      "objects": ["o"] })");
    const ReferenceImage ref = reference(scene, small_options());
    const double worst = worst_distance_from_one(ref.image);
    INFO("worst |pixel - 1| " << worst);
    CHECK(worst <= 1e-6);
  }
}

TEST_CASE("reference tracer: a crop renders the same pixels as the whole image") {
  Scene scene = test::load_sample("default.json");
  ReferenceOptions options;
  options.width = 16;
  options.height = 12;
  options.samples = 2;
  const ReferenceImage whole = reference(scene, options);
  options.crop = PixelRect{5, 3, 11, 7};
  options.threads = 1;
  const ReferenceImage part = reference(scene, options);
  REQUIRE(part.image.width == 6);
  REQUIRE(part.image.height == 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x)
      for (int c = 0; c < 3; ++c) CHECK(part.image.at(x, y)[c] == whole.image.at(x + 5, y + 3)[c]);
}

TEST_CASE("reference tracer: a scene with a custom node type is refused with its name") {
  // The Mandelbulb bench scene: the reference evaluates built-in types only.
  const Scene scene = bench("mandelbulb.json");
  auto r = render_reference(scene, ReferenceOptions{});
  REQUIRE(!r.ok());
  CHECK(r.error_text().find("custom type 'Mandelbulb'") != std::string::npos);
}

// The bench's scenes of built-in types. grid_ten and mandelbulb use custom nodes (SphereGrid, the
// Mandelbulb) and are left out; grid_thousand is grid_ten written out in 1,000 built-in spheres,
// rendered smaller since the CPU evaluates all of them at every step.
TEST_CASE("reference tracer: the bench scene glass_metal agrees with the renderer") {
  check_agreement(bench("glass_metal.json"), "glass_metal");
}

TEST_CASE("reference tracer: the bench scene lights agrees with the renderer") {
  check_agreement(bench("lights.json"), "lights");
}

TEST_CASE("reference tracer: the bench scene primitives agrees with the renderer") {
  check_agreement(bench("primitives.json"), "primitives");
}

TEST_CASE("reference tracer: the bench scene taj17 agrees with the renderer") {
  check_agreement(bench("taj17.json"), "taj17");
}

TEST_CASE("reference tracer: the bench scene grid_thousand agrees with the renderer") {
  Sizes sizes;
  sizes.width = 12;
  sizes.height = 8;
  sizes.reference_samples = 64;
  check_agreement(bench("grid_thousand.json"), "grid_thousand", sizes);
}

// Glass where its Fresnel reflectance is what the image shows: under a sky bright above and
// black below, seen from above, the paths that leave a glass surface upwards (reflected) carry the
// light and those that go through look down at black, so each pixel weighs the reflectance at its
// angle. A smooth sphere (every angle from its centre to its rim) and a rough slab, tilted.
TEST_CASE("reference tracer: smooth and rough glass under a sky bright above agree with the renderer") {
  Scene scene = test::load_text(R"({
    "camera": { "position": [0, 2.6, 3.0], "target": [0, 0, 0], "fov_y": 50 },
    "world": { "sky_top": [3, 3, 3], "sky_bottom": [0, 0, 0] },
    "render": { "max_bounces": 8 },
    "materials": { "glass": { "type": "dielectric", "color": [1, 1, 1], "ior": 1.5 },
                   "frosted": { "type": "dielectric", "color": [0.9, 0.95, 1], "ior": 1.5, "roughness": 0.3 } },
    "nodes": { "ball": { "type": "sphere", "radius": 1.0 },
               "placed_ball": { "type": "translate", "input": "ball", "offset": [-0.9, 0, 0] },
               "o_ball": { "type": "object", "input": "placed_ball", "material": "glass" },
               "slab": { "type": "box", "size": [1.6, 0.2, 1.6] },
               "tilted": { "type": "rotate_z", "input": "slab", "degrees": 35 },
               "placed_slab": { "type": "translate", "input": "tilted", "offset": [1.1, 0, 0] },
               "o_slab": { "type": "object", "input": "placed_slab", "material": "frosted" } },
    "objects": ["o_ball", "o_slab"] })");
  check_agreement(scene, "glass under a bright-above sky");
}

// The sample scenes (lights.json is the bench's).
TEST_CASE("reference tracer: the sample scene default agrees with the renderer") {
  check_agreement(test::load_sample("default.json"), "default");
}

TEST_CASE("reference tracer: the sample scene every_node agrees with the renderer") {
  check_agreement(test::load_sample("every_node.json"), "every_node");
}

TEST_CASE("reference tracer: the sample scene mirrors_and_glasses agrees with the renderer") {
  check_agreement(test::load_sample("mirrors_and_glasses.json"), "mirrors_and_glasses");
}

TEST_CASE("reference tracer: the sample scene ringed_planet agrees with the renderer") {
  check_agreement(test::load_sample("ringed_planet.json"), "ringed_planet");
}

TEST_CASE("reference tracer: the sample scene two_metal_balls agrees with the renderer") {
  check_agreement(test::load_sample("two_metal_balls.json"), "two_metal_balls");
}

// The bench's floor (kernels/minimal_kernel.glsl) traces the scene's field with diffuse bounces
// of albedo 0.5 whatever the materials, up to 4 bounces: a scene made so is the same image.
TEST_CASE("reference tracer: the bench's minimal kernel agrees with it on a scene of albedo 0.5 and 4 bounces") {
  Scene scene = test::load_text(R"({
    "procsdf": 1,
    "camera": { "position": [0, 1.2, 4.5], "target": [0, 0.6, 0], "up": [0, 1, 0], "fov_y": 40 },
    "world": { "sky_top": [0.5, 0.7, 1.0], "sky_bottom": [1, 0.9, 0.8], "sky_strength": 1 },
    "render": { "max_bounces": 4, "max_steps": 256, "max_distance": 100 },
    "materials": { "half": { "type": "diffuse", "color": [0.5, 0.5, 0.5] } },
    "nodes": {
      "ball": { "type": "box", "size": [0.5, 0.4, 0.6] },
      "round": { "type": "round", "input": "ball", "radius": 0.1 },
      "lifted": { "type": "translate", "input": "round", "offset": [0, 0.5, 0] },
      "floor": { "type": "plane", "normal": [0, 1, 0], "offset": 0 },
      "ball_obj": { "type": "object", "input": "lifted", "material": "half" },
      "floor_obj": { "type": "object", "input": "floor", "material": "half" }
    },
    "objects": ["ball_obj", "floor_obj"]
  })");
  Sizes sizes;
  sizes.kind = KernelKind::Minimal;
  check_agreement(scene, "the minimal kernel", sizes);
}

// A scene large for its camera's distance to its target: the fixed threshold (relative to that
// distance, 1e-5 here) is below what a float position resolves at the building (500 units
// away), and the threshold's floor (trace.glsl, HIT_RESOLUTION) keeps rays from running out of
// steps in front of walls and counting as misses. Without it this image leaked sky through the
// building: RMSE 0.09 against the CPU reference at 64x64.
TEST_CASE("reference tracer: ProcSDF's TajMahal - large for its camera's aim - agrees with the renderer") {
  Result<Scene> s = load_scene_file(std::string(PROCSDF_TEST_DATA_DIR) + "/procsdf-v1/TajMahal.procsdf", LoadOptions{});
  INFO(s.error_text());
  REQUIRE(s.ok());
  check_agreement(std::move(s).value(), "TajMahal");
}
