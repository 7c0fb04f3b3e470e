// The every-node sweep (tier b/c of STYLE.md): for each row of the node table, a scene that uses
// it is generated, compiled by glslang (no device needed), and its distance field evaluated on the
// device at 1,000 random points must match the CPU evaluator in double precision to 1e-4 relative.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "procsdf/bounds.h"
#include "procsdf/cpu_field.h"
#include "procsdf/glsl_templates.h"
#include "procsdf/node_table.h"
#include "procsdf/generator.h"
#include "procsdf/vk/probe.h"
#include "procsdf/vk/shader_compiler.h"
#include "test_support.h"

using namespace procsdf;

namespace {

Node make_node(const NodeType& type, std::string name, std::vector<std::string> inputs,
               std::mt19937* rng) {
  Node n;
  n.name = std::move(name);
  n.type = type.name;
  n.inputs = std::move(inputs);
  for (const ParamSpec& p : type.params) {
    ParamValue v;
    v.v = rng ? test::random_param_value(p, *rng) : p.default_value;
    n.params.push_back(v);
  }
  return n;
}

// A scene whose one object is a node of `type`, fed by simple primitives where it needs inputs.
Scene scene_for(const NodeType& type, std::mt19937* rng) {
  Scene s;
  Material m;
  m.name = "m";
  m.type = "diffuse";
  m.params = {ParamValue{glm::dvec3(0.5), {}}};
  s.materials.push_back(m);
  const NodeType& sphere = *find_node_type("sphere");
  const NodeType& box = *find_node_type("box");
  const NodeType& translate = *find_node_type("translate");
  std::vector<std::string> inputs;
  if (type.min_inputs > 0) {
    s.nodes.push_back(make_node(box, "in0", {}, nullptr));
    s.nodes.back().params[0].v = glm::dvec3(1.2, 0.8, 1.0);
    inputs.push_back("in0");
  }
  if (type.min_inputs > 1) {
    s.nodes.push_back(make_node(sphere, "in1_shape", {}, nullptr));
    s.nodes.push_back(make_node(translate, "in1", {"in1_shape"}, nullptr));
    s.nodes.back().params[0].v = glm::dvec3(0.5, 0.3, -0.2);
    inputs.push_back("in1");
  }
  if (type.min_inputs > 1 && type.max_inputs < 0) {
    s.nodes.push_back(make_node(sphere, "in2_shape", {}, nullptr));
    s.nodes.back().params[0].v = glm::dvec3(0.6);
    s.nodes.push_back(make_node(translate, "in2", {"in2_shape"}, nullptr));
    s.nodes.back().params[0].v = glm::dvec3(-0.7, 0.1, 0.4);
    inputs.push_back("in2");
  }
  s.nodes.push_back(make_node(type, "node", inputs, rng));
  Node object = make_node(*find_node_type("object"), "obj", {"node"}, nullptr);
  object.params[0].text = "m";
  s.nodes.push_back(object);
  s.objects = {"obj"};
  return s;
}

// `generic`: the generic program's probe kernel, which interprets the graph (generator.h).
void check_against_cpu(vk::VulkanContext& context, const Scene& scene, std::uint32_t seed, bool generic = false) {
  INFO(format_diagnostics(validate_scene(scene)));
  REQUIRE(validate_scene(scene).empty());
  auto probe = compile_scene(scene, GeneratorOptions{KernelKind::Probe, generic});
  INFO(probe.error_text());
  REQUIRE(probe.ok());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<std::array<float, 3>> points(1000);
  for (auto& p : points) p = {float(u(rng)), float(u(rng)), float(u(rng))};
  auto gpu = vk::probe_distances(context, *probe, points);
  INFO(gpu.error_text());
  REQUIRE(gpu.ok());
  const CpuField field(scene);
  double worst = 0;
  glm::dvec3 worst_point{};
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 p(points[i][0], points[i][1], points[i][2]);  // the same float points
    const double cpu = field.evaluate(p).distance;
    const double err = std::abs(double((*gpu)[i]) - cpu) / std::max(1.0, std::abs(cpu));
    if (!(err <= worst)) {  // NaN-aware: a NaN error becomes the worst, and fails the check
      worst = err;
      worst_point = p;
    }
  }
  INFO("worst relative error " << worst << " at (" << worst_point.x << ", " << worst_point.y << ", "
                               << worst_point.z << ")");
  CHECK(worst <= 1e-4);
}

}  // namespace

// A row that lacks its CPU twin would make the CPU evaluator return NaN, and a comparison against
// NaN can pass by accident: the table itself must be whole. Each built-in row has the function
// its category calls for, its GLSL file embedded and its GLSL function named in that file, and
// each material row its file and function.
TEST_CASE("every node type: each built-in row has its CPU twin and its GLSL") {
  for (const NodeType& t : node_types()) {
    CAPTURE(t.name);
    switch (t.category) {
      case NodeCategory::Primitive: CHECK(bool(t.cpu_primitive)); break;
      case NodeCategory::Operation: CHECK(bool(t.cpu_operation)); break;
      case NodeCategory::Transform: CHECK(bool(t.cpu_transform)); break;
      case NodeCategory::Object: continue;  // no function of its own: it names a material
    }
    const char* glsl = find_glsl_template(t.glsl_template);
    REQUIRE_MESSAGE(glsl != nullptr, "no embedded template '" << t.glsl_template << "'");
    CHECK(std::string(glsl).find(t.glsl_function + "(") != std::string::npos);
  }
  for (const MaterialType& m : material_types()) {
    CAPTURE(m.name);
    const char* glsl = find_glsl_template(m.glsl_template);
    REQUIRE_MESSAGE(glsl != nullptr, "no embedded template '" << m.glsl_template << "'");
    CHECK(std::string(glsl).find(m.glsl_function + "(") != std::string::npos);
  }
}

// Ids are stable (libfive's rule): a row keeps its id for ever and a new row takes the next one,
// so the generic program's instruction codes never shift. The ids of the rows there were when the
// rule came in are pinned here; a new row is added to the end of this list, never in between.
TEST_CASE("every node type: ids are unique and never move") {
  const std::vector<std::pair<std::string, std::uint32_t>> pinned = {
      {"sphere", 0}, {"box", 1}, {"round_box", 2}, {"box_frame", 3}, {"torus", 4}, {"cone", 5},
      {"capsule", 6}, {"cylinder", 7}, {"plane", 8}, {"union", 9}, {"intersection", 10},
      {"subtraction", 11}, {"smooth_union", 12}, {"smooth_intersection", 13}, {"smooth_subtraction", 14},
      {"round", 15}, {"onion", 16}, {"translate", 17}, {"rotate_x", 18}, {"rotate_y", 19},
      {"rotate_z", 20}, {"rotate", 21}, {"scale", 22}, {"object", 23}};
  for (const auto& row : pinned) {  // no structured binding: doctest's macros capture it in a lambda
    CAPTURE(row.first);
    const NodeType* t = find_node_type(row.first);
    REQUIRE(t != nullptr);
    CHECK(t->id == row.second);
  }
  std::set<std::uint32_t> ids;
  for (const NodeType& t : node_types()) {
    CAPTURE(t.name);
    CHECK(ids.insert(t.id).second);
  }
  CHECK(*ids.rbegin() == ids.size() - 1);  // dense: each new row took the next id
  const std::vector<std::pair<std::string, std::uint32_t>> materials = {
      {"diffuse", 0}, {"metal", 1}, {"dielectric", 2}, {"emissive", 3}};
  for (const auto& row : materials) {
    CAPTURE(row.first);
    const MaterialType* m = find_material_type(row.first);
    REQUIRE(m != nullptr);
    CHECK(m->id == row.second);
  }
  std::set<std::uint32_t> material_ids;
  for (const MaterialType& m : material_types()) CHECK(material_ids.insert(m.id).second);
}

// A built-in row says how its shape is bounded: primitives by a function of their parameters
// (a plane's says "unbounded"), so that culling can skip them; the bounds hold the surface.
TEST_CASE("every node type: each built-in primitive's bounds hold its surface") {
  std::mt19937 rng(5);
  for (const NodeType& t : node_types()) {
    if (t.category != NodeCategory::Primitive) continue;
    CAPTURE(t.name);
    REQUIRE_MESSAGE(bool(t.primitive_bounds), "the row gives no bounds");
    ParamValues v;
    for (const ParamSpec& p : t.params) v.push_back({p.default_value, ""});
    const std::optional<Bounds> b = t.primitive_bounds(v);
    if (!b) continue;  // unbounded (a plane): nothing to hold
    // Random points around the bounds: every one on the shape or inside it (the field at most
    // 1e-3) lies within both volumes.
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int inside = 0;
    for (int k = 0; k < 4000; ++k) {
      const glm::dvec3 p = b->box.center() + glm::dvec3(u(rng), u(rng), u(rng)) * 1.5 * b->box.half_size() +
                           glm::dvec3(u(rng), u(rng), u(rng)) * 0.5;
      if (!(t.cpu_primitive(p, v) <= 1e-3)) continue;
      ++inside;
      CHECK(b->sphere.lower_distance(p) <= 1e-3);
      CHECK(b->box.lower_distance(p) <= 1e-3);
    }
    CHECK(inside > 0);
  }
}

TEST_CASE("every node type: GLSL compiles with glslang - no device needed") {
  for (const NodeType& type : node_types()) {
    if (type.category == NodeCategory::Object) continue;
    CAPTURE(type.name);
    auto render = compile_scene(scene_for(type, nullptr));
    REQUIRE(render.ok());
    auto spirv = vk::compile_glsl(*render);
    INFO(spirv.error_text());
    CHECK(spirv.ok());
    if (spirv.ok()) CHECK(vk::check_reflection(spirv->spirv, *render).ok());
  }
}

TEST_CASE("every node type: GPU distance matches the double-precision CPU evaluator") {
  auto context = test::make_context();
  std::mt19937 rng(2024);
  for (const NodeType& type : node_types()) {
    if (type.category == NodeCategory::Object) continue;
    CAPTURE(type.name);
    check_against_cpu(*context, scene_for(type, nullptr), 1);
    for (int variant = 0; variant < 3; ++variant) {
      CAPTURE(variant);
      check_against_cpu(*context, scene_for(type, &rng), 100 + variant);
    }
  }
  test::check_validation_clean(*context);
}

// The generic program: every built-in type is a case of one interpreter, and its instructions
// (stack effects, parameters, transform chains at the top of the graph and below) must give the
// CPU's distances as the scene's own kernel does.
TEST_CASE("every node type: the generic program's distance matches the double-precision CPU evaluator") {
  auto context = test::make_context();
  std::mt19937 rng(2025);
  for (const NodeType& type : node_types()) {
    if (type.category == NodeCategory::Object) continue;
    CAPTURE(type.name);
    check_against_cpu(*context, scene_for(type, &rng), 200, true);
  }
  const Scene every = test::load_sample("every_node.json");
  check_against_cpu(*context, every, 8, true);
  test::check_validation_clean(*context);
}

TEST_CASE("the every-node sample matches the CPU evaluator on the device") {
  auto context = test::make_context();
  const Scene scene = test::load_sample("every_node.json");
  // The sample must use every built-in node type at least once.
  for (const NodeType& type : node_types()) {
    CAPTURE(type.name);
    CHECK(std::any_of(scene.nodes.begin(), scene.nodes.end(), [&](const Node& n) { return n.type == type.name; }));
  }
  check_against_cpu(*context, scene, 7);
  test::check_validation_clean(*context);
}

// Past 63 objects without culling, scene_map is a loop over every object, each a case of its
// structure's instanced code: the loop's minimum (with the first object winning a tie) must be
// the CPU's, over objects of several structures, a plane among them.
TEST_CASE("many objects in a plain loop match the CPU evaluator on the device") {
  std::string nodes = R"("ball": {"type": "sphere", "radius": 0.3}, "cube": {"type": "box", "size": [0.4, 0.3, 0.5]},
                         "ground": {"type": "plane", "offset": -2.5},
                         "floor": {"type": "object", "input": "ground", "material": "m"})";
  std::string objects = R"("floor")";
  for (int i = 0; i < 90; ++i) {
    const std::string n = "t" + std::to_string(i);
    const char* shape = i % 3 == 0 ? "cube" : "ball";
    nodes += ",\"" + n + "\": {\"type\": \"translate\", \"input\": \"" + shape + "\", \"offset\": [" +
             std::to_string((i % 9) * 0.6 - 2.4) + ", " + std::to_string((i / 9) * 0.5 - 2.2) + ", " +
             std::to_string(((i * 7) % 5) * 0.5 - 1.0) + "]}";
    if (i % 4 == 1) {
      nodes += ",\"" + n + "_r\": {\"type\": \"rotate_y\", \"input\": \"" + n + "\", \"degrees\": " + std::to_string(i * 11) + "}";
      nodes += ",\"" + n + "_o\": {\"type\": \"object\", \"input\": \"" + n + "_r\", \"material\": \"m\"}";
    } else {
      nodes += ",\"" + n + "_o\": {\"type\": \"object\", \"input\": \"" + n + "\", \"material\": \"m\"}";
    }
    objects += ",\"" + n + "_o\"";
  }
  const Scene scene = test::load_text(R"({"procsdf": 1, "materials": {"m": {"type": "diffuse"}},
    "nodes": {)" + nodes + R"(}, "objects": [)" + objects + "]}");
  auto probe = compile_scene(scene, GeneratorOptions{KernelKind::Probe});
  REQUIRE(probe.ok());
  // Two objects an iteration (eight where there are at most four structures; here five), the
  // last iteration's second past the end skipped.
  REQUIRE(probe->source.find("for (int first = 0; first < 91; first += 2)") != std::string::npos);
  auto context = test::make_context();
  check_against_cpu(*context, scene, 11);
  test::check_validation_clean(*context);
}
