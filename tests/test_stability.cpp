// The numerical stress suite (issue 7): a scene far from the origin and at tiny and huge scales
// renders as at home; thin features and grazing rays leave no holes against a CPU reference in
// double precision; degenerate parameters give a defined image. Every render here also checks
// that no sample was NaN (test::render_scene).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <glm/glm.hpp>

#include "procsdf/cpu_field.h"
#include "procsdf/node_table.h"
#include "procsdf/type_registry.h"
#include "test_support.h"

namespace procsdf {
namespace {

constexpr std::uint32_t kStepsView = 3;
constexpr std::uint32_t kAlbedoView = 4;

std::string vec(const glm::dvec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "[%.17g, %.17g, %.17g]", v.x, v.y, v.z);
  return buf;
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A small scene of every kind of surface (ground, diffuse, metal, glass, a lamp), with each
// shape under translate(offset) ∘ scale(factor): world = offset + factor · local, and the camera
// and max_distance moved and scaled with it. Every (offset, factor) has the same structure.
Scene placed_scene(glm::dvec3 offset, double factor, std::uint32_t seed = 1) {
  const auto at = [&](glm::dvec3 local) { return vec(offset + factor * local); };
  std::string nodes;
  std::string objects;
  const auto shape = [&](const std::string& name, const std::string& primitive, glm::dvec3 local,
                         const std::string& material) {
    nodes += "\"" + name + "\": " + primitive + ",\n";
    nodes += "\"" + name + "_at\": {\"type\": \"translate\", \"input\": \"" + name + "\", \"offset\": " + vec(local) + "},\n";
    nodes += "\"" + name + "_scaled\": {\"type\": \"scale\", \"input\": \"" + name + "_at\", \"factor\": " + num(factor) + "},\n";
    nodes += "\"" + name + "_moved\": {\"type\": \"translate\", \"input\": \"" + name + "_scaled\", \"offset\": " + vec(offset) + "},\n";
    nodes += "\"" + name + "_object\": {\"type\": \"object\", \"input\": \"" + name + "_moved\", \"material\": \"" + material + "\"},\n";
    objects += std::string(objects.empty() ? "" : ", ") + "\"" + name + "_object\"";
  };
  shape("ground", R"({"type": "plane", "normal": [0, 1, 0], "offset": 0})", {0, 0, 0}, "clay");
  shape("ball", R"({"type": "sphere", "radius": 0.6})", {-1.1, 0.6, 0}, "steel");
  shape("crate", R"({"type": "round_box", "size": [0.9, 0.9, 0.9], "radius": 0.05})", {0.1, 0.45, -0.6}, "clay");
  shape("ring", R"({"type": "torus", "major_radius": 0.5, "minor_radius": 0.12})", {1.2, 0.5, 0.3}, "glass");
  shape("lamp", R"({"type": "sphere", "radius": 0.3})", {0.5, 2.2, 1.0}, "lamp");
  nodes.resize(nodes.size() - 2);  // the last ",\n"
  const std::string text = R"({"procsdf": 1,
    "camera": {"position": )" + at({0.3, 1.4, 4.5}) + R"(, "target": )" + at({0, 0.4, 0}) + R"(, "fov_y": 40},
    "render": {"width": 64, "height": 48, "samples": 16, "max_bounces": 4, "max_distance": )" +
                           num(100 * factor) + R"(, "seed": )" + std::to_string(seed) + R"(},
    "materials": {
      "clay": {"type": "diffuse", "color": [0.7, 0.5, 0.4]},
      "steel": {"type": "metal", "color": [0.9, 0.9, 0.9], "roughness": 0.1},
      "glass": {"type": "dielectric", "color": [1, 1, 1], "ior": 1.5},
      "lamp": {"type": "emissive", "color": [1, 0.9, 0.7], "strength": 6}},
    "nodes": {)" + nodes + R"(},
    "objects": [)" + objects + "]}";
  return test::load_text(text);
}

bool all_finite(const ImageRGBA32F& image) {
  for (float v : image.pixels)
    if (!std::isfinite(v)) return false;
  return true;
}

std::uint32_t counter(const vk::RenderStats& stats, std::uint32_t which) { return stats.counters[which]; }

TEST_CASE("stability: a scene moved with its camera by 1e3 1e4 and 1e5 renders as at the origin") {
  auto context = test::make_context();
  const ImageRGBA32F home = test::render_scene(*context, placed_scene({0, 0, 0}, 1));
  // The noise scale: the same scene with another seed. A move must differ far less than that.
  const double noise = test::rmse(home, test::render_scene(*context, placed_scene({0, 0, 0}, 1, 2)));
  REQUIRE(noise > 0.0);
  for (double distance : {1e3, 1e4, 1e5}) {
    CAPTURE(distance);
    const glm::dvec3 offset = distance * glm::normalize(glm::dvec3(0.6, -0.3, 0.74));
    vk::RenderStats stats;
    const ImageRGBA32F far = test::render_scene(*context, placed_scene(offset, 1), &stats);
    CHECK(all_finite(far));
    const double difference = test::rmse(home, far);
    CAPTURE(difference);
    CAPTURE(noise);
    CHECK(difference < 0.25 * noise);
    CHECK(counter(stats, shader_interface::kCounterStepsExhausted) <= counter(stats, shader_interface::kCounterRays) / 1000);
  }
  test::check_validation_clean(*context);
}

TEST_CASE("stability: the scene scaled by 1e-3 and 1e3 with its camera renders the same image") {
  auto context = test::make_context();
  const ImageRGBA32F home = test::render_scene(*context, placed_scene({0, 0, 0}, 1));
  const double noise = test::rmse(home, test::render_scene(*context, placed_scene({0, 0, 0}, 1, 2)));
  REQUIRE(noise > 0.0);
  for (double factor : {1e-3, 1e3}) {
    CAPTURE(factor);
    vk::RenderStats stats;
    const ImageRGBA32F scaled = test::render_scene(*context, placed_scene({0, 0, 0}, factor), &stats);
    CHECK(all_finite(scaled));
    const double difference = test::rmse(home, scaled);
    CAPTURE(difference);
    CAPTURE(noise);
    CHECK(difference < 0.25 * noise);
  }
  test::check_validation_clean(*context);
}

// ---- coverage against the CPU ----

// The spec's pinhole camera (docs/SCENE_FORMAT.md): the direction through sample (a, b) of pixel (i, j).
struct PinholeCamera {
  glm::dvec3 position, forward, right, up;
  double tan_half_fov, aspect;
  int width, height;
  explicit PinholeCamera(const Scene& s)
      : position(s.camera.position),
        forward(glm::normalize(s.camera.target - s.camera.position)),
        right(glm::normalize(glm::cross(forward, s.camera.up))),
        up(glm::cross(right, forward)),
        tan_half_fov(std::tan(s.camera.fov_y * 0.5 * 3.14159265358979323846 / 180.0)),
        aspect(double(s.render.width) / s.render.height),
        width(s.render.width),
        height(s.render.height) {}
  glm::dvec3 direction(int i, int j, double a, double b) const {
    const double x = 2 * (i + a) / width - 1;
    const double y = 1 - 2 * (j + b) / height;
    return glm::normalize(forward + x * tan_half_fov * aspect * right + y * tan_half_fov * up);
  }
};

// The fraction of each pixel's n x n stratified sample rays that hit the surface, by sphere
// tracing the CPU field in double with a threshold far below a pixel.
std::vector<double> cpu_coverage(const Scene& scene, int n) {
  const CpuField field(scene);
  const PinholeCamera cam(scene);
  std::vector<double> coverage(std::size_t(cam.width * cam.height), 0.0);
  for (int j = 0; j < cam.height; ++j)
    for (int i = 0; i < cam.width; ++i) {
      int hits = 0;
      for (int sy = 0; sy < n; ++sy)
        for (int sx = 0; sx < n; ++sx) {
          const glm::dvec3 d = cam.direction(i, j, (sx + 0.5) / n, (sy + 0.5) / n);
          double t = 0;
          for (int step = 0; step < 200000 && t < scene.render.max_distance; ++step) {
            const double dist = field.evaluate(cam.position + t * d).distance;
            if (dist < 1e-9 * (1 + t)) {
              ++hits;
              break;
            }
            t += dist;
          }
        }
      coverage[std::size_t(j * cam.width + i)] = double(hits) / (n * n);
    }
  return coverage;
}

// The albedo view of a white object is its coverage: 1 where a sample hits, 0 where it misses.
std::vector<double> gpu_coverage(const ImageRGBA32F& albedo) {
  std::vector<double> coverage;
  for (std::size_t i = 0; i < albedo.pixels.size(); i += 4) coverage.push_back(albedo.pixels[i]);
  return coverage;
}

struct CoverageComparison {
  double reference_total = 0, rendered_total = 0;
  int holes = 0;  // pixels the reference mostly covers where the render shows less than half of it
};

CoverageComparison compare_coverage(const std::vector<double>& reference, const std::vector<double>& rendered) {
  CoverageComparison c;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    c.reference_total += reference[i];
    c.rendered_total += rendered[i];
    if (reference[i] >= 0.25 && rendered[i] < 0.5 * reference[i]) ++c.holes;
  }
  return c;
}

TEST_CASE("stability: a box frame of thickness 1e-3 seen from afar has no holes against the CPU reference") {
  const Scene scene = test::load_text(R"({"procsdf": 1,
    "camera": {"position": [1.3, 0.9, 2.2], "target": [0, 0, 0], "fov_y": 45},
    "render": {"width": 96, "height": 96, "samples": 64, "max_steps": 256},
    "materials": {"white": {"type": "diffuse", "color": [1, 1, 1]}},
    "nodes": {"frame": {"type": "box_frame", "size": [1, 1, 1], "thickness": 0.001},
              "turned": {"type": "rotate_y", "input": "frame", "degrees": 20},
              "thing": {"type": "object", "input": "turned", "material": "white"}},
    "objects": ["thing"]})");
  auto context = test::make_context();
  vk::RenderStats stats;
  const std::vector<double> rendered = gpu_coverage(test::render_scene(*context, scene, &stats, kAlbedoView));
  const std::vector<double> reference = cpu_coverage(scene, 8);
  const CoverageComparison c = compare_coverage(reference, rendered);
  CAPTURE(c.reference_total);
  CAPTURE(c.rendered_total);
  REQUIRE(c.reference_total > 10.0);  // the bars are visible at all
  MESSAGE("box frame coverage: " << c.rendered_total << " pixels rendered, " << c.reference_total
                                 << " in the CPU reference, "
                                 << counter(stats, shader_interface::kCounterStepsExhausted) << " rays out of steps");
  CHECK(c.holes == 0);
  // Coverage is at least the reference's, and the hit threshold widens each bar by a fraction
  // of a pixel at most: the image of a 0.07-pixel bar stays within 3x of its true coverage.
  CHECK(c.rendered_total >= 0.9 * c.reference_total);
  CHECK(c.rendered_total <= 3.0 * c.reference_total);
  CHECK(counter(stats, shader_interface::kCounterStepsExhausted) <= counter(stats, shader_interface::kCounterRays) / 100);
  test::check_validation_clean(*context);
}

// The camera a hair above an endless plane, looking at the horizon: below it every ray hits, at
// a distance h / |dy| that grows without bound towards the horizon.
const char* const kGrazingPlane = R"({"procsdf": 1,
    "camera": {"position": [0, 0.05, 0], "target": [0, 0.02, -10], "fov_y": 40},
    "render": {"width": 128, "height": 96, "samples": 16, "max_steps": 256, "max_distance": 1000},
    "materials": {"white": {"type": "diffuse", "color": [1, 1, 1]}},
    "nodes": {"ground": {"type": "plane", "normal": [0, 1, 0], "offset": 0},
              "floor": {"type": "object", "input": "ground", "material": "white"}},
    "objects": ["floor"]})";

// With culling the plane is met by intersection (scene_plane_crossing); without it, it is marched.
// Both must cover what the analytic camera says.
TEST_CASE("stability: grazing rays along a plane neither run out of steps across the image nor leave gaps") {
  for (const bool culling : {false, true}) {
  CAPTURE(culling);
  Scene scene = test::load_text(kGrazingPlane);
  scene.render.culling = culling;
  auto context = test::make_context();
  vk::RenderStats stats;
  const std::vector<double> rendered = gpu_coverage(test::render_scene(*context, scene, &stats, kAlbedoView));
  // Analytic coverage: a sample ray hits when it points down steeply enough to meet the plane
  // within max_distance.
  const PinholeCamera cam(scene);
  const double h = scene.camera.position.y;
  std::vector<double> reference;
  for (int j = 0; j < cam.height; ++j)
    for (int i = 0; i < cam.width; ++i) {
      int hits = 0;
      for (int s = 0; s < 64; ++s) {
        const glm::dvec3 d = cam.direction(i, j, ((s % 8) + 0.5) / 8, ((s / 8) + 0.5) / 8);
        if (d.y < 0 && h / -d.y < scene.render.max_distance) ++hits;
      }
      reference.push_back(hits / 64.0);
    }
  int gaps = 0;
  for (std::size_t k = 0; k < reference.size(); ++k)
    if (reference[k] == 1.0 && rendered[k] < 0.999) ++gaps;
  CHECK(gaps == 0);
  const CoverageComparison c = compare_coverage(reference, rendered);
  CHECK(c.holes == 0);
  // Out of steps: only rays within two rows of the horizon, where the plane's distance changes
  // by less than a pixel's footprint per unit travelled. The steps view marks them in blue.
  const ImageRGBA32F steps = test::render_scene(*context, scene, nullptr, kStepsView);
  const double horizon_row = cam.height * 0.5 * (1 - (0.03 / 10) / cam.tan_half_fov);  // dy = 0
  int exhausted_rows_away = 0, exhausted_pixels = 0;
  for (int j = 0; j < cam.height; ++j)
    for (int i = 0; i < cam.width; ++i)
      if (steps.pixels[std::size_t(4 * (j * cam.width + i) + 2)] > 0.0f) {
        ++exhausted_pixels;
        if (!(std::abs(j + 0.5 - horizon_row) <= 2.5)) ++exhausted_rows_away;
      }
  CAPTURE(horizon_row);
  CAPTURE(exhausted_pixels);
  MESSAGE("grazing plane: " << exhausted_pixels << " pixels with a ray out of steps, all within 2.5 rows of the horizon: "
                            << (exhausted_rows_away == 0));
  CHECK(exhausted_rows_away == 0);
  CHECK(counter(stats, shader_interface::kCounterStepsExhausted) * 24u <= counter(stats, shader_interface::kCounterRays));
  if (culling) CHECK(counter(stats, shader_interface::kCounterSteps) == 0);  // nothing to march
  test::check_validation_clean(*context);
  }
}

// A plane under a chain of transforms, with a ball on it: with culling the plane is met by
// intersection (the tracer marches the ball only up to it), without culling it is marched. Both
// must put every pixel's depth inside the range the CPU finds by tracing the field in double over
// the pixel (widened by a fifth of that range: a marched ray stops within the hit threshold), and
// show the plane's normal. Pixels beside the ball's silhouette are left out.
TEST_CASE("stability: a transformed plane is met where the CPU finds it whether intersected or marched") {
  Scene scene = test::load_text(R"({"procsdf": 1,
    "camera": {"position": [0, 3, 6], "target": [0, 0, 0], "fov_y": 50},
    "render": {"width": 48, "height": 32, "samples": 16, "max_distance": 60},
    "materials": {"white": {"type": "diffuse", "color": [1, 1, 1]}},
    "nodes": {"ground": {"type": "plane", "normal": [0, 1, 0.2], "offset": 0.3},
              "tilted": {"type": "rotate_x", "input": "ground", "degrees": 25},
              "big": {"type": "scale", "input": "tilted", "factor": 1.5},
              "moved": {"type": "translate", "input": "big", "offset": [0.5, -1, 0.2]},
              "floor": {"type": "object", "input": "moved", "material": "white"},
              "ball": {"type": "sphere", "radius": 0.7},
              "ball_object": {"type": "object", "input": "ball", "material": "white"}},
    "objects": ["floor", "ball_object"]})");
  const CpuField field(scene);
  const PinholeCamera cam(scene);
  const double max_distance = scene.render.max_distance;
    // Per pixel: whether all 8 x 8 CPU samples meet the plane, their depth range, the plane's normal.
  struct Expected {
    bool plane = true;
    double low = 1e30, high = -1e30;
    glm::dvec3 normal{0};
  };
  std::vector<Expected> expected(std::size_t(cam.width * cam.height));
  for (int j = 0; j < cam.height; ++j)
    for (int i = 0; i < cam.width; ++i) {
      Expected& e = expected[std::size_t(j * cam.width + i)];
      for (int s = 0; s < 64 && e.plane; ++s) {
        const glm::dvec3 d = cam.direction(i, j, ((s % 8) + 0.5) / 8, ((s / 8) + 0.5) / 8);
        double t = 0;
        FieldSample at{1e30, -1};
        for (int step = 0; step < 100000 && t < max_distance; ++step) {
          at = field.evaluate(cam.position + t * d);
          if (at.distance < 1e-10 * (1 + t)) break;
          t += at.distance;
        }
        e.plane = t < max_distance && at.object == 0;
        const double depth = 1 - t / max_distance;
        e.low = std::min(e.low, depth);
        e.high = std::max(e.high, depth);
        const glm::dvec3 p = cam.position + t * d;
        const double h = 1e-6;
        e.normal = glm::normalize(glm::dvec3(field.evaluate(p + glm::dvec3(h, 0, 0)).distance - field.evaluate(p - glm::dvec3(h, 0, 0)).distance,
                                             field.evaluate(p + glm::dvec3(0, h, 0)).distance - field.evaluate(p - glm::dvec3(0, h, 0)).distance,
                                             field.evaluate(p + glm::dvec3(0, 0, h)).distance - field.evaluate(p - glm::dvec3(0, 0, h)).distance));
      }
    }
  auto context = test::make_context();
  for (const bool culling : {true, false}) {
    CAPTURE(culling);
    scene.render.culling = culling;
    const ImageRGBA32F depth = test::render_scene(*context, scene, nullptr, 2);
    const ImageRGBA32F normals = test::render_scene(*context, scene, nullptr, 1);
    int checked = 0, outside = 0, wrong_normal = 0;
    for (std::size_t k = 0; k < expected.size(); ++k) {
      const Expected& e = expected[k];
      // The ball's silhouette samples (a tenth of a pixel wider on the GPU) stay out.
      const int i = int(k) % cam.width, j = int(k) / cam.width;
      bool interior = true;
      for (int y = std::max(0, j - 1); y <= std::min(cam.height - 1, j + 1); ++y)
        for (int x = std::max(0, i - 1); x <= std::min(cam.width - 1, i + 1); ++x)
          interior = interior && expected[std::size_t(y * cam.width + x)].plane;
      if (!interior) continue;
      ++checked;
      const double slack = 0.2 * (e.high - e.low) + 1e-5;
      const double d = depth.pixels[4 * k];
      if (d < e.low - slack || d > e.high + slack) ++outside;
      for (int c = 0; c < 3; ++c)
        if (!(std::abs(normals.pixels[4 * k + std::size_t(c)] - (0.5 * e.normal[c] + 0.5)) <= 2e-3)) ++wrong_normal;
    }
    CAPTURE(checked);
    CHECK(checked > 600);
    CHECK(outside == 0);
    CHECK(wrong_normal == 0);
  }
  test::check_validation_clean(*context);
}

// The hit threshold that grows with the pixel's footprint is what keeps the grazing plane above
// within its step budget: fixed at the near threshold (render.footprint_threshold false, a
// parameter), the march towards the horizon shrinks by the same factor per step for longer, so
// it takes more steps per ray and runs out of them more often.
TEST_CASE("stability: without the footprint threshold grazing rays take more steps and run out of them") {
  Scene scene = test::load_text(kGrazingPlane);
  scene.render.samples = 4;
  scene.render.culling = false;  // the plane marched, not met by intersection
  const auto grown = compile_scene(scene);
  scene.render.footprint_threshold = false;
  const auto fixed = compile_scene(scene);
  REQUIRE(grown.ok());
  REQUIRE(fixed.ok());
  CHECK(grown->source_hash == fixed->source_hash);  // a parameter, not a new shader
  auto context = test::make_context();
  vk::RenderStats fixed_stats, grown_stats;
  test::render_scene(*context, scene, &fixed_stats, kAlbedoView);
  scene.render.footprint_threshold = true;
  test::render_scene(*context, scene, &grown_stats, kAlbedoView);
  const auto steps_per_ray = [](const vk::RenderStats& s) {
    return double(counter(s, shader_interface::kCounterSteps)) / double(counter(s, shader_interface::kCounterRays));
  };
  CAPTURE(steps_per_ray(grown_stats));
  CAPTURE(steps_per_ray(fixed_stats));
  CAPTURE(counter(grown_stats, shader_interface::kCounterStepsExhausted));
  CAPTURE(counter(fixed_stats, shader_interface::kCounterStepsExhausted));
  // Measured: 52 against 47 steps per ray, and 2,039 against 1,322 rays out of steps.
  CHECK(steps_per_ray(fixed_stats) > steps_per_ray(grown_stats));
  CHECK(counter(fixed_stats, shader_interface::kCounterStepsExhausted) >
        counter(grown_stats, shader_interface::kCounterStepsExhausted));
  test::check_validation_clean(*context);
}

TEST_CASE("stability: smooth operations with a large blend radius leave no overshoot holes") {
  // A polynomial smooth union and a smooth subtraction with k as large as the shapes: the field
  // is a bound, not a distance. The CPU traces the same field in double with tiny steps.
  const Scene scene = test::load_text(R"({"procsdf": 1,
    "camera": {"position": [0.5, 1.5, 4], "target": [0, 0, 0], "fov_y": 40},
    "render": {"width": 80, "height": 60, "samples": 32},
    "materials": {"white": {"type": "diffuse", "color": [1, 1, 1]}},
    "nodes": {"a": {"type": "sphere", "radius": 0.6},
              "b": {"type": "box", "size": [1.2, 0.3, 0.3]},
              "b_at": {"type": "translate", "input": "b", "offset": [0.7, 0.2, 0]},
              "blend": {"type": "smooth_union", "inputs": ["a", "b_at"], "k": 1.5},
              "hole": {"type": "cylinder", "a": [0, -2, 0], "b": [0, 2, 0], "radius": 0.2},
              "cut": {"type": "smooth_subtraction", "inputs": ["blend", "hole"], "k": 0.8},
              "thing": {"type": "object", "input": "cut", "material": "white"}},
    "objects": ["thing"]})");
  auto context = test::make_context();
  vk::RenderStats stats;
  const std::vector<double> rendered = gpu_coverage(test::render_scene(*context, scene, &stats, kAlbedoView));
  const CoverageComparison c = compare_coverage(cpu_coverage(scene, 6), rendered);
  CAPTURE(c.reference_total);
  CAPTURE(c.rendered_total);
  REQUIRE(c.reference_total > 100.0);
  CHECK(c.holes == 0);
  CHECK(c.rendered_total == doctest::Approx(c.reference_total).epsilon(0.05));
  test::check_validation_clean(*context);
}

TEST_CASE("stability: normals where the gradient vanishes are finite") {
  // The camera inside a sphere, at its centre (the field's gradient is zero there), and a
  // crease where two boxes meet edge to edge: the normals view must be finite everywhere.
  const Scene scene = test::load_text(R"({"procsdf": 1,
    "camera": {"position": [0, 0, 0], "target": [0, 0, -1], "fov_y": 60},
    "render": {"width": 32, "height": 32, "samples": 4},
    "materials": {"white": {"type": "diffuse", "color": [1, 1, 1]}},
    "nodes": {"room": {"type": "sphere", "radius": 3},
              "l": {"type": "box", "size": [1, 1, 1]},
              "r": {"type": "box", "size": [1, 1, 1]},
              "l_at": {"type": "translate", "input": "l", "offset": [-0.5, 0, -2]},
              "r_at": {"type": "translate", "input": "r", "offset": [0.5, 0.5, -2]},
              "pair": {"type": "union", "inputs": ["l_at", "r_at"]},
              "walls": {"type": "object", "input": "room", "material": "white"},
              "crease": {"type": "object", "input": "pair", "material": "white"}},
    "objects": ["walls", "crease"]})");
  auto context = test::make_context();
  for (std::uint32_t view : {0u, 1u}) {
    CAPTURE(view);
    const ImageRGBA32F image = test::render_scene(*context, scene, nullptr, view);
    CHECK(all_finite(image));
  }
  test::check_validation_clean(*context);
}

// ---- degenerate parameters ----

// Every built-in node type with each parameter at the ends of its range, and every material
// with each parameter at the ends of its range: each gives a finite image with no NaN sample, or
// set_parameter refuses the value with the node's name.
TEST_CASE("stability: every parameter at the ends of its range gives a finite image or a clear error") {
  auto context = test::make_context();
  const std::shared_ptr<const TypeRegistry> registry = TypeRegistry::builtin();
  const TypeRegistry& builtins = *registry;
  int rendered = 0, refused = 0;
  for (const NodeType& type : builtins.node_types()) {
    if (type.category == NodeCategory::Object) continue;
    CAPTURE(type.name);
    std::string inputs;
    if (type.min_inputs >= 2)
      inputs = R"(, "inputs": ["a", "b_at"])";
    else if (type.min_inputs == 1)
      inputs = R"(, "input": "a")";
    const Scene base = test::load_text(R"({"procsdf": 1,
      "camera": {"position": [0.4, 1, 4], "target": [0, 0, 0], "fov_y": 40},
      "render": {"width": 24, "height": 16, "samples": 2, "max_bounces": 3},
      "materials": {"clay": {"type": "diffuse"}, "steel": {"type": "metal", "roughness": 0.3},
                    "glass": {"type": "dielectric"}, "lamp": {"type": "emissive", "strength": 4}},
      "nodes": {"a": {"type": "sphere", "radius": 0.5},
                "b": {"type": "box", "size": [0.6, 0.6, 0.6]},
                "b_at": {"type": "translate", "input": "b", "offset": [0.4, 0.1, 0]},
                "subject": {"type": ")" + type.name + "\"" + inputs + R"(},
                "light": {"type": "sphere", "radius": 0.3},
                "light_at": {"type": "translate", "input": "light", "offset": [1, 2, 1]},
                "ground": {"type": "plane", "offset": -1},
                "o1": {"type": "object", "input": "subject", "material": "glass"},
                "o2": {"type": "object", "input": "b_at", "material": "steel"},
                "o3": {"type": "object", "input": "ground", "material": "clay"},
                "o4": {"type": "object", "input": "light_at", "material": "lamp"}},
      "objects": ["o1", "o2", "o3", "o4"]})");
    const auto compiled = compile_scene(base);
    REQUIRE(compiled.ok());
    auto renderer = vk::Renderer::create(*context, *compiled, base.render.width, base.render.height);
    REQUIRE(renderer.ok());
    // (target, parameter) pairs: the subject node's and each material's.
    std::vector<std::pair<std::string, ParamSpec>> params;
    for (const ParamSpec& p : type.params)
      if (p.kind != ParamKind::Name) params.push_back({"subject", p});
    if (type.name == "sphere")  // the materials once
      for (const char* m : {"clay", "steel", "glass", "lamp"})
        for (const ParamSpec& p : builtins.find_material_type(base.materials[std::size_t(base.material_index(m))].type)->params)
          params.push_back({m, p});
    for (const auto& [target_name, param] : params)
      for (double value : {param.min, param.max}) {
        const std::string& target = target_name;  // CAPTURE takes no structured binding in clang 14
        const ParamSpec& spec = param;
        CAPTURE(target);
        CAPTURE(spec.name);
        CAPTURE(value);
        Scene edited = base;
        const Status set = set_parameter(edited, target, spec.name, glm::dvec3(value));
        if (!set.ok()) {
          CHECK(set.error_text().find(target) != std::string::npos);
          ++refused;
          continue;
        }
        auto params_block = pack_parameters(edited, *compiled);
        REQUIRE(params_block.ok());
        REQUIRE((*renderer)->update_params(*params_block).ok());
        (*renderer)->reset_accumulation();
        REQUIRE((*renderer)->render(std::uint32_t(base.render.samples)).ok());
        auto image = (*renderer)->read_image();
        REQUIRE(image.ok());
        CHECK(all_finite(*image));
        CHECK((*renderer)->stats().counters[shader_interface::kCounterNanDropped] == 0);
        ++rendered;
      }
  }
  MESSAGE(rendered << " renders, " << refused << " values refused");
  CHECK(rendered > 40);
  test::check_validation_clean(*context);
}

TEST_CASE("stability: an IOR below 1 and a scale of 0 are load errors that say what is expected") {
  const char* ior = R"({"procsdf": 1, "materials": {"g": {"type": "dielectric", "ior": 0.5}},
    "nodes": {"s": {"type": "sphere"}, "o": {"type": "object", "input": "s", "material": "g"}},
    "objects": ["o"]})";
  const char* scale = R"({"procsdf": 1, "materials": {"c": {"type": "diffuse"}},
    "nodes": {"s": {"type": "sphere"}, "z": {"type": "scale", "input": "s", "factor": 0},
              "o": {"type": "object", "input": "z", "material": "c"}},
    "objects": ["o"]})";
  const auto a = load_scene_from_string(ior, "ior.json");
  REQUIRE_FALSE(a.ok());
  CHECK(a.error_text().find("ior.json:1:") != std::string::npos);
  CHECK(a.error_text().find("ior") != std::string::npos);
  const auto b = load_scene_from_string(scale, "scale.json");
  REQUIRE_FALSE(b.ok());
  CHECK(b.error_text().find("scale.json:2:") != std::string::npos);
  CHECK(b.error_text().find("'z'") != std::string::npos);
}


TEST_CASE("stability: a plane normal of 1e-30 renders finite and a chain of scales past float is a clear error") {
  auto context = test::make_context();
  const Scene tiny = test::load_text(R"({"procsdf": 1,
    "camera": {"position": [0, 1, 4], "target": [0, 0, 0]},
    "render": {"width": 24, "height": 16, "samples": 2},
    "materials": {"c": {"type": "diffuse"}},
    "nodes": {"g": {"type": "plane", "normal": [0, 1e-30, 0]},
              "o": {"type": "object", "input": "g", "material": "c"}},
    "objects": ["o"]})");
  const ImageRGBA32F image = test::render_scene(*context, tiny, nullptr, 1);
  CHECK(all_finite(image));
  // The normals view shows the plane's normal, up: green 1.
  CHECK(image.pixels[std::size_t(4 * (15 * 24 + 12) + 1)] == doctest::Approx(1.0).epsilon(0.01));
  std::string nodes = R"("s0": {"type": "sphere"})";
  for (int i = 1; i <= 7; ++i)
    nodes += ", \"s" + std::to_string(i) + "\": {\"type\": \"scale\", \"input\": \"s" + std::to_string(i - 1) +
             "\", \"factor\": 1e-6}";
  const Scene shrunk = test::load_text(R"({"procsdf": 1, "materials": {"c": {"type": "diffuse"}},
    "nodes": {)" + nodes + R"(, "o": {"type": "object", "input": "s7", "material": "c"}}, "objects": ["o"]})");
  const auto compiled = compile_scene(shrunk);
  REQUIRE_FALSE(compiled.ok());
  CHECK(compiled.error_text().find("'s7'") != std::string::npos);
  CHECK(compiled.error_text().find("compose to a scale of 1e-42") != std::string::npos);
  test::check_validation_clean(*context);
}

}  // namespace
}  // namespace procsdf
