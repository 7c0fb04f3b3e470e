// The .procsdf importer: every sample project of ProcSDF loads and renders (the one missing its
// custom code fails naming the file); convert-then-render equals rendering the project; and each
// mapping (node parameters, transform order, pins, camera, materials, settings) is checked against
// analytic values of ProcSDF's own formulas, not against a stored output of the importer.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <random>

#include "procsdf/cpu_field.h"
#include "procsdf/generator.h"
#include "procsdf/procsdf_import.h"
#include "procsdf/vk/renderer.h"
#include "test_support.h"

using namespace procsdf;
using glm::dvec2;
using glm::dvec3;

namespace {

std::string project_path(const std::string& name) { return std::string(PROCSDF_TEST_DATA_DIR) + "/procsdf-v1/" + name; }

ImageRGBA32F render_small(vk::VulkanContext& context, Scene scene, int w, int h, int samples) {
  scene.render.width = w;
  scene.render.height = h;
  scene.render.samples = samples;
  auto compiled = compile_scene(scene);
  INFO(compiled.error_text());
  REQUIRE(compiled.ok());
  auto renderer = vk::Renderer::create(context, *compiled, w, h);
  INFO(renderer.error_text());
  REQUIRE(renderer.ok());
  REQUIRE((*renderer)->render(std::uint32_t(samples)).ok());
  CHECK((*renderer)->stats().counters[shader_interface::kCounterNanDropped] == 0);
  auto image = (*renderer)->read_image();
  REQUIRE(image.ok());
  return std::move(image).value();
}

// A minimal project: `nodes` are the node entries (id -> JSON), `ids` their nodeID list, `links`
// the nodeLink list; the Final node (id 1000, input pin 1001) is added, linked from `objects`'
// output pins.
std::string project(const std::string& nodes, const std::string& ids, const std::string& links,
                    const std::string& materials = R"("0": {"color": [1, 0, 0], "materialType": "Diffuse"}, "materialID": [0])",
                    const std::string& world = R"("cameraOrigin": [0, 0, 5], "focalLength": 1.0)",
                    const std::string& render = R"("renderValues": [16, 10, 16, 1000])") {
  return std::string(R"({ "materialSettings": {)") + materials + R"(},
  "nodeGraphSettings": {)" + nodes + R"(, "1000": {"inputIDs": [1001], "nodeName": "Final node"},
    "nodeID": [1000, )" + ids + R"(], "nodeLink": [)" + links + R"(] },
  "renderSettings": {)" + render + R"(},
  "worldSettings": {)" + world + R"(} })";
}

Scene import_text(const std::string& text) {
  Result<Scene> s = import_procsdf(text, "test.procsdf");
  INFO(s.error_text());
  REQUIRE(s.ok());
  return std::move(s).value();
}

// One primitive under an object: node 1 (outputs pin 2), object 10 (input 11, output 12).
Scene one_primitive(const std::string& name, const std::string& values) {
  const std::string nodes = R"("1": {"nodeName": ")" + name + R"(", "outputIDS": [2], )" + values + R"(},
    "10": {"nodeName": "Object node", "inputIDs": [11], "outputIDS": [12], "materialID": "0"})";
  return import_text(project(nodes, "10, 1", "[12, 1001], [2, 11]"));
}

// ProcSDF's (Quilez's) formulas, written here from the format's description.
double box(const dvec3& p, const dvec3& half) {
  const dvec3 q = glm::abs(p) - half;
  return glm::length(glm::max(q, 0.0)) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
}

void check_field(const Scene& scene, const std::function<double(const dvec3&)>& truth, double range = 2.0) {
  CpuField cpu(scene);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-range, range);
  for (int i = 0; i < 300; ++i) {
    const dvec3 p(u(rng), u(rng), u(rng));
    INFO("at " << p.x << ", " << p.y << ", " << p.z);
    REQUIRE(cpu.evaluate(p).distance == doctest::Approx(truth(p)).epsilon(1e-9).scale(1.0));
  }
}

}  // namespace

TEST_CASE("procsdf import: every sample project loads and renders without NaN - the one missing its code names the file") {
  auto context = test::make_context();
  int rendered = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(PROCSDF_TEST_DATA_DIR) + "/procsdf-v1")) {
    const std::string path = entry.path().string();
    INFO(path);
    Result<Scene> s = load_scene_file(path);
    if (entry.path().filename() == "MandelbulbMetallic.procsdf") {
      REQUIRE_FALSE(s.ok());
      CHECK(s.error_text().find("MandelbulbMetallic.procsdf:33: node '21 (Mandelbulb)': uses custom code 'mandelbulb.glsl', "
                                "which this file does not embed") != std::string::npos);
      continue;
    }
    INFO(s.error_text());
    REQUIRE(s.ok());
    Scene scene = *s;
    scene.render.max_bounces = std::min(scene.render.max_bounces, 8);  // the image, not the depth, is under test
    ImageRGBA32F image = render_small(*context, scene, 24, 18, 2);
    double sum = 0;
    for (float v : image.pixels) {
      REQUIRE(std::isfinite(v));
      sum += v;
    }
    CHECK(sum > 0);
    ++rendered;
  }
  CHECK(rendered == 8);
  test::check_validation_clean(*context);
}

TEST_CASE("procsdf import: convert then render gives the same image as rendering the project") {
  auto context = test::make_context();
  const std::filesystem::path out_dir = std::filesystem::temp_directory_path() / "procsdf_convert_test";
  std::filesystem::create_directories(out_dir);
  for (const char* name : {"test_checkbox_octahedron.procsdf", "saturn_with_dielectric_rings.procsdf"}) {
    INFO(name);
    Result<Scene> direct = load_scene_file(project_path(name));
    REQUIRE(direct.ok());
    const std::string json = (out_dir / (std::string(name) + ".json")).string();
    auto written = save_scene_with_custom_code(*direct, json);
    INFO(written.error_text());
    REQUIRE(written.ok());
    Result<Scene> converted = load_scene_file(json);
    INFO(converted.error_text());
    REQUIRE(converted.ok());
    CHECK(converted->nodes == direct->nodes);
    CHECK(converted->materials == direct->materials);
    CHECK(converted->camera == direct->camera);
    CHECK(converted->render == direct->render);
    const ImageRGBA32F a = render_small(*context, *direct, 32, 24, 2);
    const ImageRGBA32F b = render_small(*context, *converted, 32, 24, 2);
    CHECK(a.pixels == b.pixels);
  }
  test::check_validation_clean(*context);
}

TEST_CASE("procsdf import: the camera sits at cameraOrigin and looks down -Z with fov 2 atan(1 / focalLength)") {
  const std::string nodes = R"("1": {"nodeName": "Sphere", "outputIDS": [2], "inputFloat": [1]},
    "10": {"nodeName": "Object node", "inputIDs": [11], "outputIDS": [12], "materialID": "0"})";
  Scene s = import_text(project(nodes, "10, 1", "[12, 1001], [2, 11]", R"("0": {"color": [1, 0, 0], "materialType": "Diffuse"}, "materialID": [0])",
                                R"("cameraOrigin": [1, 2, 3], "focalLength": 2.0, "horizonTopColor": [0.1, 0.2, 0.3], "horizonBottomColor": [0.4, 0.5, 0.6])"));
  CHECK(s.camera.position == dvec3(1, 2, 3));
  CHECK(glm::length(glm::normalize(s.camera.target - s.camera.position) - dvec3(0, 0, -1)) < 1e-12);
  CHECK(s.camera.up == dvec3(0, 1, 0));
  // ProcSDF's image plane: 2 high at distance focalLength, so the top edge is at atan(1 / f)
  CHECK(std::tan(s.camera.fov_y * M_PI / 360.0) == doctest::Approx(0.5));
  CHECK(s.world.sky_top == dvec3(0.1, 0.2, 0.3));
  CHECK(s.world.sky_bottom == dvec3(0.4, 0.5, 0.6));
  // a focal length that cannot be one warns and falls back to 1
  Scene bad = import_text(project(nodes, "10, 1", "[12, 1001], [2, 11]", R"("0": {"color": [1, 0, 0], "materialType": "Diffuse"}, "materialID": [0])",
                                  R"("cameraOrigin": [0, 0, 5], "focalLength": 0)"));
  CHECK(bad.camera.fov_y == doctest::Approx(90.0));
  REQUIRE(bad.warnings.size() == 1);
  CHECK(bad.warnings[0].severity == Severity::Warning);
}

TEST_CASE("procsdf import: each primitive's stored parameters give ProcSDF's field") {
  check_field(one_primitive("Sphere", R"("inputFloat": [1.25])"), [](const dvec3& p) { return glm::length(p) - 1.25; });
  check_field(one_primitive("Box", R"("inputFloat3": [[1, 2, 3]])"), [](const dvec3& p) { return box(p, dvec3(0.5, 1, 1.5)); });
  check_field(one_primitive("RoundBox", R"("inputFloat3": [[0.5, 0.7, 0.9]], "inputFloat": [0.2])"),
              [](const dvec3& p) { return box(p, dvec3(0.5, 0.7, 0.9)) - 0.2; });
  check_field(one_primitive("BoxFrame", R"("inputFloat3": [[1, 0.8, 0.6]], "inputFloat": [0.1])"), [](const dvec3& p0) {
    const dvec3 b(1, 0.8, 0.6);
    const double e = 0.1;
    const dvec3 p = glm::abs(p0) - b, q = glm::abs(p + e) - e;
    auto part = [](const dvec3& a) {
      return glm::length(glm::max(a, 0.0)) + std::min(std::max(a.x, std::max(a.y, a.z)), 0.0);
    };
    return std::min({part(dvec3(p.x, q.y, q.z)), part(dvec3(q.x, p.y, q.z)), part(dvec3(q.x, q.y, p.z))});
  });
  check_field(one_primitive("Torus", R"("inputFloat": [1.2, 0.3])"),
              [](const dvec3& p) { return glm::length(dvec2(glm::length(dvec2(p.x, p.z)) - 1.2, p.y)) - 0.3; });
  // TajMahal's spires: a torus with a negative path radius is a lens, as ProcSDF drew it
  check_field(one_primitive("Torus", R"("inputFloat": [-2.4, 2.42])"),
              [](const dvec3& p) { return glm::length(dvec2(glm::length(dvec2(p.x, p.z)) + 2.4, p.y)) - 2.42; });
  check_field(one_primitive("Cone", R"("inputFloat": [0.5, 0.8660254037844386, 1.5])"), [](const dvec3& p) {
    // Quilez's exact cone: apex at the origin, base at y = -h, c = (sin, cos) of the half-angle
    const dvec2 c(0.5, 0.8660254037844386);
    const double h = 1.5;
    const dvec2 q = h * dvec2(c.x / c.y, -1.0);
    const dvec2 w(glm::length(dvec2(p.x, p.z)), p.y);
    const dvec2 a = w - q * std::clamp(glm::dot(w, q) / glm::dot(q, q), 0.0, 1.0);
    const dvec2 b = w - q * dvec2(std::clamp(w.x / q.x, 0.0, 1.0), 1.0);
    const double k = q.y < 0 ? -1 : 1;
    const double d = std::min(glm::dot(a, a), glm::dot(b, b));
    const double s = std::max(k * (w.x * q.y - w.y * q.x), k * (w.y - q.y));
    return std::sqrt(d) * (s < 0 ? -1 : 1);
  });
  check_field(one_primitive("Capsule", R"("inputFloat3": [[0, -0.5, 0.2], [0.3, 0.6, 0]], "inputFloat": [0.25])"), [](const dvec3& p) {
    const dvec3 a(0, -0.5, 0.2), b(0.3, 0.6, 0);
    const dvec3 pa = p - a, ba = b - a;
    return glm::length(pa - ba * std::clamp(glm::dot(pa, ba) / glm::dot(ba, ba), 0.0, 1.0)) - 0.25;
  });
  // a cylinder along y: the distance to a capped cylinder of radius 0.4 and half-height 0.7
  check_field(one_primitive("Cylinder", R"("inputFloat3": [[0, -0.7, 0], [0, 0.7, 0]], "inputFloat": [0.4])"), [](const dvec3& p) {
    const dvec2 d = glm::abs(dvec2(glm::length(dvec2(p.x, p.z)), p.y)) - dvec2(0.4, 0.7);
    return std::min(std::max(d.x, d.y), 0.0) + glm::length(glm::max(d, 0.0));
  });
}

TEST_CASE("procsdf import: operations take their inputs in pin order - rebuilt from pin ids") {
  // Subtraction a - b where the ids are not in pin order: pin 31 (second) is linked first and
  // the nodes' ids run backwards; the importer must use the arrays, not the numbering.
  const std::string nodes = R"(
    "5": {"nodeName": "Sphere", "outputIDS": [6], "inputFloat": [1.0]},
    "3": {"nodeName": "Sphere", "outputIDS": [4], "inputFloat": [0.5]},
    "7": {"nodeName": "Translation", "inputIDs": [8], "outputIDS": [9], "inputFloat3": [[0.8, 0, 0]]},
    "30": {"nodeName": "Subtraction", "inputIDs": [40, 31], "outputIDS": [32]},
    "20": {"nodeName": "Round", "inputIDs": [21], "outputIDS": [22], "inputFloat": [0.05]},
    "25": {"nodeName": "Onion", "inputIDs": [26], "outputIDS": [27], "inputFloat": [0.02]},
    "10": {"nodeName": "Object node", "inputIDs": [11], "outputIDS": [12], "materialID": "0"})";
  Scene s = import_text(project(nodes, "10, 25, 20, 30, 7, 3, 5",
                                "[4, 8], [9, 31], [6, 40], [32, 21], [22, 26], [27, 11], [12, 1001]"));
  check_field(s, [](const dvec3& p) {
    const double a = glm::length(p) - 1.0, b = glm::length(p - dvec3(0.8, 0, 0)) - 0.5;
    return std::abs(std::max(a, -b) - 0.05) - 0.02;
  });
  const std::string unions = R"(
    "1": {"nodeName": "Sphere", "outputIDS": [2], "inputFloat": [1.0]},
    "3": {"nodeName": "Box", "outputIDS": [4], "inputFloat3": [[1.5, 0.5, 0.5]]},
    "5": {"nodeName": "Union", "inputIDs": [6, 7], "outputIDS": [8]},
    "15": {"nodeName": "Intersection", "inputIDs": [16, 17], "outputIDS": [18]},
    "10": {"nodeName": "Object node", "inputIDs": [11], "outputIDS": [12], "materialID": "0"})";
  Scene u = import_text(project(unions, "10, 15, 5, 3, 1", "[2, 6], [4, 7], [8, 16], [2, 17], [18, 11], [12, 1001]"));
  check_field(u, [](const dvec3& p) {
    const double a = glm::length(p) - 1.0, b = box(p, dvec3(0.75, 0.25, 0.25));
    return std::max(std::min(a, b), a);
  });
}

TEST_CASE("procsdf import: a chain primitive - T1 - T2 - object applies T1 first and rotations are right-handed") {
  // Box -> Translation (1, 0, 0) -> Rotation_Z 90 -> Scale 2: the box's centre moves to (1, 0, 0),
  // then turns to (0, 1, 0), then scales to (0, 2, 0).
  const std::string nodes = R"(
    "1": {"nodeName": "Box", "outputIDS": [2], "inputFloat3": [[0.4, 0.2, 0.2]]},
    "3": {"nodeName": "Translation", "inputIDs": [4], "outputIDS": [5], "inputFloat3": [[1, 0, 0]]},
    "6": {"nodeName": "Rotation_Z", "inputIDs": [7], "outputIDS": [8], "inputFloat": [90]},
    "20": {"nodeName": "Rotation_X", "inputIDs": [21], "outputIDS": [22], "inputFloat": [0]},
    "23": {"nodeName": "Rotation_Y", "inputIDs": [24], "outputIDS": [25], "inputFloat": [0]},
    "9": {"nodeName": "Scale", "inputIDs": [13], "outputIDS": [14], "inputFloat": [2]},
    "10": {"nodeName": "Object node", "inputIDs": [11], "outputIDS": [12], "materialID": "0"})";
  Scene s = import_text(project(nodes, "10, 9, 6, 3, 1, 20, 23",
                                "[2, 4], [5, 7], [8, 21], [22, 24], [25, 13], [14, 11], [12, 1001]"));
  check_field(s, [](const dvec3& p) {
    // undo the scale, then the rotation (+90 about z maps (x, y) to (-y, x)), then the translation
    const dvec3 q = p / 2.0;
    const dvec3 r(q.y, -q.x, q.z);
    return 2.0 * box(r - dvec3(1, 0, 0), dvec3(0.2, 0.1, 0.1));
  });
  CpuField cpu(s);
  CHECK(cpu.evaluate(dvec3(0, 2, 0)).distance < 0);  // the centre, where the chain put it
}

TEST_CASE("procsdf import: materials map to ours - impossible values warn and clamp") {
  const std::string materials = R"(
    "0": {"color": [0.2, 0.3, 0.4], "materialType": "Diffuse"},
    "2": {"color": [0.9, 0.8, 0.7], "inputFloat": [0.35], "materialType": "Metal"},
    "3": {"color": [1, 1, 1], "inputFloat": [0.0, 0.1], "materialType": "Dielectric"},
    "4": {"color": [1, 1, 1], "inputFloat": [0.8, 0.0], "materialType": "Dielectric"},
    "5": {"color": [1, 0.5, 0], "inputFloat": [0.0], "materialType": "Light"},
    "6": {"color": [1, 1, 1], "inputFloat": [3.0], "materialType": "Light"},
    "7": {"color": [1, 1, 1], "inputFloat": [1.5, 0.2], "materialType": "Dielectric"},
    "materialID": [0, 2, 3, 4, 5, 6, 7])";
  std::string nodes = R"("1": {"nodeName": "Sphere", "outputIDS": [2], "inputFloat": [1]})";
  std::string ids = "1", links;
  for (int m : {0, 2, 3, 4, 5, 6, 7}) {
    const int id = 10 + 10 * m;
    nodes += ", \"" + std::to_string(id) + "\": {\"nodeName\": \"Object node\", \"inputIDs\": [" + std::to_string(id + 1) +
             "], \"outputIDS\": [" + std::to_string(id + 2) + "], \"materialID\": \"" + std::to_string(m) + "\"}";
    ids += ", " + std::to_string(id);
    links += std::string(links.empty() ? "" : ", ") + "[2, " + std::to_string(id + 1) + "], [" + std::to_string(id + 2) + ", 1001]";
  }
  // one output pin feeding every object is fine: a node may feed several
  Scene s = import_text(project(nodes, ids, links, materials));
  auto mat = [&](int id) { return *s.find_material("material_" + std::to_string(id)); };
  CHECK(mat(0).type == "diffuse");
  CHECK(mat(0).params[0].v == dvec3(0.2, 0.3, 0.4));
  CHECK(mat(2).type == "metal");
  CHECK(mat(2).params[1].v.x == doctest::Approx(0.35));
  CHECK(mat(3).type == "dielectric");
  CHECK(mat(3).params[1].v.x == 1.5);                        // IOR 0 means nothing: glass
  CHECK(mat(4).params[1].v.x == doctest::Approx(1.0 / 0.8));  // below 1: its reciprocal
  CHECK(mat(7).params[1].v.x == 1.5);                        // a real IOR stays
  CHECK(mat(5).type == "emissive");
  CHECK(mat(5).params[0].v == dvec3(1, 0.5, 0));
  CHECK(mat(5).params[1].v.x == 1.0);  // no energy: a light shows its colour, as in ProcSDF
  CHECK(mat(6).params[1].v.x == 3.0);
  int ior_warnings = 0;
  for (const Diagnostic& w : s.warnings) {
    CHECK(w.severity == Severity::Warning);
    if (w.message.find("IOR") != std::string::npos) {
      ++ior_warnings;
      CHECK(w.subject == "material");
      CHECK(w.line > 0);
    }
  }
  CHECK(ior_warnings == 2);
  // an emissive sphere becomes a light the integrator samples
  auto compiled = compile_scene(s);
  REQUIRE(compiled.ok());
  CHECK(compiled->source.find("int scene_light_count() {\n    return 2;") != std::string::npos);
}

TEST_CASE("procsdf import: render and debug settings map to ours") {
  const std::string nodes = R"("1": {"nodeName": "Sphere", "outputIDS": [2], "inputFloat": [1]},
    "10": {"nodeName": "Object node", "inputIDs": [11], "outputIDS": [12], "materialID": "0"},
    "50": {"nodeName": "Rotation_X", "inputIDs": [51], "outputIDS": [52], "inputFloat": [10]})";
  Scene s = import_text(project(nodes, "10, 1, 50", "[12, 1001], [2, 11]",
                                R"("0": {"color": [1, 0, 0], "materialType": "Diffuse"}, "materialID": [0])",
                                R"("cameraOrigin": [0, 0, 5], "focalLength": 1.0)",
                                R"("renderValues": [25, 200, 102, 500], "renderDebugValues": [true, true, false, true],
                                   "renderDebugColor": [[1, 0, 0], [0, 1, 0], [0, 0, 1]])"));
  CHECK(s.render.max_bounces == 24);  // Max Depth counts the rays of a path
  CHECK(s.render.samples == 200);
  CHECK(s.render.max_steps == 102 * 25);
  CHECK(s.render.max_distance == 500);
  REQUIRE(s.render.debug_bounces_color);
  CHECK(*s.render.debug_bounces_color == dvec3(1, 0, 0));
  CHECK_FALSE(s.render.debug_distance_color);
  REQUIRE(s.render.debug_steps_color);
  CHECK(*s.render.debug_steps_color == dvec3(0, 0, 1));
  // the unconnected rotation is left out, with a warning naming it
  CHECK(s.find_node("rotation_x_50") == nullptr);
  bool warned = false;
  for (const Diagnostic& w : s.warnings) warned = warned || (w.node == "50 (Rotation_X)" && w.message.find("not connected") != std::string::npos);
  CHECK(warned);
  // without the DEBUG master switch, no debug colour
  Scene off = import_text(project(nodes, "10, 1", "[12, 1001], [2, 11]",
                                  R"("0": {"color": [1, 0, 0], "materialType": "Diffuse"}, "materialID": [0])",
                                  R"("cameraOrigin": [0, 0, 5], "focalLength": 1.0)",
                                  R"("renderValues": [16, 10, 16, 1000], "renderDebugValues": [false, true, true, true])"));
  CHECK_FALSE(off.render.debug_bounces_color);
  CHECK_FALSE(off.render.debug_steps_color);
}

TEST_CASE("procsdf import: a stored value that is not a number is an error at its place") {
  const std::string object = R"("10": {"nodeName": "Object node", "inputIDs": [11], "outputIDS": [12], "materialID": "0"})";
  for (const std::string& bad : {std::string(R"(["NaN"])"), std::string("[null]"), std::string(R"(["1.5"])"),
                                 std::string("[true]")}) {
    CAPTURE(bad);
    const std::string nodes = R"("1": {"nodeName": "Sphere", "outputIDS": [2], "inputFloat": )" + bad + "},\n    " + object;
    Result<Scene> s = import_procsdf(project(nodes, "10, 1", "[12, 1001], [2, 11]"), "test.procsdf");
    REQUIRE_FALSE(s.ok());
    CHECK(s.error_text().find("test.procsdf:2: node '1 (Sphere)': node value inputFloat[0] is " + bad.substr(1, bad.size() - 2) +
                              "; expected a finite number") != std::string::npos);
  }
  const std::string box = R"("1": {"nodeName": "Box", "outputIDS": [2], "inputFloat3": [[1, "NaN", 1]]},
    )" + object;
  Result<Scene> b = import_procsdf(project(box, "10, 1", "[12, 1001], [2, 11]"), "test.procsdf");
  REQUIRE_FALSE(b.ok());
  CHECK(b.error_text().find("node value inputFloat3[0] is [1,\"NaN\",1]; expected 3 finite numbers") != std::string::npos);
  // A material's value too.
  const std::string sphere = R"("1": {"nodeName": "Sphere", "outputIDS": [2], "inputFloat": [1]},
    )" + object;
  Result<Scene> m = import_procsdf(
      project(sphere, "10, 1", "[12, 1001], [2, 11]",
              R"("0": {"color": [1, 0, 0], "materialType": "Metal", "inputFloat": ["NaN"]}, "materialID": [0])"),
      "test.procsdf");
  REQUIRE_FALSE(m.ok());
  CHECK(m.error_text().find("material value inputFloat[0] is \"NaN\"") != std::string::npos);
}

TEST_CASE("procsdf import: every render value it changes gets a warning") {
  const std::string nodes = R"("1": {"nodeName": "Sphere", "outputIDS": [2], "inputFloat": [1]},
    "10": {"nodeName": "Object node", "inputIDs": [11], "outputIDS": [12], "materialID": "0"})";
  auto warnings_of = [&](const std::string& render, const std::string& world = R"("cameraOrigin": [0, 0, 5], "focalLength": 1.0)") {
    Scene s = import_text(project(nodes, "10, 1", "[12, 1001], [2, 11]",
                                  R"("0": {"color": [1, 0, 0], "materialType": "Diffuse"}, "materialID": [0])", world, render));
    std::string all;
    for (const Diagnostic& w : s.warnings) all += w.format() + "\n";
    return std::make_pair(s, all);
  };
  const auto huge_result = warnings_of(R"("renderValues": [1e9, 1e9, 1e9, 1e20])");
  const Scene& huge = huge_result.first;
  const std::string& huge_text = huge_result.second;
  CHECK(huge.render.max_bounces == 1024);
  CHECK(huge.render.samples == 1 << 24);
  CHECK(huge.render.max_distance == 1e12);
  for (const char* w : {"renderValues[0] (Max Depth) 1000000000 is outside [1, 1025]; clamped to 1025",
                        "renderValues[1] (Samples) 1000000000 is outside [1, 16777216]; clamped to 16777216",
                        "renderValues[2] (Number of steps) 1000000000 is outside [1, 1048576]; clamped to 1048576",
                        "renderValues[3] (Maximum Trace Distance) 1e+20 is outside [0.001, 1000000000000]; clamped to 1000000000000"})
    CHECK_MESSAGE(huge_text.find(w) != std::string::npos, huge_text);
  const auto negative_result = warnings_of(R"("renderValues": [-1, -1, 2.5, -1])");
  const Scene& negative = negative_result.first;
  const std::string& negative_text = negative_result.second;
  CHECK(negative.render.samples == 1);
  for (const char* w : {"renderValues[0] (Max Depth) -1 is outside [1, 1025]; clamped to 1",
                        "renderValues[1] (Samples) -1 is outside [1, 16777216]; clamped to 1",
                        "renderValues[2] (Number of steps) 2.5 is not a whole number; rounded to 3",
                        "renderValues[3] (Maximum Trace Distance) -1 is outside [0.001, 1000000000000]; clamped to 0.001"})
    CHECK_MESSAGE(negative_text.find(w) != std::string::npos, negative_text);
  const auto fine_result = warnings_of(R"("renderValues": [16, 10, 16, 1000])");
  const Scene& fine = fine_result.first;
  CHECK(fine.render.samples == 10);
  const std::string& fine_text = fine_result.second;
  CHECK(fine_text.empty());
  const auto sky_result = warnings_of(R"("renderValues": [16, 10, 16, 1000])",
                                     R"("cameraOrigin": [0, 0, 5], "focalLength": 1.0, "horizonTopColor": [-1, 0.5, 2e6])");
  const Scene& sky = sky_result.first;
  const std::string& sky_text = sky_result.second;
  CHECK(sky.world.sky_top == dvec3(0, 0.5, 1e6));
  CHECK(sky_text.find("horizonTopColor [-1, 0.5, 2000000] is outside [0, 1e+06]; clamped to [0, 0.5, 1000000]") != std::string::npos);
  Result<Scene> text = import_procsdf(project(nodes, "10, 1", "[12, 1001], [2, 11]",
                                              R"("0": {"color": [1, 0, 0], "materialType": "Diffuse"}, "materialID": [0])",
                                              R"("cameraOrigin": [0, 0, 5], "focalLength": 1.0)",
                                              R"("renderValues": [16, "NaN", 16, 1000])"),
                                      "test.procsdf");
  REQUIRE_FALSE(text.ok());
  CHECK(text.error_text().find("renderValues[1] (Samples) is \"NaN\"; expected a finite number") != std::string::npos);
}

TEST_CASE("procsdf import: embedded custom nodes and materials become custom types of the scene") {
  Result<Scene> s = load_scene_file(project_path("test_checkbox_octahedron.procsdf"));
  INFO(s.error_text());
  REQUIRE(s.ok());
  const NodeType* octa = s->registry().find_node_type("Octahedron");
  REQUIRE(octa);
  CHECK(octa->custom->file.find("test_checkbox_octahedron.procsdf[octahedron.glsl]") != std::string::npos);
  const MaterialType* checks = s->registry().find_material_type("Checkerboard");
  REQUIRE(checks);
  CHECK(checks->interface == MaterialInterface::ProcSdf);
  const Node* node = s->find_node("octahedron_0");
  REQUIRE(node);
  CHECK(node->params[0].v.x == 3.0);
  // the chain Octahedron -> Rotation_X -> Rotation_Y -> Object
  CHECK(s->find_node("rotation_x_7")->inputs[0] == "octahedron_0");
  CHECK(s->find_node("rotation_y_10")->inputs[0] == "rotation_x_7");
  CHECK(s->find_material("material_2")->type == "Checkerboard");
}
