// Culling (issue 6): the CPU's bounds hold every surface, the hierarchy over them is sound, and a
// culled render equals the plain one within noise on every scene of the bench suite.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include "procsdf/bounds.h"
#include "procsdf/cpu_field.h"
#include "procsdf/type_registry.h"
#include "test_support.h"

namespace procsdf {
namespace {

constexpr std::uint32_t kAlbedoView = 4;

TEST_CASE("bounds: every built-in node's sphere and box hold its surface and bound its distance") {
  const std::shared_ptr<const TypeRegistry> registry = TypeRegistry::builtin();
  std::mt19937 rng(7);
  int checked_types = 0;
  for (const NodeType& type : registry->node_types()) {
    if (type.category == NodeCategory::Object) continue;
    CAPTURE(type.name);
    std::string inputs;
    if (type.min_inputs >= 2) inputs = R"(, "inputs": ["a", "b_at"])";
    else if (type.min_inputs == 1) inputs = R"(, "input": "b_at")";
    const Scene base = test::load_text(R"({"procsdf": 1,
      "materials": {"clay": {"type": "diffuse"}},
      "nodes": {"a": {"type": "sphere", "radius": 0.5},
                "b": {"type": "box", "size": [0.6, 0.9, 0.4]},
                "b_at": {"type": "translate", "input": "b", "offset": [0.4, 0.1, 0]},
                "subject": {"type": ")" + type.name + "\"" + inputs + R"(},
                "thing": {"type": "object", "input": "subject", "material": "clay"}},
      "objects": ["thing"]})");
    for (int trial = 0; trial < 4; ++trial) {
      Scene scene = base;
      if (trial > 0)
        for (const ParamSpec& p : type.params)
          if (p.kind != ParamKind::Name) (void)set_parameter(scene, "subject", p.name, test::random_param_value(p, rng));
      const std::optional<Bounds> bounds = object_bounds(scene)[0];
      if (type.name == "plane") {
        CHECK_FALSE(bounds.has_value());
        continue;
      }
      REQUIRE(bounds.has_value());
      const CpuField field(scene);
      std::uniform_real_distribution<double> u(-4.0, 4.0);
      for (int i = 0; i < 4000; ++i) {
        const glm::dvec3 p(u(rng), u(rng), u(rng));
        const double d = field.evaluate(p).distance;
        for (const double lower : {bounds->sphere.lower_distance(p), bounds->box.lower_distance(p)}) {
          if (d <= 0) CHECK(lower <= 1e-9);
          // Outside the bounds, the distance to the surface is at least the distance to them:
          // checked where the field is exact (a bound field may be smaller than the true
          // distance). Inside, the depth inside the surface is at least the depth inside them.
          if (type.exact_distance) CHECK(d >= lower - 1e-9);
        }
      }
    }
    ++checked_types;
  }
  CHECK(checked_types > 15);
}

TEST_CASE("bounds: the hierarchy holds each object once and each node every item below it in its sphere and box") {
  std::mt19937 rng(3);
  for (int n : {1, 2, 3, 17, 100, 1000}) {
    CAPTURE(n);
    std::uniform_real_distribution<double> u(-10, 10), r(0.01, 2);
    std::vector<Bounds> items;
    for (int i = 0; i < n; ++i) {
      const BoundingSphere s{{u(rng), u(rng), u(rng)}, r(rng)};
      // A box inside the sphere's own box, of random proportions.
      const glm::dvec3 half = s.radius * glm::dvec3(r(rng), r(rng), r(rng)) / 2.0;
      items.push_back({s, BoundingBox{s.center - half, s.center + half}});
    }
    const std::vector<BvhNode> nodes = build_bvh(items);
    REQUIRE(nodes.size() == std::size_t(2 * n - 1));
    CHECK(nodes[0].skip == int(nodes.size()));
    std::multiset<int> seen;
    int depth_limit = 1;
    while ((1 << (depth_limit - 1)) < n) ++depth_limit;
    // Walk it with a stack, holding the path from the root: every item inside every node above
    // it, depth within ceil(log2 n) + 1 levels, and each node's skip the end of its subtree (the
    // stack-free traversal of bvh.glsl goes there when it prunes the node).
    struct Visit {
      int node, depth;
      std::vector<int> path;
    };
    std::vector<Visit> stack{{0, 1, {}}};
    int deepest = 0;
    std::vector<int> subtree_end(nodes.size(), -1);
    while (!stack.empty()) {
      Visit v = std::move(stack.back());
      stack.pop_back();
      deepest = std::max(deepest, v.depth);
      const BvhNode& node = nodes[std::size_t(v.node)];
      v.path.push_back(v.node);
      if (node.item >= 0) {
        seen.insert(node.item);
        const BoundingSphere& s = items[std::size_t(node.item)].sphere;
        const BoundingBox& b = items[std::size_t(node.item)].box;
        for (int a : v.path) {
          const BoundingSphere& outer = nodes[std::size_t(a)].sphere;
          CHECK(glm::length(outer.center - s.center) + s.radius <= outer.radius * (1 + 1e-9) + 1e-9);
          // Each node's sphere is centred on its box, which holds the item's box.
          const BoundingBox& outer_box = nodes[std::size_t(a)].box;
          CHECK(glm::length(outer.center - outer_box.center()) <= 1e-9);
          CHECK(glm::all(glm::lessThanEqual(outer_box.min, b.min)));
          CHECK(glm::all(glm::greaterThanEqual(outer_box.max, b.max)));
          subtree_end[std::size_t(a)] = std::max(subtree_end[std::size_t(a)], v.node + 1);
        }
        continue;
      }
      for (int child : {v.node + 1, node.second}) stack.push_back({child, v.depth + 1, v.path});
    }
    CHECK(seen.size() == std::size_t(n));
    CHECK(std::set<int>(seen.begin(), seen.end()).size() == std::size_t(n));
    CHECK(deepest <= depth_limit);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      CAPTURE(i);
      CHECK(nodes[i].skip == subtree_end[i]);
    }
  }
}

// Renders scene variants, one renderer per distinct structure: the variants that differ only in
// parameters (seed, relaxation) share a pipeline, so lavapipe compiles each structure once.
class VariantRenderer {
 public:
  explicit VariantRenderer(vk::VulkanContext& context) : context_(context) {}
  ImageRGBA32F render(const Scene& scene, std::uint32_t view = 0) {
    auto compiled = compile_scene(scene);
    INFO(compiled.error_text());
    REQUIRE(compiled.ok());
    std::unique_ptr<vk::Renderer>& renderer = renderers_[compiled->source_hash];
    if (!renderer) {
      auto created = vk::Renderer::create(context_, *compiled, scene.render.width, scene.render.height);
      INFO(created.error_text());
      REQUIRE(created.ok());
      renderer = std::move(created).value();
    }
    REQUIRE(renderer->update_params(compiled->params).ok());
    renderer->set_view(view);
    renderer->reset_accumulation();
    REQUIRE(renderer->render(std::uint32_t(scene.render.samples)).ok());
    CHECK(renderer->stats().counters[shader_interface::kCounterNanDropped] == 0);
    CHECK(renderer->stats().counters[shader_interface::kCounterLoopLimited] == 0);
    auto image = renderer->read_image();
    REQUIRE(image.ok());
    return std::move(image).value();
  }

 private:
  vk::VulkanContext& context_;
  std::map<std::uint64_t, std::unique_ptr<vk::Renderer>> renderers_;
};

// Every scene of the bench suite (the 1,000-object one at fewer samples: its plain form loops
// over every object), and a 100-object grid that takes the hierarchy path: culled and relaxed
// against plain. What a camera ray hits (the albedo view, at
// the same sample positions) must agree but for the odd silhouette sample; the image must differ
// from plain by no more than plain differs from itself under another seed. A path that starts a
// march elsewhere (a relaxed step, a ray clipped to the scene's sphere) lands a hair away and
// may continue differently, so the beauty images are independent estimates, not equal bits.
TEST_CASE("bounds: culled and relaxed renders equal the plain one within noise on every bench scene") {
  std::vector<Scene> scenes;
  for (const auto& entry : std::filesystem::directory_iterator(test::source_path("samples/bench"))) {
    if (entry.path().extension() != ".json") continue;
    LoadOptions options;
    options.allow_custom_outside = true;  // the Mandelbulb's node is in samples/custom/
    auto s = load_scene_file(entry.path().string(), options);
    INFO(s.error_text());
    REQUIRE(s.ok());
    scenes.push_back(std::move(s).value());
  }
  {
    std::string nodes = R"("ball": {"type": "sphere", "radius": 0.3}, "ground": {"type": "plane"},
                           "floor": {"type": "object", "input": "ground", "material": "c0"})";
    std::string objects = R"("floor")";
    for (int i = 0; i < 100; ++i) {
      const std::string n = "b" + std::to_string(i);
      nodes += ",\"" + n + "\": {\"type\": \"translate\", \"input\": \"ball\", \"offset\": [" +
               std::to_string((i % 10) * 0.7 - 3.2) + ", 0.3, " + std::to_string((i / 10) * 0.7 - 3.2) + "]}";
      nodes += ",\"" + n + "_o\": {\"type\": \"object\", \"input\": \"" + n + "\", \"material\": \"c" +
               std::to_string(i % 3) + "\"}";
      objects += ",\"" + n + "_o\"";
    }
    scenes.push_back(test::load_text(R"({"procsdf": 1,
      "camera": {"position": [4, 3, 6], "target": [0, 0, 0], "fov_y": 45},
      "materials": {"c0": {"type": "diffuse", "color": [0.8, 0.8, 0.8]},
                    "c1": {"type": "metal", "color": [0.9, 0.6, 0.3], "roughness": 0.2},
                    "c2": {"type": "dielectric"}},
      "nodes": {)" + nodes + R"(}, "objects": [)" + objects + "]}"));
  }
  // 72 spheres that overlap about one point: a ray there is inside more bounds than the tracer's
  // list of a ray's candidates holds (bvh.glsl), and walks the whole hierarchy instead.
  {
    std::string nodes = R"("ball": {"type": "sphere", "radius": 0.9})";
    std::string objects;
    for (int i = 0; i < 72; ++i) {
      const std::string n = "s" + std::to_string(i);
      const double a = 0.0872664626 * i;
      nodes += ",\"" + n + "\": {\"type\": \"translate\", \"input\": \"ball\", \"offset\": [" +
               std::to_string(0.4 * std::cos(a)) + ", " + std::to_string(0.02 * (i % 9)) + ", " +
               std::to_string(0.4 * std::sin(a)) + "]}";
      nodes += ",\"" + n + "_o\": {\"type\": \"object\", \"input\": \"" + n + "\", \"material\": \"c" +
               std::to_string(i % 2) + "\"}";
      objects += std::string(i ? "," : "") + "\"" + n + "_o\"";
    }
    scenes.push_back(test::load_text(R"({"procsdf": 1,
      "camera": {"position": [0, 1, 4], "target": [0, 0, 0], "fov_y": 40},
      "materials": {"c0": {"type": "diffuse", "color": [0.8, 0.3, 0.3]},
                    "c1": {"type": "diffuse", "color": [0.3, 0.3, 0.8]}},
      "nodes": {)" + nodes + R"(}, "objects": [)" + objects + "]}"));
  }
  // Flat shapes, whose box is far tighter than their sphere, seen along the axes the boxes are
  // aligned with: rays with zero direction components, and rays along the slab's faces.
  scenes.push_back(test::load_text(R"({"procsdf": 1,
    "camera": {"position": [0, 0.5, 6], "target": [0, 0.5, 0], "fov_y": 50},
    "materials": {"c0": {"type": "diffuse", "color": [0.8, 0.8, 0.8]},
                  "c1": {"type": "metal", "color": [0.9, 0.6, 0.3], "roughness": 0.3}},
    "nodes": {"slab": {"type": "box", "size": [6, 0.1, 6]},
              "slab_at": {"type": "translate", "input": "slab", "offset": [0, 0.5, 0]},
              "plate": {"type": "box", "size": [2, 2, 0.05]},
              "plate_turned": {"type": "rotate_y", "input": "plate", "degrees": 30},
              "plate_at": {"type": "translate", "input": "plate_turned", "offset": [1.2, 1.4, 1]},
              "ring": {"type": "torus", "major_radius": 0.8, "minor_radius": 0.05},
              "ring_at": {"type": "translate", "input": "ring", "offset": [-1.5, -0.3, 0.5]},
              "slab_o": {"type": "object", "input": "slab_at", "material": "c0"},
              "plate_o": {"type": "object", "input": "plate_at", "material": "c1"},
              "ring_o": {"type": "object", "input": "ring_at", "material": "c0"}},
    "objects": ["slab_o", "plate_o", "ring_o"]})"));
  auto context = test::make_context();
  for (Scene& scene : scenes) {
    VariantRenderer renderer(*context);
    CAPTURE(scene.source_file);
    CAPTURE(scene.objects.size());
    scene.render.width = 48;
    scene.render.height = 32;
    scene.render.samples = scene.objects.size() > 100 ? 8 : 32;
    Scene plain = scene;
    plain.render.culling = false;
    plain.render.relaxation = 1;
    const ImageRGBA32F reference = renderer.render(plain);
    plain.render.seed += 1;
    const double noise = test::rmse(reference, renderer.render(plain));
    REQUIRE(noise > 0);
    Scene culled = scene;
    culled.render.relaxation = 1;
    Scene relaxed = scene;
    relaxed.render.culling = false;
    plain.render.seed -= 1;
    const ImageRGBA32F plain_albedo = renderer.render(plain, kAlbedoView);
    for (const Scene* variant : {&scene, &culled, &relaxed}) {
      CAPTURE(variant->render.culling);
      CAPTURE(variant->render.relaxation);
      const double albedo_difference = test::rmse(plain_albedo, renderer.render(*variant, kAlbedoView));
      CAPTURE(albedo_difference);
      CHECK(albedo_difference < 0.02);
      const double difference = test::rmse(reference, renderer.render(*variant));
      CAPTURE(difference);
      CAPTURE(noise);
      CHECK(difference < 1.1 * noise);
    }
  }
  test::check_validation_clean(*context);
}

}  // namespace
}  // namespace procsdf
