// The scene loader and saver: every file under tests/data/bad must be refused with a message that
// names the file, the exact line, the node and what was expected; every sample scene loads and
// survives a save/load round trip; parameter edits are checked like the loader checks them; and
// truncated or corrupted scene text gives an error or a valid scene, never a crash or a hang.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "procsdf/scene.h"
#include "procsdf/scene_io.h"

namespace fs = std::filesystem;
using namespace procsdf;

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in, "cannot read " << path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path bad_dir() { return fs::path(PROCSDF_TEST_DATA_DIR) / "bad"; }

std::vector<fs::path> sample_scenes() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(fs::path(PROCSDF_SOURCE_DIR) / "samples" / "scenes"))
    if (e.path().extension() == ".json") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// A bad file and what its first diagnostic must say: "file.json:LINE:" (the exact line of the
// mistake), "node 'name'" where the mistake is inside a node, and the words of what was expected.
struct BadCase {
  const char* file;
  std::vector<std::string> expected;
};

const std::vector<BadCase>& bad_cases() {
  static const std::vector<BadCase> cases = {
      // JSON syntax. A missing comma is found at the token after it (as jq and Python report it),
      // with a hint naming the line where the comma belongs; a trailing comma is reported at the
      // comma itself, which is the line to edit.
      {"missing_comma.json",
       {"missing_comma.json:8:", "invalid JSON", "unexpected string literal", "',' missing at the end of line 7"}},
      {"trailing_comma.json",
       {"trailing_comma.json:5:", "invalid JSON", "trailing ','", "line 6"}},
      {"truncated.json", {"truncated.json:8:", "invalid JSON", "unexpected end of input"}},
      {"top_level_array.json", {"top_level_array.json:1:", "one JSON object", "got an array"}},
      {"number_overflow.json",
       {"number_overflow.json:7:", "node 'ball'", "1e999", "too large", "finite number"}},
      {"duplicate_node_name.json",
       {"duplicate_node_name.json:9:", "node 'ball'", "a second node named 'ball'", "line 7", "unique"}},
      {"duplicate_parameter.json",
       {"duplicate_parameter.json:8:", "node 'ring'", "duplicate key 'major_radius'", "line 7"}},

      // Unknown keys list the valid names.
      {"unknown_top_level_key.json",
       {"unknown_top_level_key.json:4:", "unknown key 'lights'", "expected one of", "camera", "materials", "objects"}},
      {"unknown_camera_key.json",
       {"unknown_camera_key.json:6:", "unknown key 'fov'", "\"camera\"", "fov_y", "position"}},
      {"unknown_render_key.json",
       {"unknown_render_key.json:4:", "unknown key 'spp'", "\"render\"", "samples", "max_bounces"}},
      {"unknown_world_key.json",
       {"unknown_world_key.json:5:", "unknown key 'sky_color'", "\"world\"", "sky_top, sky_bottom, sky_strength"}},
      {"unknown_node_type.json",
       {"unknown_node_type.json:7:", "node 'ring'", "unknown node type 'tours'", "known types:", "sphere", "torus", "rotate_x", "object"}},
      {"unknown_parameter.json",
       {"unknown_parameter.json:9:", "node 'ring'", "unknown parameter 'major_radus'", "torus", "major_radius, minor_radius"}},
      {"last_key_before_brace.json",
       {"last_key_before_brace.json:12:", "node 'pill'", "unknown parameter 'segments'", "a, b, radius"}},
      {"unknown_material_type.json",
       {"unknown_material_type.json:5:", "material 'plastic'", "unknown material type 'glossy'", "diffuse, metal, dielectric, emissive"}},
      {"material_without_type.json",
       {"material_without_type.json:4:", "material 'clay'", "needs \"type\"", "diffuse"}},
      {"unsupported_version.json", {"unsupported_version.json:2:", "format version 2", "\"procsdf\": 1"}},

      // Parameter types and ranges.
      {"string_radius.json",
       {"string_radius.json:7:", "node 'ball'", "parameter 'radius' must be a number", "got a string"}},
      {"vec3_two_numbers.json",
       {"vec3_two_numbers.json:8:", "node 'lifted'", "parameter 'offset'", "3 numbers", "array of 2"}},
      {"negative_radius.json",
       {"negative_radius.json:7:", "node 'ball'", "parameter 'radius' is -1", "expected a value in [0, "}},
      {"roughness_out_of_range.json",
       {"roughness_out_of_range.json:4:", "material 'steel'", "parameter 'roughness' is 2", "expected a value in [0, 1]"}},
      {"value_on_next_line.json",  // the value's own line, not its key's
       {"value_on_next_line.json:11:", "node 'frame'", "parameter 'thickness' is -0.05", "[0, "}},
      {"vec3_element_on_own_line.json",
       {"vec3_element_on_own_line.json:11:", "node 'cube'", "parameter 'size'[1] is -1", "[0, "}},
      {"zero_plane_normal.json",
       {"zero_plane_normal.json:7:", "node 'floor'", "parameter 'normal'", "zero vector"}},
      {"fractional_width.json",
       {"fractional_width.json:4:", "render width must be an integer", "640.5"}},
      {"camera_position_equals_target.json",
       {"camera_position_equals_target.json:5:", "position and target are the same point", "distinct"}},

      // The graph.
      {"missing_input_node.json",
       {"missing_input_node.json:8:", "node 'lifted'", "input 'bal' names no node"}},
      {"inputs_on_own_lines.json",  // the line of the offending element of "inputs"
       {"inputs_on_own_lines.json:14:", "node 'all'", "input 'cone' names no node"}},
      {"cycle.json", {"cycle.json:8:", "node 'b'", "cycle", "a -> b -> a"}},
      {"union_one_input.json",
       {"union_one_input.json:8:", "node 'both'", "union", "2 or more inputs", "got 1"}},
      {"subtraction_three_inputs.json",  // the line of "inputs", not of the node's name
       {"subtraction_three_inputs.json:12:", "node 'carved'", "subtraction", "exactly 2 inputs", "got 3"}},
      {"primitive_with_input.json",
       {"primitive_with_input.json:8:", "node 'ball'", "sphere", "takes no inputs"}},
      {"input_and_inputs.json",  // reported at the second of the two keys
       {"input_and_inputs.json:10:", "node 'both'", "either \"input\"", "not both"}},
      {"object_as_input.json",
       {"object_as_input.json:9:", "node 'moved'", "input 'planet' is an object node"}},
      {"object_without_material.json",
       {"object_without_material.json:8:", "node 'planet'", "needs a material", "\"material\""}},
      {"undefined_material.json",
       {"undefined_material.json:10:", "node 'planet'", "material 'gold' is not defined", "defined: clay, steel"}},
      {"objects_names_non_object.json",
       {"objects_names_non_object.json:12:", "node 'ball'", "a sphere node", "object nodes"}},
      {"objects_names_missing_node.json",
       {"objects_names_missing_node.json:10:", "node 'moon'", "'moon'", "no node"}},
      {"empty_objects.json", {"empty_objects.json:10:", "no objects", "at least one"}},
      {"missing_objects.json", {"missing_objects.json:1:", "missing \"objects\"", "object nodes"}},
  };
  return cases;
}

// A scene with a value other than the default in every field, every node type and every material
// type, built from the node table so that a new row is covered without editing this test.
std::string scene_with_non_default_values() {
  auto pick = [](const ParamSpec& p, int k) {
    glm::dvec3 v = p.default_value;
    for (int c = 0; c < 3; ++c) {
      const double step = 0.125 * (k + c + 1);
      double x = v[c] + step;
      if (x > p.max) x = v[c] - step;
      if (x < p.min) x = 0.5 * (p.min + p.max);
      v[c] = x;
    }
    return v;
  };
  auto params_json = [&](const std::vector<ParamSpec>& specs) {
    std::string out;
    for (std::size_t i = 0; i < specs.size(); ++i) {
      const ParamSpec& p = specs[i];
      if (p.kind == ParamKind::Name) continue;
      const glm::dvec3 v = pick(p, int(i));
      std::ostringstream s;
      s.precision(17);
      if (p.kind == ParamKind::Float) s << ", \"" << p.name << "\": " << v.x;
      else s << ", \"" << p.name << "\": [" << v.x << ", " << v.y << ", " << v.z << "]";
      out += s.str();
    }
    return out;
  };

  std::string materials, nodes, objects;
  for (const MaterialType& m : material_types()) {
    if (!materials.empty()) materials += ",\n";
    materials += "    \"m_" + m.name + "\": { \"type\": \"" + m.name + "\"" + params_json(m.params) + " }";
  }
  nodes += "    \"p1\": { \"type\": \"sphere\", \"radius\": 0.5 },\n";
  nodes += "    \"p2\": { \"type\": \"box\", \"size\": [1, 2, 3] },\n";
  int object_count = 0;
  for (const NodeType& t : node_types()) {
    if (t.category == NodeCategory::Object) continue;
    std::string inputs;
    if (t.max_inputs == 1) inputs = ", \"input\": \"p1\"";
    else if (t.max_inputs != 0) inputs = ", \"inputs\": [\"p1\", \"p2\"]";
    const std::string name = "n_" + t.name;
    nodes += "    \"" + name + "\": { \"type\": \"" + t.name + "\"" + inputs + params_json(t.params) + " },\n";
    const MaterialType& m = material_types()[std::size_t(object_count) % material_types().size()];
    const std::string object = "o_" + t.name;
    nodes += "    \"" + object + "\": { \"type\": \"object\", \"input\": \"" + name +
             "\", \"material\": \"m_" + m.name + "\" },\n";
    objects += (objects.empty() ? "\"" : ", \"") + object + "\"";
    ++object_count;
  }
  nodes.erase(nodes.size() - 2);  // the last ",\n"
  return "{\n"
         "  \"procsdf\": 1,\n"
         "  \"camera\": { \"position\": [1.5, 2.25, -7], \"target\": [0.5, 0.25, 0.125],\n"
         "              \"up\": [0, 0, 1], \"fov_y\": 55.5, \"aperture\": 0.05, \"focus_distance\": 6.5 },\n"
         "  \"world\": { \"sky_top\": [0.1, 0.2, 0.3], \"sky_bottom\": [0.4, 0.5, 0.6], \"sky_strength\": 2.5 },\n"
         "  \"render\": { \"width\": 321, \"height\": 123, \"samples\": 17, \"max_bounces\": 3,\n"
         "              \"max_steps\": 99, \"max_distance\": 55.5, \"seed\": 4000000000,\n"
         "              \"exposure\": -1.5, \"tonemap\": \"filmic\", \"russian_roulette\": false,\n"
         "              \"next_event_estimation\": false, \"debug_bounces_color\": [1, 0, 1],\n"
         "              \"debug_distance_color\": [0, 1, 0], \"debug_steps_color\": [0.25, 0.5, 4] },\n"
         "  \"custom\": [\"twist.glsl\", \"stripes.glsl\"],\n"
         "  \"materials\": {\n" + materials + "\n  },\n"
         "  \"nodes\": {\n" + nodes + "\n  },\n"
         "  \"objects\": [" + objects + "]\n"
         "}\n";
}

// A node of a scene built in code: the type's defaults, then the given values.
Node make_node(const std::string& name, const std::string& type, std::vector<std::string> inputs,
               std::vector<std::pair<std::string, ParamValue>> values = {}) {
  const NodeType* t = find_node_type(type);
  REQUIRE(t);
  Node n;
  n.name = name;
  n.type = type;
  n.inputs = std::move(inputs);
  for (const ParamSpec& p : t->params) n.params.push_back(ParamValue{p.default_value, {}});
  for (auto& [param, value] : values) {
    const int i = t->param_index(param);
    REQUIRE(i >= 0);
    n.params[std::size_t(i)] = value;
  }
  return n;
}

Material make_material(const std::string& name, const std::string& type) {
  const MaterialType* t = find_material_type(type);
  REQUIRE(t);
  Material m;
  m.name = name;
  m.type = type;
  for (const ParamSpec& p : t->params) m.params.push_back(ParamValue{p.default_value, {}});
  return m;
}

Scene scene_built_in_code() {
  Scene s;
  s.materials.push_back(make_material("clay", "diffuse"));
  s.nodes.push_back(make_node("ball", "sphere", {}, {{"radius", ParamValue{glm::dvec3(0.5, 0, 0), {}}}}));
  s.nodes.push_back(make_node("cube", "box", {}));
  s.nodes.push_back(make_node("both", "smooth_union", {"ball", "cube"}));
  s.nodes.push_back(make_node("lifted", "translate", {"both"}, {{"offset", ParamValue{glm::dvec3(0, 1, 0), {}}}}));
  s.nodes.push_back(make_node("thing", "object", {"lifted"}, {{"material", ParamValue{glm::dvec3(0), "clay"}}}));
  s.objects = {"thing"};
  // Settings that only code sets today must still survive a save and a load.
  s.render.russian_roulette = false;
  s.render.debug_steps_color = glm::dvec3(1, 0, 0);
  return s;
}

// What a load of damaged text may give: diagnostics that each say something and name the file, or
// a scene that passes the graph checks and survives a round trip.
void check_load_is_sane(const std::string& text, const std::string& name) {
  Result<Scene> r = load_scene_from_string(text, name);
  if (!r) {
    REQUIRE_FALSE(r.errors().empty());
    for (const Diagnostic& d : r.errors()) {
      REQUIRE_FALSE(d.message.empty());
      REQUIRE(d.file == name);
      REQUIRE(d.line >= 0);
    }
    return;
  }
  REQUIRE(validate_scene(*r).empty());
  Result<Scene> again = load_scene_from_string(save_scene_to_string(*r), name);
  REQUIRE(again.ok());
  REQUIRE(*again == *r);
}

}  // namespace

TEST_CASE("scene loader: every bad scene file is refused with its file - line - node and expectation") {
  std::set<std::string> listed;
  for (const BadCase& c : bad_cases()) {
    const std::string file = c.file;
    CAPTURE(file);
    listed.insert(c.file);
    const fs::path path = bad_dir() / c.file;
    REQUIRE(fs::exists(path));
    Result<Scene> r = load_scene_file(path.string());
    REQUIRE_FALSE(r.ok());
    REQUIRE_FALSE(r.errors().empty());
    const std::string first = r.errors().front().format();
    CAPTURE(first);
    for (const std::string& want : c.expected) CHECK_MESSAGE(first.find(want) != std::string::npos, "missing: " << want);
    // The same text loaded from memory gives the same first message under the given name.
    Result<Scene> from_string = load_scene_from_string(read_text(path), c.file);
    REQUIRE_FALSE(from_string.ok());
    CHECK(from_string.errors().front().message == r.errors().front().message);
    CHECK(from_string.errors().front().line == r.errors().front().line);
  }
  // Every file in the folder has its expectations here.
  for (const auto& e : fs::directory_iterator(bad_dir())) {
    CAPTURE(e.path().filename().string());
    CHECK(listed.count(e.path().filename().string()) == 1);
  }
  CHECK(listed.size() >= 20);
}

TEST_CASE("scene loader: an unknown key lists the parameters of that type - structural keys aside") {
  const std::string text = R"({
  "materials": { "clay": { "type": "diffuse", "colour": [1, 0, 0] } },
  "nodes": {
    "ball": { "type": "sphere" },
    "both": { "type": "union", "inputs": ["ball", "ball"], "k": 0.5 },
    "planet": { "type": "object", "input": "both", "material": "clay" }
  },
  "objects": ["planet"]
})";
  Result<Scene> r = load_scene_from_string(text, "keys.json");
  REQUIRE_FALSE(r.ok());
  // Both mistakes are reported in one pass, each at its own line.
  REQUIRE(r.errors().size() == 2);
  const std::string colour = r.errors()[0].format();
  CAPTURE(colour);
  CHECK(colour.find("keys.json:2:") != std::string::npos);
  CHECK(colour.find("unknown parameter 'colour'") != std::string::npos);
  CHECK(colour.find("color") != std::string::npos);
  const std::string k = r.errors()[1].format();
  CAPTURE(k);
  CHECK(k.find("keys.json:5: node 'both': unknown parameter 'k'") != std::string::npos);
  CHECK(k.find("takes no parameters") != std::string::npos);
}

TEST_CASE("scene loader: JSON syntax errors point at the line to edit") {
  struct LineCase {
    const char* text;
    int line;
    const char* words;
  };
  const LineCase cases[] = {
      {"{\n  \"nodes\": {\n    \"ball\": { \"type\": tru }\n  }\n}", 3, "invalid literal"},
      // A raw newline inside a string: the line the string is on, not the next.
      {"{\n  \"nodes\": {\n    \"ball\": { \"type\": \"sphe\nre\" }\n  }\n}", 3, "control character"},
      // A value missing after ':' with the closing brace on the next line: the key's line.
      {"{\n  \"nodes\": {\n    \"ball\": { \"type\":\n    }\n  }\n}", 3, "value is missing"},
      // Array elements on their own lines, one comma left out, one trailing.
      {"{\n  \"objects\": [\n    \"a\"\n    \"b\"\n  ]\n}", 4, "',' missing at the end of line 3"},
      {"{\n  \"objects\": [\n    \"a\",\n    \"b\",\n  ]\n}", 4, "trailing ','"},
      // The end of the input: the last line that has something on it, not the blank lines after.
      {"{\n  \"nodes\": {\n    \"ball\": { \"type\": \"sphere\" }\n\n\n", 3, "end of input"},
      {"{\n  \"nodes\": {}\n}\n{}", 4, "expected end of input"},
      // Windows line ends count the same.
      {"{\r\n  \"nodes\": {\r\n    \"ring\": { \"type\": \"tours\" }\r\n  },\r\n  \"objects\": [\"ring\"]\r\n}\r\n", 3,
       "node 'ring': unknown node type 'tours'"},
  };
  for (const LineCase& c : cases) {
    const std::string text = c.text;
    CAPTURE(text);
    Result<Scene> r = load_scene_from_string(text, "lines.json");
    REQUIRE_FALSE(r.ok());
    const std::string first = r.errors().front().format();
    CAPTURE(first);
    CHECK(first.rfind("lines.json:" + std::to_string(c.line) + ":", 0) == 0);
    CHECK(first.find(c.words) != std::string::npos);
  }
}

TEST_CASE("scene loader: every sample scene loads and survives save and load") {
  const std::vector<fs::path> samples = sample_scenes();
  REQUIRE_FALSE(samples.empty());
  for (const fs::path& path : samples) {
    CAPTURE(path.string());
    Result<Scene> first = load_scene_file(path.string());
    INFO(first.error_text());
    REQUIRE(first.ok());
    CHECK(first->source_file == path.string());
    CHECK_FALSE(first->objects.empty());
    const std::string saved = save_scene_to_string(*first);
    Result<Scene> second = load_scene_from_string(saved, "saved.json");
    INFO(second.error_text());
    REQUIRE(second.ok());
    CHECK(*second == *first);
    // Saving is stable: the saved text saves to itself.
    CHECK(save_scene_to_string(*second) == saved);
  }
}

TEST_CASE("scene loader: a scene with non-default values everywhere survives save and load") {
  const std::string text = scene_with_non_default_values();
  // The custom files are read relative to the scene: it lives, in name, beside the samples.
  Result<Scene> first = load_scene_from_string(text, std::string(PROCSDF_SOURCE_DIR) + "/samples/custom/everything.json");
  INFO(text);
  INFO(first.error_text());
  REQUIRE(first.ok());
  const Scene& s = *first;

  // The scene really is non-default everywhere, so the round trip checks every field.
  const Camera camera;
  const World world;
  const RenderSettings render;
  CHECK(s.camera.position != camera.position);
  CHECK(s.camera.target != camera.target);
  CHECK(s.camera.up != camera.up);
  CHECK(s.camera.fov_y != camera.fov_y);
  CHECK(s.camera.aperture != camera.aperture);
  CHECK(s.camera.focus_distance != camera.focus_distance);
  CHECK(s.world.sky_top != world.sky_top);
  CHECK(s.world.sky_bottom != world.sky_bottom);
  CHECK(s.world.sky_strength != world.sky_strength);
  CHECK(s.render.width != render.width);
  CHECK(s.render.height != render.height);
  CHECK(s.render.samples != render.samples);
  CHECK(s.render.max_bounces != render.max_bounces);
  CHECK(s.render.max_steps != render.max_steps);
  CHECK(s.render.max_distance != render.max_distance);
  CHECK(s.render.seed == 4000000000u);
  CHECK(s.render.exposure != render.exposure);
  CHECK(s.render.tonemap == "filmic");
  CHECK(s.render.russian_roulette != render.russian_roulette);
  CHECK(s.render.next_event_estimation != render.next_event_estimation);
  CHECK(s.render.debug_bounces_color == glm::dvec3(1, 0, 1));
  CHECK(s.render.debug_distance_color == glm::dvec3(0, 1, 0));
  CHECK(s.render.debug_steps_color == glm::dvec3(0.25, 0.5, 4));
  CHECK(s.custom.size() == 2);
  CHECK(s.materials.size() == material_types().size());
  for (const Material& m : s.materials) {
    const MaterialType* t = find_material_type(m.type);
    REQUIRE(t);
    for (std::size_t i = 0; i < t->params.size(); ++i) {
      CAPTURE(m.name);
      CAPTURE(t->params[i].name);
      CHECK(m.params[i].v != t->params[i].default_value);
    }
  }
  std::set<std::string> types;
  for (const Node& n : s.nodes) {
    types.insert(n.type);
    const NodeType* t = find_node_type(n.type);
    REQUIRE(t);
    if (n.name == "p1" || n.name == "p2") continue;
    for (std::size_t i = 0; i < t->params.size(); ++i) {
      if (t->params[i].kind == ParamKind::Name) continue;
      CAPTURE(n.name);
      CAPTURE(t->params[i].name);
      CHECK(n.params[i].v != t->params[i].default_value);
    }
  }
  CHECK(types.size() == node_types().size());

  const std::string saved = save_scene_to_string(s);
  Result<Scene> second = load_scene_from_string(saved, std::string(PROCSDF_SOURCE_DIR) + "/samples/custom/saved.json");
  INFO(second.error_text());
  REQUIRE(second.ok());
  CHECK(*second == s);
  CHECK(save_scene_to_string(*second) == saved);
}

TEST_CASE("scene saver: defaults are written explicitly") {
  const std::string minimal = R"({
  "materials": { "steel": { "type": "metal" } },
  "nodes": {
    "ball": { "type": "sphere" },
    "planet": { "type": "object", "input": "ball", "material": "steel" }
  },
  "objects": ["planet"]
})";
  Result<Scene> loaded = load_scene_from_string(minimal, "minimal.json");
  INFO(loaded.error_text());
  REQUIRE(loaded.ok());
  CHECK(loaded->camera == Camera{});
  CHECK(loaded->world == World{});
  CHECK(loaded->render == RenderSettings{});
  const std::string saved = save_scene_to_string(*loaded);
  CAPTURE(saved);
  for (const char* key : {"procsdf", "camera", "position", "target", "up", "fov_y", "aperture",
                          "focus_distance", "world", "sky_top", "sky_bottom", "sky_strength",
                          "render", "width", "height", "samples", "max_bounces", "max_steps",
                          "max_distance", "seed", "exposure", "tonemap", "russian_roulette",
                          "next_event_estimation", "materials", "color",
                          "roughness", "nodes", "radius", "input", "material", "objects"}) {
    CAPTURE(key);
    CHECK(saved.find("\"" + std::string(key) + "\":") != std::string::npos);
  }
  CHECK(saved.find("\"clamp\"") != std::string::npos);
  // Written defaults read back as the same values.
  Result<Scene> again = load_scene_from_string(saved, "saved.json");
  REQUIRE(again.ok());
  CHECK(*again == *loaded);
  CHECK(again->find_node("ball")->params[0].v.x == 1.0);
  CHECK(again->find_material("steel")->params[0].v == glm::dvec3(0.9));
}

TEST_CASE("scene saver: save_scene_file writes a file that loads back equal") {
  const Scene s = scene_built_in_code();
  const fs::path path = fs::temp_directory_path() / "procsdf_test_scene_io_saved.json";
  REQUIRE(save_scene_file(s, path.string()).ok());
  Result<Scene> back = load_scene_file(path.string());
  INFO(back.error_text());
  REQUIRE(back.ok());
  CHECK(*back == s);
  fs::remove(path);
  const Status failed = save_scene_file(s, (fs::temp_directory_path() / "no_such_dir" / "x.json").string());
  CHECK_FALSE(failed.ok());
  CHECK(failed.error_text().find("cannot write") != std::string::npos);
  Result<Scene> missing = load_scene_file((bad_dir() / "no_such_file.json").string());
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error_text().find("no_such_file.json: cannot open") != std::string::npos);
}

TEST_CASE("set_parameter: validates like the loader and changes only the value") {
  Result<Scene> loaded = load_scene_file((fs::path(PROCSDF_SOURCE_DIR) / "samples/scenes/default.json").string());
  REQUIRE(loaded.ok());
  Scene s = *loaded;
  const Scene before = s;

  SUBCASE("a good value") {
    REQUIRE(set_parameter(s, "ball", "radius", glm::dvec3(0.4)).ok());
    CHECK(s.find_node("ball")->params[0].v == glm::dvec3(0.4, 0, 0));
    REQUIRE(set_parameter(s, "lifted", "offset", glm::dvec3(1, 2, 3)).ok());
    CHECK(s.find_node("lifted")->params[0].v == glm::dvec3(1, 2, 3));
    REQUIRE(set_parameter(s, "clay", "color", glm::dvec3(0.1, 0.2, 0.3)).ok());
    CHECK(s.find_material("clay")->params[0].v == glm::dvec3(0.1, 0.2, 0.3));
    CHECK(validate_scene(s).empty());
  }
  SUBCASE("an unknown parameter lists the valid ones") {
    const Status r = set_parameter(s, "ball", "radus", glm::dvec3(0.4));
    REQUIRE_FALSE(r.ok());
    const std::string e = r.error_text();
    CAPTURE(e);
    CHECK(e.find("node 'ball'") != std::string::npos);
    CHECK(e.find("'radus'") != std::string::npos);
    CHECK(e.find("radius") != std::string::npos);
    CHECK(s == before);
  }
  SUBCASE("a parameter of another type (the wrong owner)") {
    // roughness belongs to metal materials, not to a sphere, nor to a diffuse material.
    Status r = set_parameter(s, "ball", "roughness", glm::dvec3(0.5));
    REQUIRE_FALSE(r.ok());
    CHECK(r.error_text().find("'roughness'") != std::string::npos);
    r = set_parameter(s, "clay", "roughness", glm::dvec3(0.5));
    REQUIRE_FALSE(r.ok());
    CAPTURE(r.error_text());
    CHECK(r.error_text().find("'clay'") != std::string::npos);
    CHECK(r.error_text().find("color") != std::string::npos);  // what it does have
    r = set_parameter(s, "moon", "radius", glm::dvec3(0.5));
    REQUIRE_FALSE(r.ok());
    CHECK(r.error_text().find("'moon'") != std::string::npos);
    r = set_parameter(s, "sphere_obj", "material", glm::dvec3(0));
    REQUIRE_FALSE(r.ok());
    CHECK(s == before);
  }
  SUBCASE("out of range, not finite, or a zero normal") {
    Status r = set_parameter(s, "ball", "radius", glm::dvec3(-1));
    REQUIRE_FALSE(r.ok());
    CAPTURE(r.error_text());
    CHECK(r.error_text().find("node 'ball'") != std::string::npos);
    CHECK(r.error_text().find("'radius' is -1") != std::string::npos);
    CHECK(r.error_text().find("[0, ") != std::string::npos);
    CHECK_FALSE(set_parameter(s, "clay", "color", glm::dvec3(0.5, 1.5, 0.5)).ok());
    CHECK_FALSE(set_parameter(s, "ball", "radius", glm::dvec3(std::nan(""))).ok());
    CHECK_FALSE(set_parameter(s, "ball", "radius", glm::dvec3(HUGE_VAL)).ok());
    CHECK_FALSE(set_parameter(s, "floor", "normal", glm::dvec3(0)).ok());
    CHECK(s == before);
  }
}

TEST_CASE("validate_scene: a scene built in code passes - and a broken one names the node") {
  Scene s = scene_built_in_code();
  INFO(format_diagnostics(validate_scene(s)));
  CHECK(validate_scene(s).empty());
  // It also saves and loads back to itself.
  Result<Scene> back = load_scene_from_string(save_scene_to_string(s), "code.json");
  INFO(back.error_text());
  REQUIRE(back.ok());
  CHECK(*back == s);

  SUBCASE("a missing input") {
    s.find_node("lifted")->inputs.clear();
    const Diagnostics d = validate_scene(s);
    REQUIRE_FALSE(d.empty());
    const std::string e = d.front().format();
    CAPTURE(e);
    CHECK(e.find("node 'lifted'") != std::string::npos);
    CHECK(e.find("exactly 1 input, got 0") != std::string::npos);
  }
  SUBCASE("an input naming no node") {
    s.find_node("both")->inputs[1] = "cone";
    const Diagnostics d = validate_scene(s);
    REQUIRE_FALSE(d.empty());
    CHECK(d.front().format().find("node 'both': input 'cone' names no node") != std::string::npos);
  }
  SUBCASE("a value out of range") {
    s.find_node("ball")->params[0].v.x = -2;
    const Diagnostics d = validate_scene(s);
    REQUIRE_FALSE(d.empty());
    CAPTURE(d.front().format());
    CHECK(d.front().format().find("node 'ball': parameter 'radius' is -2") != std::string::npos);
  }
  SUBCASE("a parameter list of the wrong size") {
    s.find_node("cube")->params.clear();
    const Diagnostics d = validate_scene(s);
    REQUIRE_FALSE(d.empty());
    CHECK(d.front().format().find("node 'cube'") != std::string::npos);
  }
  SUBCASE("a duplicate node name") {
    s.nodes.push_back(make_node("cube", "sphere", {}));
    const Diagnostics d = validate_scene(s);
    REQUIRE_FALSE(d.empty());
    CHECK(d.front().format().find("node 'cube'") != std::string::npos);
  }
  SUBCASE("a long chain is not a problem for the cycle check") {
    // Depth-first search by recursion would overflow the stack long before this. The chain is
    // deeper than limits::kMaxGraphDepth, which the same search reports (test_limits.cpp).
    std::string below = "lifted";
    for (int i = 0; i < 99000; ++i) {
      const std::string name = "t" + std::to_string(i);
      s.nodes.push_back(make_node(name, "rotate_y", {below}));
      below = name;
    }
    s.find_node("thing")->inputs = {below};
    const Diagnostics deep = validate_scene(s);
    REQUIRE(deep.size() == 1);
    CHECK(deep.front().format().find("more than 1000 nodes deep") != std::string::npos);
    s.find_node("ball")->type = "translate";
    s.find_node("ball")->inputs = {"t98999"};
    s.find_node("ball")->params = make_node("x", "translate", {}).params;
    const Diagnostics d = validate_scene(s);
    REQUIRE_FALSE(d.empty());
    CHECK(d.front().format().find("cycle") != std::string::npos);
  }
}

TEST_CASE("scene loader: truncated and corrupted scene text never crashes or hangs") {
  int loads = 0, expected_loads = 0;
  for (const fs::path& path : sample_scenes()) {
    const std::string text = read_text(path);
    expected_loads += int(text.size() / 7 + 1) + 200 * 8;
    const std::string name = path.filename().string();
    CAPTURE(name);
    // Every prefix, in steps of 7 characters.
    for (std::size_t n = 0; n <= text.size(); n += 7) {
      CAPTURE(n);
      check_load_is_sane(text.substr(0, n), name);
      ++loads;
    }
    // Single bytes replaced by JSON's structural characters at spread, deterministic positions
    // (a fixed linear congruential sequence, so a failure reproduces).
    std::uint32_t state = 12345;
    for (int k = 0; k < 200; ++k) {
      state = state * 1664525u + 1013904223u;
      const std::size_t at = std::size_t(state >> 8) % text.size();
      for (char c : std::string("\"{}[],:0")) {
        std::string damaged = text;
        damaged[at] = c;
        CAPTURE(at);
        CAPTURE(c);
        check_load_is_sane(damaged, name);
        ++loads;
      }
    }
  }
  // A hang shows as ctest's timeout; how fast the loader is belongs in the bench, not here. The
  // test bounds its own work instead: every prefix and every damaged copy was loaded.
  MESSAGE(loads << " loads");
  CHECK(loads == expected_loads);
}

TEST_CASE("scene loader: degenerate documents") {
  for (const char* text : {"", " ", "\n\n", "null", "1", "\"scene\"", "{", "}", "[]", "{}", "{\"nodes\": {}}",
                           "{\"nodes\": [], \"objects\": {}}", "\xEF\xBB\xBF{}", "{\"nodes\": {\"\": {}}, \"objects\": [\"\"]}"}) {
    CAPTURE(text);
    Result<Scene> r = load_scene_from_string(text, "tiny.json");
    REQUIRE_FALSE(r.ok());
    REQUIRE_FALSE(r.errors().empty());
    CHECK(r.errors().front().line >= 1);
    CHECK(r.errors().front().format().rfind("tiny.json:", 0) == 0);
  }
  // Deep nesting is refused without exhausting the stack.
  const std::string deep = "{\"nodes\": " + std::string(100000, '[') + std::string(100000, ']') + "}";
  CHECK_FALSE(load_scene_from_string(deep, "deep.json").ok());
}
