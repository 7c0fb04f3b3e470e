// The generator with no device: what it emits for a graph, and that structure alone decides the
// source while values only reach the parameter block.
#include <doctest/doctest.h>

#include <regex>

#include "procsdf/generator.h"
#include "test_support.h"

using namespace procsdf;

namespace {

int count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

// The body of a generated function, from its signature to the closing brace at column 0.
std::string function_body(const std::string& src, const std::string& signature) {
  const std::size_t start = src.find(signature);
  REQUIRE(start != std::string::npos);
  const std::size_t end = src.find("\n}\n", start);
  REQUIRE(end != std::string::npos);
  return src.substr(start, end - start);
}

const char* kShared = R"({
  "materials": { "m": { "type": "diffuse" }, "n": { "type": "metal" } },
  "nodes": {
    "core":  { "type": "sphere", "radius": 1 },
    "cube":  { "type": "box", "size": [1.5, 1.5, 1.5] },
    "both":  { "type": "union", "inputs": ["core", "cube"] },
    "cut":   { "type": "subtraction", "inputs": ["both", "core"] },
    "up":    { "type": "translate", "input": "cut", "offset": [0, 1, 0] },
    "turn":  { "type": "rotate_y", "input": "up", "degrees": 30 },
    "big":   { "type": "scale", "input": "turn", "factor": 2 },
    "a":     { "type": "object", "input": "big", "material": "m" },
    "b":     { "type": "object", "input": "both", "material": "n" }
  },
  "objects": ["a", "b"]
})";

}  // namespace

TEST_CASE("generator: a sub-graph used twice at the same point is evaluated once") {
  const Scene scene = test::load_text(kShared);
  const auto compiled = compile_scene(scene);
  REQUIRE(compiled.ok());
  const std::string src = function_body(compiled->source, "SceneHit scene_field(vec3 p0, bool planes, int only) {");
  // "core" feeds "both" and "cut" at the transformed point, and "both" again at the world point
  // (object b): two points, so two evaluations of the sphere and of the union — not three.
  CHECK(count(src, "sdf_sphere(p") == 2);
  CHECK(count(src, "= op_union(") == 2);
  CHECK(count(src, "= op_subtraction(") == 1);
}

// Normals are the gradient of the hit object's own field: with culling, each object's block of
// scene_field holds that object's code and no other's and is entered only for it (`only`), and
// the tracer asks for the hit object; without, a normal is the whole scene's. There is no second
// copy of the scene for the normal: the tracer's one call takes its evaluations too.
TEST_CASE("generator: the normal evaluates the hit object alone when culling is on") {
  Scene scene = test::load_text(kShared);
  const auto culled = compile_scene(scene);
  REQUIRE(culled.ok());
  const std::string field = function_body(culled->source, "SceneHit scene_field(vec3 p0, bool planes, int only) {");
  const std::size_t block_a = field.find("if ((only < 0 || only == 0) && ");
  const std::size_t block_b = field.find("if ((only < 0 || only == 1) && ");
  REQUIRE(block_a != std::string::npos);
  REQUIRE(block_b != std::string::npos);
  const std::string first = field.substr(std::min(block_a, block_b), std::max(block_a, block_b) - std::min(block_a, block_b));
  const std::string a = block_a < block_b ? first : field.substr(block_a);
  const std::string b = block_a < block_b ? field.substr(block_b) : first;
  CHECK(count(a, "= op_subtraction(") == 1);  // object a: the cut, transformed
  CHECK(count(a, "= apply_similarity(") == 1);
  CHECK(count(b, "= op_subtraction(") == 0);  // object b: the union alone
  CHECK(count(b, "= apply_similarity(") == 0);
  CHECK(count(b, "= op_union(") == 1);
  CHECK(count(function_body(culled->source, "int scene_normal_object(int hit_object) {"), "return hit_object;") == 1);
  CHECK(culled->source.find("scene_surface_distance") == std::string::npos);

  scene.render.culling = false;
  const auto plain = compile_scene(scene);
  REQUIRE(plain.ok());
  CHECK(count(function_body(plain->source, "SceneHit scene_field(vec3 p0, bool planes, int only) {"), "only ==") == 0);
  CHECK(count(function_body(plain->source, "int scene_normal_object(int hit_object) {"), "return -1;") == 1);
}

const char* kRayWindow =
    "float scene_ray_window(vec3 origin, vec3 direction, float t_start, float t_end, float margin_min, float margin_slope) {";

// Without culling, many objects are a plain loop: one case per structure, so the source does not
// grow with the object count (inlined, a thousand objects did not compile in 20 minutes).
TEST_CASE("generator: without culling many objects of one structure are one loop and one case") {
  auto grid = [](int n) {
    std::string nodes = R"("ball": {"type": "sphere", "radius": 0.2})";
    std::string objects;
    for (int i = 0; i < n; ++i) {
      const std::string name = "b" + std::to_string(i);
      nodes += ",\"" + name + "\": {\"type\": \"translate\", \"input\": \"ball\", \"offset\": [" +
               std::to_string(i % 10) + ", 0, " + std::to_string(i / 10) + "]}";
      nodes += ",\"" + name + "_o\": {\"type\": \"object\", \"input\": \"" + name + "\", \"material\": \"m\"}";
      objects += std::string(i ? "," : "") + "\"" + name + "_o\"";
    }
    Scene scene = test::load_text(R"({"materials": {"m": {"type": "diffuse"}}, "nodes": {)" + nodes +
                                  R"(}, "objects": [)" + objects + "]}");
    scene.render.culling = false;
    return scene;
  };
  const auto small = compile_scene(grid(100));
  const auto large = compile_scene(grid(1000));
  REQUIRE(small.ok());
  REQUIRE(large.ok());
  const std::string map = function_body(large->source, "SceneHit scene_field(vec3 p0, bool planes, int only) {");
  // Eight objects an iteration (lavapipe's loop limit, kernels/render_kernel.glsl).
  CHECK(count(map, "for (int first = 0; first < 1000; first += 8)") == 1);
  CHECK(count(map, "scene_object_distance(object, p0)") == 8);
  CHECK(count(map, "sdf_sphere(") == 0);
  const std::string cases = function_body(large->source, "float scene_object_distance(int object, vec3 p0) {");
  CHECK(count(cases, "case ") == 1);
  CHECK(count(cases, "sdf_sphere(") == 1);
  CHECK(large->source.find("bvh_closest") == std::string::npos);
  CHECK(count(function_body(large->source, kRayWindow), "return INFINITY;") == 1);
  // With culling the same objects are a hierarchy, and a ray gathers its candidates from it.
  Scene culled_grid = grid(1000);
  culled_grid.render.culling = true;
  const auto culled = compile_scene(culled_grid);
  REQUIRE(culled.ok());
  CHECK(count(function_body(culled->source, kRayWindow), "return bvh_gather_ray(") == 1);
  // The normal is still the whole scene's gradient, as the plain renderer's is.
  CHECK(count(function_body(large->source, "int scene_normal_object(int hit_object) {"), "return -1;") == 1);
  // Ten times the objects: the same code but for the loop's bound and the block's size.
  CHECK(large->source.size() < small->source.size() + 200);
}

TEST_CASE("generator: a chain of transforms becomes one similarity") {
  const Scene scene = test::load_text(kShared);
  const auto compiled = compile_scene(scene);
  REQUIRE(compiled.ok());
  // translate, rotate_y and scale above "cut": one composed call, one matrix in the block.
  CHECK(count(function_body(compiled->source, "SceneHit scene_field(vec3 p0, bool planes, int only) {"), "= apply_similarity(") == 1);
  CHECK(compiled->layout.find("t0_row0") != nullptr);
  CHECK(compiled->layout.find("t1_row0") == nullptr);
  // The composed matrix maps a world point to the chain's local space: check against the CPU.
  const ParamField* row0 = compiled->layout.find("t0_row0");
  const ParamField* scale = compiled->layout.find("t0_scale");
  REQUIRE(row0);
  REQUIRE(scale);
  CHECK(compiled->params.get_float(scale->offset) == doctest::Approx(2.0));
  // world = 2 * Ry(30) * (local + (0,1,0)); local x of world point (0,2,0) is 0. The kernel's
  // points are relative to frame_origin (the camera), so row0 . (w - origin, 1) = 0 for w = (0,2,0).
  const ParamField* origin_field = compiled->layout.find("frame_origin");
  REQUIRE(origin_field);
  glm::dvec3 origin;
  for (int i = 0; i < 3; ++i) origin[i] = compiled->params.get_float(origin_field->offset + 4 * i);
  CHECK(origin == scene.camera.position);
  const glm::dvec3 w = glm::dvec3(0, 2, 0) - origin;
  float r[4];
  for (int i = 0; i < 4; ++i) r[i] = compiled->params.get_float(row0->offset + 4 * i);
  CHECK(r[0] * w.x + r[1] * w.y + r[2] * w.z + r[3] == doctest::Approx(0.0).epsilon(1e-6));
}

// A chain of translations alone is the point plus one vector, with no matrix and no scale: what
// makes it so is the nodes' types, so editing an offset is still a value, and a rotation added
// to the chain is a change of structure.
TEST_CASE("generator: a chain of translations becomes one added vector") {
  const char* text = R"({
    "materials": { "m": { "type": "diffuse" } },
    "nodes": {
      "ball":  { "type": "sphere", "radius": 1 },
      "up":    { "type": "translate", "input": "ball", "offset": [0, 1, 0] },
      "left":  { "type": "translate", "input": "up", "offset": [-2, 0, 0.5] },
      "a":     { "type": "object", "input": "left", "material": "m" }
    },
    "objects": ["a"]
  })";
  Scene scene = test::load_text(text);
  const auto compiled = compile_scene(scene);
  REQUIRE(compiled.ok());
  const std::string field = function_body(compiled->source, "SceneHit scene_field(vec3 p0, bool planes, int only) {");
  CHECK(count(field, "= apply_similarity(") == 0);
  CHECK(count(field, " = p0 + g_t0_shift;") == 1);
  CHECK(count(field, "_scale") == 0);
  CHECK(compiled->source.find("vec3 apply_similarity(") == std::string::npos);
  // The shift takes a world point, given relative to the camera, to the sphere's space:
  // p0 + shift = world - (-2, 1, 0.5).
  const ParamField* shift = compiled->layout.find("t0_shift");
  const ParamField* origin_field = compiled->layout.find("frame_origin");
  REQUIRE(shift);
  REQUIRE(origin_field);
  for (int i = 0; i < 3; ++i) {
    const double origin = compiled->params.get_float(origin_field->offset + 4 * i);
    CHECK(compiled->params.get_float(shift->offset + 4 * i) == doctest::Approx(origin - glm::dvec3(-2, 1, 0.5)[i]));
  }
  // An offset edited: the same source. A rotation in the chain: a matrix again.
  REQUIRE(set_parameter(scene, "left", "offset", glm::dvec3(3, 0, 0)).ok());
  const auto moved = compile_scene(scene);
  REQUIRE(moved.ok());
  CHECK(moved->source == compiled->source);
  CHECK(moved->params != compiled->params);
  std::string turned = text;
  turned.replace(turned.find(R"("type": "translate", "input": "up")"), 34, R"("type": "rotate_x", "input": "up")");
  turned.replace(turned.find(R"("offset": [-2, 0, 0.5])"), 22, R"("degrees": 20)");
  const auto rotated = compile_scene(test::load_text(turned));
  REQUIRE(rotated.ok());
  CHECK(count(function_body(rotated->source, "SceneHit scene_field(vec3 p0, bool planes, int only) {"), "= apply_similarity(") == 1);
}

TEST_CASE("generator: only the functions of used node types and materials are emitted") {
  const Scene scene = test::load_text(kShared);
  const auto compiled = compile_scene(scene);
  REQUIRE(compiled.ok());
  const std::string& src = compiled->source;
  CHECK(count(src, "float sdf_sphere(") == 1);
  CHECK(count(src, "float sdf_box(") == 1);
  CHECK(count(src, "float op_union(") == 1);
  for (const char* absent : {"sdf_torus", "sdf_cone", "sdf_plane", "op_smooth_union", "op_onion",
                             "dielectric_scatter", "emissive_scatter"})
    CHECK_MESSAGE(src.find(absent) == std::string::npos, absent);
  CHECK(src.find("diffuse_scatter(") != std::string::npos);
  CHECK(src.find("metal_scatter(") != std::string::npos);
}

TEST_CASE("generator: a parameter change keeps the source - a structural change does not") {
  Scene scene = test::load_sample("every_node.json");
  const auto before = compile_scene(scene);
  REQUIRE(before.ok());

  Scene edited = scene;
  REQUIRE(set_parameter(edited, "ball", "radius", glm::dvec3(0.4)).ok());
  REQUIRE(set_parameter(edited, "ring_tilt", "degrees", glm::dvec3(10)).ok());
  REQUIRE(set_parameter(edited, "steel", "color", glm::dvec3(0.2, 0.3, 0.4)).ok());
  edited.camera.position = glm::dvec3(1, 2, 8);
  edited.render.max_bounces = 3;
  const auto after = compile_scene(edited);
  REQUIRE(after.ok());
  CHECK(after->source == before->source);
  CHECK(after->source_hash == before->source_hash);
  CHECK_FALSE(after->params == before->params);
  const auto packed = pack_parameters(edited, *before);
  REQUIRE(packed.ok());
  CHECK(*packed == after->params);

  Scene restructured = scene;
  restructured.find_node("stone_group")->inputs.pop_back();
  const auto changed = compile_scene(restructured);
  REQUIRE(changed.ok());
  CHECK(changed->source_hash != before->source_hash);
  CHECK_FALSE(pack_parameters(restructured, *before).ok());

  Scene material_swap = scene;
  material_swap.find_node("frame_obj")->params[0].text = "clay";
  CHECK(compile_scene(material_swap)->source_hash != before->source_hash);
}

TEST_CASE("generator: #line markers tie node statements to the scene file") {
  const Scene scene = test::load_sample("default.json");
  const auto compiled = compile_scene(scene);
  REQUIRE(compiled.ok());
  const Node* ball = scene.find_node("ball");
  REQUIRE(ball);
  REQUIRE(ball->line > 0);
  const std::string marker = "#line " + std::to_string(ball->line) + " \"" + scene.source_file + "\"";
  const std::size_t at = compiled->source.find(marker);
  REQUIRE(at != std::string::npos);
  const std::size_t next = compiled->source.find('\n', at) + 1;
  const std::string statement = compiled->source.substr(next, compiled->source.find('\n', next) - next);
  CHECK(statement.find("sdf_sphere") != std::string::npos);
  CHECK(statement.find("'ball'") != std::string::npos);
  // Line origins describe every line, and the statement's origin is the node.
  REQUIRE(compiled->line_origins.size() == std::size_t(count(compiled->source, "\n")));
  bool found = false;
  for (const LineOrigin& o : compiled->line_origins)
    if (o.node == "ball" && o.line == ball->line) found = true;
  CHECK(found);
}

TEST_CASE("generator: the parameter block follows std430 and the source declares it") {
  const Scene scene = test::load_sample("every_node.json");
  const auto compiled = compile_scene(scene);
  REQUIRE(compiled.ok());
  const ParamLayout& layout = compiled->layout;
  for (const ParamField& f : layout.fields()) {
    CHECK(f.offset % std430_alignment(f.type) == 0);
    const std::string count = f.count > 0 ? "[" + std::to_string(f.count) + "]" : "";
    CHECK(compiled->source.find(std::string(glsl_type_name(f.type)) + " " + f.name + count + ";") != std::string::npos);
  }
  CHECK(layout.size_bytes() % 16 == 0);
  CHECK(compiled->params.size() == layout.size_bytes());
}

// Every single value of the block is read once per invocation into a private copy, which is what
// the scene's code reads (on lavapipe a storage-buffer read is a checked load per lane); only the
// arrays are read where they are used, by index. Both go through the block's texel view.
TEST_CASE("generator: the scene's code reads private copies of the block's values - copied once") {
  for (const std::string sample : {"every_node.json", "default.json"}) {
    CAPTURE(sample);
    const Scene scene = test::load_sample(sample);
    const auto compiled = compile_scene(scene);
    REQUIRE(compiled.ok());
    const std::string& src = compiled->source;
    const std::string load = function_body(src, "void scene_load_params() {");
    int singles = 0;
    for (const ParamField& f : compiled->layout.fields()) {
      if (f.count > 0) continue;
      ++singles;
      // Its copy reads its own texel of the block's texel view.
      const std::size_t at = load.find("    g_" + f.name + " = ");
      REQUIRE(at != std::string::npos);
      const std::string line = load.substr(at, load.find('\n', at) - at);
      CAPTURE(line);
      CHECK(line.find("texelFetch(param_texels, " + std::to_string(f.offset / 16) + ")") != std::string::npos);
      CHECK(count(src, std::string(glsl_type_name(f.type)) + " g_" + f.name + ";\n") == 1);
    }
    CHECK(singles > 20);
    // Outside the block's declaration and the copy, the code names no single value of the block.
    const std::size_t copied = src.find("\n}\n", src.find("void scene_load_params() {"));
    REQUIRE(copied != std::string::npos);
    const std::string rest = src.substr(copied);
    for (const ParamField& f : compiled->layout.fields())
      if (f.count == 0) CHECK(rest.find("P." + f.name) == std::string::npos);
    // The kernel copies them before anything else.
    CHECK(function_body(src, "void main() {").find("void main() {\n    scene_load_params();\n") == 0);
  }
}

TEST_CASE("generator: the same scene gives the same source - whatever its node names") {
  const Scene a = test::load_text(kShared);
  std::string renamed_text = kShared;
  renamed_text = std::regex_replace(renamed_text, std::regex("\"core\""), "\"kernel\"");
  const Scene b = test::load_text(renamed_text);
  auto ca = compile_scene(a), cb = compile_scene(b);
  REQUIRE(ca.ok());
  REQUIRE(cb.ok());
  // Names appear only in comments; strip those and the file name, and the code is identical.
  auto code = [](std::string s) {
    s = std::regex_replace(s, std::regex("//[^\n]*"), "");
    return s;
  };
  CHECK(code(ca->source) == code(cb->source));
}

// With culling, an object that is a plane under built-in transforms is met by intersection: the
// march reads it only when asked (`planes`), and scene_plane_crossing holds its one test. A plane
// inside an operation is marched as any field. Where the plane lies is a value.
TEST_CASE("generator: a plane object is intersected with culling and marched without") {
  const char* text = R"({
    "materials": { "m": { "type": "diffuse" } },
    "nodes": {
      "ground": { "type": "plane", "normal": [0, 1, 0], "offset": -1 },
      "tilted": { "type": "rotate_x", "input": "ground", "degrees": 10 },
      "moved":  { "type": "translate", "input": "tilted", "offset": [0, 0.5, 0] },
      "wall":   { "type": "plane", "normal": [1, 0, 0], "offset": 3 },
      "ball":   { "type": "sphere", "radius": 1 },
      "walled": { "type": "union", "inputs": ["wall", "ball"] },
      "floor":  { "type": "object", "input": "moved", "material": "m" },
      "other":  { "type": "object", "input": "walled", "material": "m" }
    },
    "objects": ["floor", "other"]
  })";
  Scene scene = test::load_text(text);
  const auto culled = compile_scene(scene);
  REQUIRE(culled.ok());
  const std::string field = function_body(culled->source, "SceneHit scene_field(vec3 p0, bool planes, int only) {");
  CHECK(count(field, "only == 0) && planes) {") == 1);
  CHECK(count(field, "sdf_plane(") == 2);  // the floor, under `planes`; the wall, in its union
  const std::string crossing = function_body(culled->source, "out float t_surface, out int object) {");
  CHECK(count(crossing, "meet_plane(") == 1);  // one plane, object 0's
  CHECK(count(crossing, "meet_plane(g_plane0, 0, ") == 1);
  // Moving the floor is a value: the same source, another block.
  scene.nodes[1].params[0].v.x = 40;
  const auto turned = compile_scene(scene);
  REQUIRE(turned.ok());
  CHECK(turned->source_hash == culled->source_hash);
  CHECK_FALSE(turned->params == culled->params);
  // Without culling, and in the probe kernel (the CPU's twin), every plane is marched.
  scene.render.culling = false;
  const auto plain = compile_scene(scene);
  REQUIRE(plain.ok());
  CHECK(count(plain->source, "&& planes) {") == 0);
  CHECK(count(function_body(plain->source, "out float t_surface, out int object) {"), "meet_plane(") == 0);
  scene.render.culling = true;
  const auto probe = compile_scene(scene, GeneratorOptions{KernelKind::Probe});
  REQUIRE(probe.ok());
  CHECK(count(probe->source, "&& planes) {") == 0);
}

// The structure's key leaves out the #line markers: a parameter edit that moves the scene file's
// lines (a reformat, a key put on a line of its own) keeps the key, so nothing recompiles; a
// change of structure changes it.
TEST_CASE("generator: the structure's key does not change when only the scene file's lines move") {
  const std::string text = R"({"procsdf": 1,
  "materials": {"m": {"type": "diffuse"}},
  "nodes": {"ball": {"type": "sphere", "radius": 1},
            "moved": {"type": "translate", "input": "ball", "offset": [0, 1, 0]},
            "obj": {"type": "object", "input": "moved", "material": "m"}},
  "objects": ["obj"]})";
  std::string shifted = "\n\n" + text;
  shifted.replace(shifted.find("\"radius\": 1"), 11, "\n              \"radius\": 2");
  const Scene a = load_scene_from_string(text, "scene.json").value();
  const Scene b = load_scene_from_string(shifted, "scene.json").value();
  const Result<CompiledScene> ca = compile_scene(a), cb = compile_scene(b);
  REQUIRE(ca.ok());
  REQUIRE(cb.ok());
  CHECK(ca->source != cb->source);            // the #line markers differ...
  CHECK(ca->source_hash == cb->source_hash);  // ...and nothing else does
  std::string other = text;
  other.replace(other.find("\"sphere\", \"radius\": 1"), 21, "\"box\", \"size\": [1, 1, 1]");
  const Result<CompiledScene> cc = compile_scene(load_scene_from_string(other, "scene.json").value());
  REQUIRE(cc.ok());
  CHECK(cc->source_hash != ca->source_hash);  // another primitive: another structure
}
