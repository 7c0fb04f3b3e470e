// The scene model: what a scene file says, validated. Nodes by name with their parameters,
// materials, camera, world and render settings. Every element keeps the line it came from, so
// later stages (generator, compiler) can still point a user at the file.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "procsdf/diagnostics.h"
#include "procsdf/node_table.h"
#include "procsdf/type_registry.h"

namespace procsdf {

struct Camera {
  glm::dvec3 position{0, 1, 5};
  glm::dvec3 target{0, 0, 0};
  glm::dvec3 up{0, 1, 0};
  double fov_y = 40;           // degrees, vertical
  double aperture = 0;         // lens diameter; 0 = pinhole
  double focus_distance = 0;   // 0 = the distance from position to target
  bool operator==(const Camera&) const = default;
};

struct World {
  glm::dvec3 sky_top{0.5, 0.7, 1.0};
  glm::dvec3 sky_bottom{1, 1, 1};
  double sky_strength = 1;
  bool operator==(const World&) const = default;
};

struct RenderSettings {
  int width = 640;
  int height = 480;
  int samples = 64;
  int max_bounces = 8;
  int max_steps = 256;
  double max_distance = 100;
  // Over-relaxed sphere tracing: steps of this many times the distance, checked and undone when
  // unsafe (docs/RENDERING.md). 1 is plain sphere tracing; below 2.
  double relaxation = 1.6;
  // Culling: bounds for every object from the graph, a bounding-volume hierarchy over them, rays
  // marched only inside the scene's bounds, and inside a shape a large fold (a union of many
  // elements, say) evaluated over the elements that can change it where it is evaluated
  // (docs/RENDERING.md). Off: every object everywhere, every element compiled as code.
  bool culling = true;
  // The hit threshold grows with distance as a tenth of the pixel's footprint at a pixel's first
  // sample, and that part halves with each further sample, so the image converges to the near
  // threshold's (docs/RENDERING.md). Off: it is the near threshold (1e-5 of the camera's distance
  // to its target) everywhere.
  bool footprint_threshold = true;
  // Adaptive sampling: a pixel stops taking samples once the standard error of its mean
  // luminance is under this fraction of the mean (with a floor of 0.1 under the mean), tested at
  // adaptive_min_samples and each doubling of it. 0 is off: every pixel takes every sample.
  // Biased where a pixel's first samples all miss a rare bright path (docs/RENDERING.md).
  double adaptive_threshold = 0;
  int adaptive_min_samples = 16;
  std::uint32_t seed = 1;
  double exposure = 0;
  std::string tonemap = "clamp";  // "clamp" or "filmic"
  bool russian_roulette = true;       // end paths at random from the fourth bounce (unbiased)
  bool next_event_estimation = true;  // sample emissive spheres directly, with MIS
  // ProcSDF's debug colours: when set, a path cut by max_bounces, a ray that passes
  // max_distance, or a ray out of steps returns this colour instead of its radiance.
  std::optional<glm::dvec3> debug_bounces_color;
  std::optional<glm::dvec3> debug_distance_color;
  std::optional<glm::dvec3> debug_steps_color;
  bool operator==(const RenderSettings&) const = default;
};

struct Material {
  std::string name;
  std::string type;
  ParamValues params;  // in the order of the MaterialType's params
  int line = 0;
  bool operator==(const Material& o) const {
    return name == o.name && type == o.type && params == o.params;
  }
};

struct Node {
  std::string name;
  std::string type;
  std::vector<std::string> inputs;  // in pin order
  ParamValues params;               // in the order of the NodeType's params
  int line = 0;
  bool operator==(const Node& o) const {
    return name == o.name && type == o.type && inputs == o.inputs && params == o.params;
  }
};

struct Scene {
  int format_version = 1;
  Camera camera;
  World world;
  RenderSettings render;
  std::vector<std::string> custom;
  std::vector<Material> materials;  // in file order
  std::vector<Node> nodes;          // in file order
  std::vector<std::string> objects;
  std::string source_file;  // where it was loaded from, for diagnostics ("" when built in code)
  // The node and material types this scene may use: the built-in ones and its custom ones. Null
  // means the built-in types only (a scene built in code without custom types needs nothing here).
  std::shared_ptr<const TypeRegistry> types;
  // What the loader accepted but changed or ignored (an importer's clamps): Severity::Warning.
  Diagnostics warnings;

  const TypeRegistry& registry() const { return types ? *types : *TypeRegistry::builtin(); }

  const Node* find_node(std::string_view name) const;
  Node* find_node(std::string_view name);
  const Material* find_material(std::string_view name) const;
  int node_index(std::string_view name) const;
  int material_index(std::string_view name) const;

  bool operator==(const Scene& o) const {
    return format_version == o.format_version && camera == o.camera && world == o.world &&
           render == o.render && custom == o.custom && materials == o.materials &&
           nodes == o.nodes && objects == o.objects;
  }
};

// Graph checks shared by the loader and by code that builds scenes in memory: references exist,
// input counts fit the type, no cycles, objects are object nodes with a known material.
Diagnostics validate_scene(const Scene& scene);

// Sets one parameter of a node or material by name, with the same type and range checks as the
// loader. The structure is untouched, so the compiled source stays the same.
Status set_parameter(Scene& scene, std::string_view node_or_material, std::string_view param,
                     const glm::dvec3& value);

}  // namespace procsdf
