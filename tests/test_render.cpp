// Image tests on lavapipe against independent truth (tier c of STYLE.md): analytic radiance of a
// diffuse sphere under a graded sky, parameter edits that reach the image without a new pipeline,
// and determinism. Tolerances come from the sample count, as stated next to each check.
#include <doctest/doctest.h>

#include <cmath>

#include "procsdf/generator.h"
#include "procsdf/vk/renderer.h"
#include "test_support.h"

using namespace procsdf;

namespace {

// A diffuse sphere of albedo 0.5 and radius 1 at `centre`, under a sky graded from 0 (looking
// down) to 1 (looking up), seen by a camera 4 units away.
std::string sky_test_scene(glm::dvec3 centre, int size, int samples) {
  char buf[1400];
  std::snprintf(buf, sizeof buf, R"({
    "camera": { "position": [%.17g, %.17g, %.17g], "target": [%.17g, %.17g, %.17g], "fov_y": 40 },
    "world": { "sky_top": [1, 1, 1], "sky_bottom": [0, 0, 0], "sky_strength": 1 },
    "render": { "width": %d, "height": %d, "samples": %d, "max_bounces": 4, "seed": 3 },
    "materials": { "half": { "type": "diffuse", "color": [0.5, 0.5, 0.5] } },
    "nodes": {
      "ball": { "type": "sphere", "radius": 1 },
      "placed": { "type": "translate", "input": "ball", "offset": [%.17g, %.17g, %.17g] },
      "obj": { "type": "object", "input": "placed", "material": "half" }
    },
    "objects": ["obj"]
  })", centre.x + 0.3, centre.y + 0.8, centre.z + 4.0, centre.x, centre.y, centre.z, size, size,
                samples, centre.x, centre.y, centre.z);
  return buf;
}

// The exact pixel value, in double: the box-filtered average over a 16x16 grid in the pixel of
// 0.25 (1 + 2/3 n_y) where the ray hits the sphere (one bounce of a cosine-weighted albedo-0.5
// surface under a sky linear in y), and (1 + d_y) / 2 where it sees the sky.
double analytic_pixel(const Scene& s, glm::dvec3 centre, int i, int j, bool* fully_on_sphere) {
  const Camera& c = s.camera;
  const glm::dvec3 f = glm::normalize(c.target - c.position);
  const glm::dvec3 r = glm::normalize(glm::cross(f, c.up));
  const glm::dvec3 u = glm::cross(r, f);
  const double t = std::tan(c.fov_y * 0.5 * M_PI / 180.0);
  const int w = s.render.width, h = s.render.height;
  double sum = 0;
  int hits = 0;
  const int grid = 16;
  for (int a = 0; a < grid; ++a)
    for (int b = 0; b < grid; ++b) {
      const double x = 2.0 * (i + (a + 0.5) / grid) / w - 1.0;
      const double y = 1.0 - 2.0 * (j + (b + 0.5) / grid) / h;
      const glm::dvec3 d = glm::normalize(f + x * t * (double(w) / h) * r + y * t * u);
      const glm::dvec3 oc = c.position - centre;
      const double bq = glm::dot(oc, d), cq = glm::dot(oc, oc) - 1.0;
      const double disc = bq * bq - cq;
      if (disc >= 0 && -bq - std::sqrt(disc) > 0) {
        const glm::dvec3 n = glm::normalize(oc + (-bq - std::sqrt(disc)) * d);
        sum += 0.25 * (1.0 + 2.0 / 3.0 * n.y);
        ++hits;
      } else {
        sum += 0.5 * (1.0 + d.y);
      }
    }
  *fully_on_sphere = hits == grid * grid;
  return sum / (grid * grid);
}

ImageRGBA32F render(vk::VulkanContext& context, const Scene& scene) {
  return test::render_scene(context, scene);
}

void check_sky_gradient(glm::dvec3 centre) {
  auto context = test::make_context();
  const int size = 64, samples = 256;
  const Scene scene = test::load_text(sky_test_scene(centre, size, samples));
  const ImageRGBA32F image = render(*context, scene);
  // Every sample value lies in [0, 1] (albedo 0.5 times a sky in [0, 1], or the sky itself), so
  // its standard deviation is at most sigma = 0.5 and a pixel's mean of N samples has a standard
  // error of at most sigma / sqrt(N). Per pixel we allow 5 standard errors; over the image the
  // root-mean-square error must stay below one (the true per-pixel deviations are smaller still).
  const double sigma = 0.5;
  const double per_pixel = 5.0 * sigma / std::sqrt(double(samples));
  double squared = 0, worst = 0;
  // Pixels wholly on the sphere, in three bands of n_y (expected value below 0.194: n_y < -1/3;
  // above 0.306: n_y > 1/3). Pixels are independent (each has its own scramble), so a band's
  // mean error has a standard error of at most sigma / sqrt(N * pixels): a brightness or slope
  // bias of a few percent fails here even when each pixel alone is within its noise.
  double band_error[3] = {0, 0, 0};
  int band_pixels[3] = {0, 0, 0};
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      bool on_sphere = false;
      const double expected = analytic_pixel(scene, centre, i, j, &on_sphere);
      for (int ch = 0; ch < 3; ++ch) {
        const double err = double(image.at(i, j)[ch]) - expected;
        test::keep_worst(worst, std::abs(err));
        squared += err * err;
      }
      if (on_sphere) {
        const int band = expected < 0.25 * (1 - 2.0 / 9) ? 0 : expected > 0.25 * (1 + 2.0 / 9) ? 2 : 1;
        band_error[band] += double(image.at(i, j)[0]) - expected;
        ++band_pixels[band];
      }
    }
  const double rms = std::sqrt(squared / (3.0 * size * size));
  INFO("worst pixel error " << worst << " (allowed " << per_pixel << "), rms " << rms);
  CHECK(worst <= per_pixel);
  CHECK(rms <= sigma / std::sqrt(double(samples)));
  for (int b = 0; b < 3; ++b) {
    CAPTURE(b);
    REQUIRE(band_pixels[b] > 50);  // the sphere fills a good part of the frame
    const double mean = band_error[b] / band_pixels[b];
    const double allowed = 5.0 * sigma / std::sqrt(double(samples) * band_pixels[b]);
    INFO("band mean error " << mean << " over " << band_pixels[b] << " pixels, allowed " << allowed);
    CHECK(std::abs(mean) <= allowed);
  }
  test::check_validation_clean(*context);
}

}  // namespace

TEST_CASE("render: a diffuse sphere under a graded sky matches 0.25 (1 + 2/3 n_y)") {
  check_sky_gradient(glm::dvec3(0.0));
}

TEST_CASE("render: the sky-gradient sphere away from the origin matches too") {
  check_sky_gradient(glm::dvec3(0.0, 3.0, -5.0));
}

TEST_CASE("render: a parameter edit changes the image without a new pipeline") {
  auto context = test::make_context();
  Scene scene = test::load_sample("default.json");
  scene.render.width = 48;
  scene.render.height = 36;
  auto compiled = compile_scene(scene);
  REQUIRE(compiled.ok());
  auto renderer = vk::Renderer::create(*context, *compiled, 48, 36);
  REQUIRE(renderer.ok());
  vk::Renderer& r = **renderer;
  REQUIRE(r.render(4).ok());
  const ImageRGBA32F before = r.read_image().value();
  REQUIRE(r.pipelines_created() == 1);

  // A colour, a radius and the camera: all buffer writes.
  REQUIRE(set_parameter(scene, "clay", "color", glm::dvec3(0.1, 0.8, 0.1)).ok());
  REQUIRE(set_parameter(scene, "ball", "radius", glm::dvec3(0.4)).ok());
  scene.camera.position.x += 0.3;
  auto params = pack_parameters(scene, *compiled);
  REQUIRE(params.ok());
  REQUIRE(r.update_params(*params).ok());
  REQUIRE(r.render(4).ok());
  const ImageRGBA32F after = r.read_image().value();
  CHECK(r.pipelines_created() == 1);
  CHECK(r.samples_done() == 4);  // the edit restarted accumulation

  // The centre pixel was the clay sphere; now it is greener.
  const float* c0 = before.at(24, 18);
  const float* c1 = after.at(24, 18);
  CHECK(c0[0] > c0[1]);
  CHECK(c1[1] > c1[0]);

  // The same structure through set_program is also only a buffer write.
  auto recompiled = compile_scene(scene);
  REQUIRE(recompiled.ok());
  REQUIRE(r.set_program(*recompiled).ok());
  CHECK(r.pipelines_created() == 1);
  test::check_validation_clean(*context);
}

// A render of a debug view compiles the debug pipeline before its first pass (the warm-up), not
// in it: a renderer made in that view has both pipelines at once, and its passes add none.
TEST_CASE("render: a renderer made in a debug view has that view's pipeline before its first pass") {
  auto context = test::make_context();
  Scene scene = test::load_sample("default.json");
  auto compiled = compile_scene(scene);
  REQUIRE(compiled.ok());
  vk::RendererOptions options;
  options.view = 1;  // normals
  auto renderer = vk::Renderer::create(*context, *compiled, 24, 16, options);
  REQUIRE(renderer.ok());
  vk::Renderer& r = **renderer;
  CHECK(r.pipelines_created() == 2);  // the beauty pipeline, and the debug views', made and warmed
  REQUIRE(r.render(2).ok());
  CHECK(r.pipelines_created() == 2);
  CHECK(r.stats().first_dispatch_ms > 0);
  test::check_validation_clean(*context);
}

TEST_CASE("render: the same scene and seed give the same image - another seed does not") {
  auto context = test::make_context();
  Scene scene = test::load_sample("default.json");
  scene.render.width = 40;
  scene.render.height = 30;
  scene.render.samples = 3;
  const ImageRGBA32F a = render(*context, scene);
  const ImageRGBA32F b = render(*context, scene);
  CHECK(a.pixels == b.pixels);
  scene.render.seed += 1;
  const ImageRGBA32F c = render(*context, scene);
  CHECK(a.pixels != c.pixels);
  test::check_validation_clean(*context);
}

TEST_CASE("render: the every-node sample renders with no NaN and finite pixels") {
  auto context = test::make_context();
  Scene scene = test::load_sample("every_node.json");
  scene.render.width = 48;
  scene.render.height = 36;
  scene.render.samples = 4;
  const ImageRGBA32F image = render(*context, scene);
  for (float v : image.pixels) REQUIRE(std::isfinite(v));
  test::check_validation_clean(*context);
}

namespace {

ImageRGBA32F render_view(vk::VulkanContext& context, const Scene& scene, std::uint32_t view) {
  return test::render_scene(context, scene, nullptr, view);
}

}  // namespace

TEST_CASE("render: the normals and depth views show the analytic sphere's normal and distance") {
  auto context = test::make_context();
  const int size = 48, samples = 64;
  const glm::dvec3 centre(0.0);
  Scene scene = test::load_text(sky_test_scene(centre, size, samples));
  const ImageRGBA32F normals = render_view(*context, scene, 1);
  const ImageRGBA32F depth = render_view(*context, scene, 2);
  const Camera& c = scene.camera;
  const glm::dvec3 f = glm::normalize(c.target - c.position);
  const glm::dvec3 r = glm::normalize(glm::cross(f, c.up));
  const glm::dvec3 u = glm::cross(r, f);
  const double t = std::tan(c.fov_y * 0.5 * M_PI / 180.0);
  int checked = 0;
  double worst_normal = 0, worst_depth = 0;
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      // The pixel-averaged normal and depth of the analytic sphere (16x16 grid, in double), for
      // pixels wholly on the sphere: the views average their samples over the pixel too.
      glm::dvec3 mean_n(0.0);
      double mean_t = 0, min_cos = 1;
      int hits = 0;
      for (int a = 0; a < 16; ++a)
        for (int b = 0; b < 16; ++b) {
          const double x = 2.0 * (i + (a + 0.5) / 16) / size - 1.0, y = 1.0 - 2.0 * (j + (b + 0.5) / 16) / size;
          const glm::dvec3 d = glm::normalize(f + x * t * r + y * t * u);
          const glm::dvec3 oc = c.position - centre;
          const double bq = glm::dot(oc, d), q = glm::dot(oc, oc) - 1.0;
          if (bq * bq - q < 0) continue;
          const double hit = -bq - std::sqrt(bq * bq - q);
          const glm::dvec3 n = glm::normalize(oc + hit * d);
          mean_n += n;
          mean_t += hit;
          min_cos = std::min(min_cos, -glm::dot(n, d));
          ++hits;
        }
      // Grazing pixels are left out: there a ray stops up to threshold / cos short of the surface
      // and shades the normal of the surface point nearest to where it stopped.
      if (hits != 256 || min_cos < 0.5) continue;
      mean_n /= 256.0;
      mean_t /= 256.0;
      for (int ch = 0; ch < 3; ++ch)
        test::keep_worst(worst_normal, std::abs((2.0 * normals.at(i, j)[ch] - 1.0) - mean_n[ch]));
      // The hit threshold: a quarter of the pixel's footprint at the hit, up to twice that along
      // the ray at cos 0.5, in depth-view units (1 / max_distance).
      const double threshold = 0.25 * 2.0 * t / size * mean_t;
      test::keep_worst(worst_depth, (std::abs(depth.at(i, j)[0] - (1.0 - mean_t / scene.render.max_distance)) *
                                     scene.render.max_distance) / (2.0 * threshold));
      ++checked;
    }
  // 64 samples of a normal that varies by at most about 0.15 across a pixel (at cos 0.5) leave a
  // sampling error below 0.15 / sqrt(12 * 64) = 0.006, and stopping within the threshold turns
  // the normal by about threshold / radius = 0.008; allow 0.02. Depth: within its bound above.
  INFO("worst normal error " << worst_normal << ", worst depth error in thresholds " << worst_depth);
  CHECK(checked > 300);
  CHECK(worst_normal <= 0.02);
  CHECK(worst_depth <= 1.0);
  test::check_validation_clean(*context);
}

TEST_CASE("render: depth of field blurs what is off the focus plane and keeps what is on it") {
  auto context = test::make_context();
  // A small bright sphere on the focus plane and one far behind it, under a black sky.
  Scene scene = test::load_text(R"({
    "camera": { "position": [0, 0, 5], "target": [0, 0, 0], "fov_y": 30, "aperture": 0.4, "focus_distance": 5 },
    "world": { "sky_top": [0, 0, 0], "sky_bottom": [0, 0, 0] },
    "render": { "width": 64, "height": 32, "samples": 64, "max_bounces": 1 },
    "materials": { "lamp": { "type": "emissive", "color": [1, 1, 1], "strength": 1 } },
    "nodes": {
      "near": { "type": "sphere", "radius": 0.3 },
      "near_at": { "type": "translate", "input": "near", "offset": [-0.7, 0, 0] },
      "far": { "type": "sphere", "radius": 1.2 },
      "far_at": { "type": "translate", "input": "far", "offset": [4.5, 0, -15] },
      "a": { "type": "object", "input": "near_at", "material": "lamp" },
      "b": { "type": "object", "input": "far_at", "material": "lamp" }
    },
    "objects": ["a", "b"] })");
  const ImageRGBA32F blurred = render(*context, scene);
  scene.camera.aperture = 0;
  const ImageRGBA32F sharp = render(*context, scene);
  // The fraction of partly covered pixels (0.05 < value < 0.95) in each half of the image: the
  // in-focus sphere (left half) keeps its thin edge; the far one (right half) gets a wide one.
  auto soft_pixels = [](const ImageRGBA32F& im, int x0, int x1) {
    int n = 0;
    for (int j = 0; j < im.height; ++j)
      for (int i = x0; i < x1; ++i)
        if (im.at(i, j)[0] > 0.05f && im.at(i, j)[0] < 0.95f) ++n;
    return n;
  };
  const int half = scene.render.width / 2;
  INFO("left (in focus): " << soft_pixels(sharp, 0, half) << " -> " << soft_pixels(blurred, 0, half)
                           << "; right (far): " << soft_pixels(sharp, half, 64) << " -> "
                           << soft_pixels(blurred, half, 64));
  CHECK(soft_pixels(blurred, 0, half) <= soft_pixels(sharp, 0, half) + 6);
  CHECK(soft_pixels(blurred, half, 64) >= 2 * soft_pixels(sharp, half, 64) + 10);
  // The lens moves light around but keeps it: the total brightness of each half is the same.
  double sum_sharp = 0, sum_blurred = 0;
  for (std::size_t k = 0; k < sharp.pixels.size(); k += 4) {
    sum_sharp += sharp.pixels[k];
    sum_blurred += blurred.pixels[k];
  }
  CHECK(sum_blurred == doctest::Approx(sum_sharp).epsilon(0.05));
  test::check_validation_clean(*context);
}
