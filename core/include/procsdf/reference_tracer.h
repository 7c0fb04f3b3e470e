// An independent CPU path tracer in double precision over the CPU evaluator (CpuField): the
// truth the device renderer is checked against. It is written from the models' definitions in
// docs/RENDERING.md (the materials' BSDFs, the sky, the camera, what max_bounces counts), not from
// the GLSL, and estimates them with plain techniques of its own (cosine sampling, area sampling
// of sphere lights without MIS, GGX normals drawn from D(m) cos(m)), so a bug the two share in
// their sampling cannot hide. It is slow: small images, for tests (docs/RENDERING.md, "The CPU
// reference").
#pragma once

#include <cstdint>
#include <optional>

#include "procsdf/diagnostics.h"
#include "procsdf/image.h"
#include "procsdf/image_parts.h"
#include "procsdf/scene.h"

namespace procsdf {

struct ReferenceOptions {
  int width = 32;  // of the full image, which sets the camera's pixels
  int height = 24;
  int samples = 64;  // per pixel, every pixel (no adaptive stopping)
  std::uint64_t seed = 1;
  int threads = 0;  // 0: one per hardware thread
  std::optional<PixelRect> crop;  // render only these pixels of the full image (as render --crop)
  // The tracer: a hit is a distance under hit_epsilon x (camera-to-target distance), within
  // max_steps plain steps (no relaxation, no culling). Both far tighter than the renderer's.
  double hit_epsilon = 1e-7;
  int max_steps = 100000;
};

struct ReferenceImage {
  ImageRGBA32F image;     // each pixel's mean (alpha 1), the crop's size when there is one
  ImageRGBA32F variance;  // per channel, the variance of that mean: sample variance / samples
  std::uint64_t samples = 0;            // accumulated, in all
  std::uint64_t dropped_samples = 0;    // NaN or infinite: counted, never accumulated
  // Samples in which a ray ran out of steps: a path's ray ends it black, a shadow ray counts as
  // blocked (a bias the tests bound; none on the test scenes).
  std::uint64_t rays_out_of_steps = 0;
  int sphere_lights = 0;                // emissive spheres sampled directly from diffuse surfaces
};

// Renders `scene` (its camera, world, materials and max_bounces and max_distance; none of the
// renderer's speed settings) at options' size. Built-in node and material types only: a scene
// with a custom type is an error naming it.
Result<ReferenceImage> render_reference(const Scene& scene, const ReferenceOptions& options);

}  // namespace procsdf
