// The rows of the scene's top-level keys and of its camera, world and render fields (scene_fields.h).
// The meanings are those of docs/SCENE_FORMAT.md and docs/RENDERING.md, said in a line each.
#include "scene_fields.h"

#include "procsdf/limits.h"

namespace procsdf {
namespace {

constexpr double kFar = 1e12;     // the farthest a camera may be placed or focused
constexpr double kBright = 1e6;  // the brightest sky

}  // namespace

const std::vector<SceneKey>& scene_keys() {
  static const std::vector<SceneKey> keys = {
      {"procsdf", "The format version: 1."},
      {"camera", "A pinhole camera looking from position to target (a thin lens with aperture > 0)."},
      {"world", "The sky: a vertical gradient from sky_bottom (looking down) to sky_top (looking up)."},
      {"render", "Image size, samples and the tracer's settings."},
      {"custom", "GLSL files of custom node types and materials, relative to the scene's folder."},
      {"materials", "Named materials; an object node names one by its \"material\"."},
      {"nodes", "The node graph: each key is a node's name, unique in the file."},
      {"objects", "The object nodes that make the scene."},
      {"$schema", "Where an editor finds the scene's JSON Schema (docs/scene.schema.json); the loader ignores it."},
  };
  return keys;
}

const std::vector<BlockField<Camera>>& camera_fields() {
  using C = Camera;
  static const std::vector<BlockField<C>> fields = {
      {"position", &C::position, "camera position", -kFar, kFar, {}, "Where the camera is."},
      {"target", &C::target, "camera target", -kFar, kFar, {}, "The point it looks at; must differ from position."},
      {"up", &C::up, "camera up", -kFar, kFar, {}, "Which way is up; must not lie along target - position."},
      {"fov_y", &C::fov_y, "camera fov_y (degrees)", 0.01, 179, {}, "Vertical field of view, in degrees."},
      {"aperture", &C::aperture, "camera aperture", 0, kFar, {},
       "Lens diameter for depth of field; 0 is a pinhole."},
      {"focus_distance", &C::focus_distance, "camera focus_distance", 0, kFar, {},
       "Distance of the plane in focus along the view direction; 0 is the distance from position to target."},
  };
  return fields;
}

const std::vector<BlockField<World>>& world_fields() {
  using W = World;
  static const std::vector<BlockField<W>> fields = {
      {"sky_top", &W::sky_top, "sky_top", 0, kBright, {}, "The sky looking straight up, linear RGB."},
      {"sky_bottom", &W::sky_bottom, "sky_bottom", 0, kBright, {}, "The sky looking straight down, linear RGB."},
      {"sky_strength", &W::sky_strength, "sky_strength", 0, kBright, {}, "Multiplies the sky's colours."},
  };
  return fields;
}

const std::vector<BlockField<RenderSettings>>& render_fields() {
  using R = RenderSettings;
  static const std::vector<BlockField<R>> fields = {
      {"width", &R::width, "render width", 1, limits::kMaxImageSide, {}, "Image width in pixels."},
      {"height", &R::height, "render height", 1, limits::kMaxImageSide, {}, "Image height in pixels."},
      {"samples", &R::samples, "render samples", 1, limits::kMaxSamples, {}, "Samples per pixel."},
      {"max_bounces", &R::max_bounces, "max_bounces", 0, limits::kMaxBounces, {}, "The most bounces of a path."},
      {"max_steps", &R::max_steps, "max_steps", 1, limits::kMaxSteps, {},
       "The most sphere-tracing steps of one ray."},
      {"max_distance", &R::max_distance, "max_distance", 1e-6, 1e12, {},
       "The distance after which a ray counts as reaching the sky."},
      {"seed", &R::seed, "seed", 0, 0xffffffffll, {}, "The sampler's seed: the same scene and seed give the same image."},
      {"relaxation", &R::relaxation, "relaxation (1 is plain sphere tracing)", 1, 1.95, {},
       "Over-relaxed sphere tracing: steps of this many times the distance; 1 is plain sphere tracing."},
      {"culling", &R::culling, "culling", 0, 0, {},
       "Bounds for every object, a bounding-volume hierarchy over them, and large folds pruned per cell; false: every object and element everywhere."},
      {"footprint_threshold", &R::footprint_threshold, "footprint_threshold", 0, 0, {},
       "The hit threshold grows with a pixel's footprint at its first samples, halving with each; false: the near threshold everywhere."},
      {"adaptive_threshold", &R::adaptive_threshold,
       "adaptive_threshold (0 is off; the standard error a pixel stops at, relative to its mean)", 0, 1, {},
       "Adaptive sampling: a pixel stops once the standard error of its mean is under this fraction of it; 0 is off."},
      {"adaptive_min_samples", &R::adaptive_min_samples, "adaptive_min_samples", 2, limits::kMaxSamples, {},
       "Adaptive sampling tests a pixel first at this count, then at each doubling of it."},
      {"exposure", &R::exposure, "exposure (stops)", -64, 64, {}, "Exposure in stops, for 8-bit outputs."},
      {"tonemap", &R::tonemap, "tonemap", 0, 0, {"clamp", "filmic"},
       "The tone map of 8-bit outputs: clamp to [0, 1], or filmic; linear outputs are never tone-mapped."},
      {"russian_roulette", &R::russian_roulette, "russian_roulette", 0, 0, {},
       "End paths at random from the fourth bounce on (unbiased)."},
      {"next_event_estimation", &R::next_event_estimation, "next_event_estimation", 0, 0, {},
       "Sample emissive spheres directly, combined with material sampling by MIS."},
      {"debug_bounces_color", &R::debug_bounces_color, "debug_bounces_color", 0, kBright, {},
       "When set, a path cut by max_bounces returns this colour; null or absent: off."},
      {"debug_distance_color", &R::debug_distance_color, "debug_distance_color", 0, kBright, {},
       "When set, a ray that passes max_distance returns this colour; null or absent: off."},
      {"debug_steps_color", &R::debug_steps_color, "debug_steps_color", 0, kBright, {},
       "When set, a ray that runs out of max_steps returns this colour; null or absent: off."},
  };
  return fields;
}

}  // namespace procsdf
