// Custom node types and materials in annotated GLSL: parsing and its located errors, the registry
// (loader checks, generator output, #line), the CPU evaluator's handling of custom nodes, device
// agreement with CPU twins, ProcSDF and native materials, the Lipschitz bound's effect on holes,
// and `procsdf check`'s analysis.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "procsdf/cpu_field.h"
#include "procsdf/custom_types.h"
#include "procsdf/field_check.h"
#include "procsdf/generator.h"
#include "procsdf/vk/probe.h"
#include "procsdf/vk/renderer.h"
#include "procsdf/vk/shader_compiler.h"
#include "test_support.h"

using namespace procsdf;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string data(const std::string& relative) { return std::string(PROCSDF_TEST_DATA_DIR) + "/" + relative; }

const char* kOctahedron = R"(// type primitive
// name Octa
// float_params s
// default s 1
// range s 0 10
float Octa(in vec3 p, in float s) {
  p = abs(p);
  return (p.x + p.y + p.z - s) * 0.57735027;
}
)";

const char* kBlend = R"(// type operation
// name Blend
// input_pins a b
// float_params k
// default k 0.3
float Blend(float a, float b, float k) {
    float h = clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
    return mix(b, a, h) - k * h * (1.0 - h);
}
)";

const char* kTwist = R"(// type transform
// name Twist
// float_params rate
// lipschitz 1.5
vec3 Twist(vec3 p, float rate) {
    float c = cos(rate * p.y), s = sin(rate * p.y);
    return vec3(c * p.x - s * p.z, p.y, s * p.x + c * p.z);
}
)";

// A ProcSDF-style primitive whose vec3 parameter is passed as three floats.
const char* kShifted = R"(// type primitive
// name Shifted
// vec3_params centre
// float_params radius
float Shifted(vec3 p, float cx, float cy, float cz, float radius) {
    return length(p - vec3(cx, cy, cz)) - radius;
}
)";

std::vector<CustomSource> all_sources() {
  return {{"octa.glsl", kOctahedron}, {"blend.glsl", kBlend}, {"twist.glsl", kTwist}, {"shifted.glsl", kShifted}};
}

const char* kScene = R"({
  "materials": { "m": { "type": "diffuse" } },
  "nodes": {
    "o1": { "type": "Octa", "s": 0.8 },
    "ball": { "type": "Shifted", "centre": [0.3, 0.4, 0], "radius": 0.5 },
    "blend": { "type": "Blend", "inputs": ["o1", "ball"], "k": 0.2 },
    "twisted": { "type": "Twist", "input": "blend", "rate": 1.2 },
    "moved": { "type": "translate", "input": "twisted", "offset": [0.1, 0, 0] },
    "obj": { "type": "object", "input": "moved", "material": "m" }
  },
  "objects": ["obj"]
})";

}  // namespace

TEST_CASE("custom: primitives - operations and transforms become node types the loader checks") {
  Result<Scene> s = load_scene_from_string(kScene, "scene.json", all_sources());
  INFO(s.error_text());
  REQUIRE(s.ok());
  const TypeRegistry& types = s->registry();
  REQUIRE(types.find_node_type("Octa"));
  CHECK(types.find_node_type("Octa")->category == NodeCategory::Primitive);
  CHECK(types.find_node_type("Blend")->min_inputs == 2);
  CHECK(types.find_node_type("Twist")->category == NodeCategory::Transform);
  CHECK(types.find_node_type("Twist")->lipschitz == 1.5);
  CHECK(types.find_node_type("Shifted")->params[0].glsl_as_three_floats);
  CHECK(types.find_node_type("Octa")->params[0].default_value.x == 1.0);
  // the built-in table is untouched
  CHECK(find_node_type("Octa") == nullptr);

  // An unknown parameter lists the declared ones; a declared range is enforced; a custom
  // operation takes exactly its pins.
  std::string bad = kScene;
  bad.replace(bad.find("\"s\": 0.8"), 8, "\"size\": 0.8");
  Result<Scene> r1 = load_scene_from_string(bad, "scene.json", all_sources());
  REQUIRE_FALSE(r1.ok());
  CHECK(r1.error_text().find("scene.json:4: node 'o1': unknown parameter 'size' for a Octa node; its parameters are: s") != std::string::npos);
  std::string out_of_range = kScene;
  out_of_range.replace(out_of_range.find("\"s\": 0.8"), 8, "\"s\": 12");
  Result<Scene> r2 = load_scene_from_string(out_of_range, "scene.json", all_sources());
  REQUIRE_FALSE(r2.ok());
  CHECK(r2.error_text().find("parameter 's' is 12; expected a value in [0, 10]") != std::string::npos);
  std::string three = kScene;
  three.replace(three.find("[\"o1\", \"ball\"]"), 14, "[\"o1\", \"ball\", \"o1\"]");
  Result<Scene> r3 = load_scene_from_string(three, "scene.json", all_sources());
  REQUIRE_FALSE(r3.ok());
  CHECK(r3.error_text().find("a Blend node takes exactly 2 inputs, got 3") != std::string::npos);
  // save keeps the custom parameters
  CHECK(save_scene_to_string(*s).find("\"centre\"") != std::string::npos);
}

TEST_CASE("custom: every malformed custom file is rejected with its file and line") {
  struct Case {
    const char* file;
    int line;
    const char* expected;
  };
  const Case cases[] = {
      {"unknown_annotation.glsl", 3, "unknown annotation 'flot_params'; did you mean 'float_params'?"},
      {"missing_name.glsl", 1, "missing `// name N`"},
      {"name_matches_no_function.glsl", 3, "`// name Blob` matches no function of this file; expected `float Blob(vec3 position, float s)`; functions here: Blobby"},
      {"signature_mismatch.glsl", 5, "function Blob is `float Blob(vec3 p, float a)`, which does not match its annotations; expected `float Blob(vec3 position, float a, float b)`"},
      {"wrong_return_type.glsl", 4, "expected `vec3 Bend(vec3 position, float k)`"},
      {"shadows_builtin.glsl", 2, "a custom type named 'sphere' shadows the built-in node type 'sphere'"},
      {"bad_type.glsl", 1, "`// type` must be one of primitive, operation, transform"},
      {"operation_without_pins.glsl", 1, "an operation needs `// input_pins a b ...`"},
      {"default_unknown_param.glsl", 4, "`// default` names 'radius', which is no declared parameter; declared: s"},
      {"bad_lipschitz.glsl", 4, "`// lipschitz L` needs one positive number"},
      {"material_missing_evaluate.glsl", 3, "also needs `MaterialEval Glow_evaluate(vec3 position, vec3 normal, vec3 wo, vec3 wi, bool inside, vec3 color, float k)`"},
      {"default_outside_range.glsl", 5, "`// default`: parameter 's' is 5; expected a value in [0, 1]"},
      {"bounds_on_operation.glsl", 4, "a bounding sphere or box applies to primitives only; this is a operation"},
      {"two_names.glsl", 3, "a second `// name` (the first is on line 2)"},
      {"parameter_twice.glsl", 3, "parameter 's' is declared twice"},
  };
  for (const Case& c : cases) {
    const std::string name = std::string("custom_bad/") + c.file;
    CustomTypes types = make_type_registry({{name, read_text(data(name))}});
    INFO(c.file);
    INFO(format_diagnostics(types.errors));
    REQUIRE_FALSE(types.errors.empty());
    const Diagnostic& d = types.errors.front();
    CHECK(d.file == name);
    CHECK(d.line == c.line);
    CHECK(d.format().find(name + ":" + std::to_string(c.line) + ":") == 0);
    CHECK(d.message.find(c.expected) != std::string::npos);
  }
  // Two custom types of one name: the second is refused at its own name line, naming the first.
  CustomTypes dup = make_type_registry({{"custom_bad/duplicate_first.glsl", read_text(data("custom_bad/duplicate_first.glsl"))},
                                        {"custom_bad/duplicate_second.glsl", read_text(data("custom_bad/duplicate_second.glsl"))}});
  REQUIRE(dup.errors.size() == 1);
  CHECK(dup.errors[0].format().find("custom_bad/duplicate_second.glsl:3: node 'Dup': a custom type named 'Dup' shadows the custom "
                                    "node type 'Dup' (defined in custom_bad/duplicate_first.glsl:2)") != std::string::npos);
}

TEST_CASE("custom: a scene whose custom file is broken says so at the node that uses it") {
  const std::string scene = R"({
  "custom": ["custom_bad/signature_mismatch.glsl"],
  "materials": { "m": { "type": "diffuse" } },
  "nodes": {
    "blob": { "type": "Blob", "a": 1 },
    "obj": { "type": "object", "input": "blob", "material": "m" }
  },
  "objects": ["obj"]
})";
  Result<Scene> s = load_scene_from_string(scene, data("scene.json"));
  REQUIRE_FALSE(s.ok());
  const std::string text = s.error_text();
  INFO(text);
  CHECK(text.find("custom_bad/signature_mismatch.glsl:5: node 'Blob': function Blob is") != std::string::npos);
  CHECK(text.find("scene.json:5: node 'blob': node type 'Blob' is defined by custom file 'custom_bad/signature_mismatch.glsl', "
                  "which has errors") != std::string::npos);
  // a custom file that does not exist is named at its entry
  std::string missing = scene;
  missing.replace(missing.find("custom_bad/signature_mismatch.glsl"), 34, "nowhere/none.glsl");
  Result<Scene> m = load_scene_from_string(missing, data("scene.json"));
  REQUIRE_FALSE(m.ok());
  CHECK(m.error_text().find("scene.json:2: cannot read custom file 'nowhere/none.glsl'") != std::string::npos);
}

TEST_CASE("custom: the generator emits each custom file once under #line of its own name") {
  std::string text = kScene;
  // a second node of the same custom type
  text.replace(text.find("\"obj\":"), 6, "\"o2\": { \"type\": \"Octa\", \"s\": 0.5 },\n    \"obj2\": { \"type\": \"object\", \"input\": \"o2\", \"material\": \"m\" },\n    \"obj\":");
  text.replace(text.find("[\"obj\"]"), 7, "[\"obj\", \"obj2\"]");
  Result<Scene> s = load_scene_from_string(text, "scene.json", all_sources());
  INFO(s.error_text());
  REQUIRE(s.ok());
  auto compiled = compile_scene(*s);
  REQUIRE(compiled.ok());
  const std::string& src = compiled->source;
  auto count = [&](const std::string& needle) {
    std::size_t n = 0;
    for (std::size_t at = src.find(needle); at != std::string::npos; at = src.find(needle, at + 1)) ++n;
    return n;
  };
  CHECK(count("float Octa(in vec3 p, in float s)") == 1);
  CHECK(count("#line 1 \"octa.glsl\"") == 1);
  CHECK(count("vec3 Twist(vec3 p, float rate)") == 1);
  // the Lipschitz bound divides the transform's distance; the ProcSDF vec3 goes as three floats
  CHECK(src.find("* 0.666666667;") != std::string::npos);
  CHECK(src.find(".x, g_") != std::string::npos);
  // the custom transform is its own statement, not part of a similarity chain
  CHECK(src.find("= Twist(p") != std::string::npos);
  // the custom lines know whose code they are
  bool attributed = false;
  for (const LineOrigin& o : compiled->line_origins)
    if (o.file == "octa.glsl" && o.line == 7) attributed = o.node == "o1, o2";
  CHECK(attributed);
}

TEST_CASE("custom: a glslang error in custom code is reported at the custom file's line and node") {
  const std::string scene = R"({
  "custom": ["custom_bad/glslang_error.glsl"],
  "materials": { "m": { "type": "diffuse" } },
  "nodes": { "b": { "type": "Broken", "s": 1 }, "obj": { "type": "object", "input": "b", "material": "m" } },
  "objects": ["obj"]
})";
  Result<Scene> s = load_scene_from_string(scene, data("scene.json"));
  INFO(s.error_text());
  REQUIRE(s.ok());
  auto compiled = compile_scene(*s);
  REQUIRE(compiled.ok());
  auto spirv = vk::compile_glsl(*compiled);
  REQUIRE_FALSE(spirv.ok());
  const Diagnostic& d = spirv.errors().front();
  INFO(spirv.error_text());
  CHECK(d.file == "custom_bad/glslang_error.glsl");
  CHECK(d.line == 6);
  CHECK(d.node == "b");
  CHECK(d.message.find("undefined_thing") != std::string::npos);
}

TEST_CASE("custom: the CPU evaluator names custom nodes without a CPU twin - with twins it matches the device") {
  Result<Scene> loaded = load_scene_from_string(kScene, "scene.json", all_sources());
  REQUIRE(loaded.ok());
  Scene scene = *loaded;
  Status missing = CpuField::missing_cpu_functions(scene);
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error_text().find("node 'o1': custom node of type 'Octa' (from octa.glsl) has no CPU evaluator") != std::string::npos);
  CHECK(std::isnan(CpuField(scene).evaluate(glm::dvec3(0.1)).distance));  // no crash, a NaN

  // CPU twins written from the GLSL above, in double
  auto types = std::make_shared<TypeRegistry>(scene.registry());
  REQUIRE(types->set_cpu_primitive("Octa", [](const glm::dvec3& p, const ParamValues& v) {
    const glm::dvec3 a = glm::abs(p);
    return (a.x + a.y + a.z - v[0].v.x) * 0.57735027;
  }).ok());
  REQUIRE(types->set_cpu_primitive("Shifted", [](const glm::dvec3& p, const ParamValues& v) {
    return glm::length(p - v[0].v) - v[1].v.x;
  }).ok());
  REQUIRE(types->set_cpu_operation("Blend", [](std::span<const double> in, const ParamValues& v) {
    const double a = in[0], b = in[1], k = v[0].v.x;
    const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
    return b + (a - b) * h - k * h * (1.0 - h);
  }).ok());
  REQUIRE(types->set_cpu_point_map("Twist", [](const glm::dvec3& p, const ParamValues& v) {
    const double c = std::cos(v[0].v.x * p.y), s = std::sin(v[0].v.x * p.y);
    return glm::dvec3(c * p.x - s * p.z, p.y, s * p.x + c * p.z);
  }).ok());
  CHECK_FALSE(types->set_cpu_primitive("Twist", nullptr).ok());
  scene.types = types;
  REQUIRE(CpuField::missing_cpu_functions(scene).ok());
  CpuField cpu(scene);

  auto probe = compile_scene(scene, GeneratorOptions{KernelKind::Probe});
  REQUIRE(probe.ok());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<std::array<float, 3>> points;
  for (int i = 0; i < 500; ++i) points.push_back({float(u(rng)), float(u(rng)), float(u(rng))});
  auto context = test::make_context();
  auto gpu = vk::probe_distances(*context, *probe, points);
  REQUIRE(gpu.ok());
  double worst = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double want = cpu.evaluate(glm::dvec3(points[i][0], points[i][1], points[i][2])).distance;
    test::keep_worst(worst, std::abs((*gpu)[i] - want) / std::max(1.0, std::abs(want)));
  }
  CHECK(worst < 1e-4);  // float against double, a few operations deep
  test::check_validation_clean(*context);
}

TEST_CASE("custom: ProcSDF's checkerboard and a native material render without NaN - the native one uses NEE") {
  const std::string dir = test::source_path("samples/custom");
  std::vector<CustomSource> sources = {{"checkerboard.glsl", read_text(dir + "/checkerboard.glsl")},
                                       {"stripes.glsl", read_text(dir + "/stripes.glsl")}};
  const char* scene_text = R"({
  "camera": { "position": [0, 0, 4], "target": [0, 0, 0], "fov_y": 40 },
  "render": { "width": 32, "height": 24, "samples": 4, "max_bounces": 3 },
  "materials": {
    "checks": { "type": "Checkerboard", "color": [1, 0, 0], "divide_by": 0.1 },
    "stripes": { "type": "Stripes", "color": [0.8, 0.2, 0.2], "frequency": 5 },
    "lamp": { "type": "emissive", "strength": 5 }
  },
  "nodes": {
    "a": { "type": "sphere", "radius": 0.8 }, "a_at": { "type": "translate", "input": "a", "offset": [-0.9, 0, 0] },
    "b": { "type": "sphere", "radius": 0.8 }, "b_at": { "type": "translate", "input": "b", "offset": [0.9, 0, 0] },
    "l": { "type": "sphere", "radius": 0.3 }, "l_at": { "type": "translate", "input": "l", "offset": [0, 2, 1] },
    "oa": { "type": "object", "input": "a_at", "material": "checks" },
    "ob": { "type": "object", "input": "b_at", "material": "stripes" },
    "ol": { "type": "object", "input": "l_at", "material": "lamp" }
  },
  "objects": ["oa", "ob", "ol"]
})";
  Result<Scene> s = load_scene_from_string(scene_text, "materials.json", sources);
  INFO(s.error_text());
  REQUIRE(s.ok());
  auto compiled = compile_scene(*s);
  REQUIRE(compiled.ok());
  CHECK(compiled->source.find("Checkerboard_procsdf_scatter(position, normal, wo, inside, u") != std::string::npos);
  CHECK(compiled->source.find("Stripes_evaluate(position, normal, wo, wi, inside") != std::string::npos);
  auto context = test::make_context();
  std::uint32_t nan = 1;
  vk::RenderStats stats;
  ImageRGBA32F image = test::render_scene(*context, *s, &stats);
  nan = stats.counters[shader_interface::kCounterNanDropped];
  CHECK(nan == 0);
  double sum = 0;
  for (float v : image.pixels) {
    REQUIRE(std::isfinite(v));
    sum += v;
  }
  CHECK(sum > 0);
  test::check_validation_clean(*context);
}

TEST_CASE("custom: a declared Lipschitz bound of 2 renders without the holes the undeclared field shows") {
  // A thin spherical shell whose field is twice its distance: without a bound the tracer steps
  // twice too far and jumps through the shell; with `// lipschitz 2` it is an exact distance.
  const std::string body = R"(// float_params radius thickness
float Shell(vec3 p, float radius, float thickness) {
    return 2.0 * (abs(length(p) - radius) - thickness);
}
)";
  const std::string scene_text = R"({
  "camera": { "position": [0, 0, 4], "target": [0, 0, 0], "fov_y": 40 },
  "world": { "sky_top": [0, 0, 0], "sky_bottom": [0, 0, 0] },
  "render": { "width": 48, "height": 48, "samples": 1, "max_bounces": 0, "max_steps": 256 },
  "materials": { "white": { "type": "emissive", "color": [1, 1, 1] } },
  "nodes": { "s": { "type": "Shell", "radius": 1, "thickness": 0.02 },
             "o": { "type": "object", "input": "s", "material": "white" } },
  "objects": ["o"]
})";
  auto context = test::make_context();
  auto holes = [&](bool declared) {
    const std::string text = "// type primitive\n// name Shell\n" + std::string(declared ? "// lipschitz 2\n" : "") + body;
    Result<Scene> s = load_scene_from_string(scene_text, "shell.json", {{"shell.glsl", text}});
    INFO(s.error_text());
    REQUIRE(s.ok());
    ImageRGBA32F image = test::render_scene(*context, *s);
    // Truth: the ray through the pixel's centre and its four corners all meet the sphere of
    // radius 1 (the shell's middle), analytically; such a pixel must show the shell.
    const Scene& sc = *s;
    const double t = std::tan(20.0 * M_PI / 180.0);
    int missed = 0, covered = 0;
    for (int j = 0; j < 48; ++j)
      for (int i = 0; i < 48; ++i) {
        bool all_hit = true;
        for (auto [a, b] : {std::pair{0.5, 0.5}, {0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}}) {
          const double x = 2.0 * (i + a) / 48 - 1.0, y = 1.0 - 2.0 * (j + b) / 48;
          const glm::dvec3 d = glm::normalize(glm::dvec3(x * t, y * t, -1.0));
          const glm::dvec3 o = sc.camera.position;
          const double bq = glm::dot(o, d), disc = bq * bq - (glm::dot(o, o) - 0.99 * 0.99);
          all_hit = all_hit && disc > 0;
        }
        if (!all_hit) continue;
        ++covered;
        if (image.pixels[4 * std::size_t(j * 48 + i)] < 0.5f) ++missed;
      }
    REQUIRE(covered > 500);
    return double(missed) / covered;
  };
  const double without = holes(false), with = holes(true);
  INFO("holes without the bound: " << without << ", with: " << with);
  CHECK(without > 0.5);   // most rays jump through the undeclared shell
  CHECK(with < 0.01);     // a hole fraction at the level of float noise
}

TEST_CASE("custom: procsdf check finds a NaN - a Lipschitz 3 declared as 1 - and calls an exact sphere exact") {
  auto context = test::make_context();
  const ProbeFunction probe = vk::field_check_probe(*context);
  FieldCheckOptions options;
  options.points_per_axis = 20;
  auto check = [&](const std::string& file) {
    const std::string path = "custom_check/" + file;
    Result<FieldCheckReport> r = check_custom_primitive({path, read_text(data(path))}, options, probe);
    INFO(r.error_text());
    REQUIRE(r.ok());
    return std::move(r).value();
  };
  const FieldCheckReport nan = check("nan_near_point.glsl");
  INFO(nan.text());
  CHECK_FALSE(nan.ok());
  CHECK(nan.nan_count + nan.inf_count > 0);
  REQUIRE(nan.first_inf_at);
  CHECK(glm::length(*nan.first_inf_at - glm::dvec3(0.5)) < 0.35);  // in the planted ball

  const FieldCheckReport steep = check("lipschitz3_declared1.glsl");
  INFO(steep.text());
  CHECK_FALSE(steep.ok());
  CHECK(steep.lipschitz_estimate == doctest::Approx(3.0).epsilon(0.03));
  CHECK(steep.overstep > 2.5);  // 3 where a sample lies on the line through the centre
  CHECK(steep.text().find("FAULT: the field oversteps") != std::string::npos);
  CHECK(steep.text().find("declare `// lipschitz 3.1`") != std::string::npos);

  const FieldCheckReport exact = check("exact_sphere.glsl");
  INFO(exact.text());
  CHECK(exact.ok());
  CHECK(exact.classification == "exact distance");
  CHECK(exact.lipschitz_estimate == doctest::Approx(1.0).epsilon(0.02));
  CHECK(exact.overstep > 0.9);  // a distance: the ratio nears 1 along the centre's lines
  CHECK(exact.overstep <= 1.0);
  REQUIRE(exact.has_inside);
  CHECK(exact.inside_max.x == doctest::Approx(1.0).epsilon(0.15));
  test::check_validation_clean(*context);
}

// A shipped sample passes the project's own checker: every custom file parses, and each primitive
// passes `procsdf check` (no NaN, no overstep, its declared bounds and exactness hold).
TEST_CASE("custom: every sample custom file parses and passes procsdf check - and the showcase scene loads and compiles") {
  auto context = test::make_context();
  const ProbeFunction probe = vk::field_check_probe(*context);
  FieldCheckOptions options;
  options.points_per_axis = 24;
  int files = 0, primitives = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::source_path("samples/custom"))) {
    if (entry.path().extension() != ".glsl") continue;
    ++files;
    const std::string f = entry.path().filename().string();
    const std::string text = read_text(entry.path().string());
    ParsedCustomType parsed = parse_custom_glsl(text, f);
    INFO(f << ": " << format_diagnostics(parsed.errors));
    CHECK(parsed.errors.empty());
    if (parsed.node && parsed.node->category == NodeCategory::Primitive) {
      ++primitives;
      Result<FieldCheckReport> report = check_custom_primitive({f, text}, options, probe);
      REQUIRE(report.ok());
      INFO(report->text());
      CHECK(report->ok());
      CHECK(report->overstep <= 1.05);
    }
  }
  CHECK(files >= 8);
  CHECK(primitives >= 2);
  Result<Scene> s = load_scene_file(test::source_path("samples/custom/custom_showcase.json"));
  INFO(s.error_text());
  REQUIRE(s.ok());
  auto compiled = compile_scene(*s);
  REQUIRE(compiled.ok());
  CHECK(vk::compile_glsl(*compiled).ok());
}
