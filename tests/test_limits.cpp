// The limits of procsdf/limits.h (docs/ROBUSTNESS.md, "Limits"): a scene past one of them is a
// located error that says what was expected, found before an allocation fails or a recursion
// overflows the stack, and a scene at a limit still loads, generates and evaluates. Each test
// here fails without its check: the loader would accept the scene, or the generator, the CPU
// evaluator or the importer would recurse 99,000 levels deep and crash.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "procsdf/cpu_field.h"
#include "procsdf/generator.h"
#include "procsdf/limits.h"
#include "procsdf/procsdf_import.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/shader_compiler.h"

namespace fs = std::filesystem;
using namespace procsdf;

namespace {

// A scene of one object over a chain: a sphere, then `transforms` rotations, then the object,
// one node per line: node i is on line i + 4 (the sphere is node 0).
std::string chain_scene(int transforms) {
  std::string s = "{\n\"materials\": {\"m\": {\"type\": \"diffuse\"}},\n\"nodes\": {\n";
  s += "\"n0\": {\"type\": \"sphere\", \"radius\": 0.5},\n";
  for (int i = 1; i <= transforms; ++i)
    s += "\"n" + std::to_string(i) + "\": {\"type\": \"rotate_y\", \"input\": \"n" + std::to_string(i - 1) +
         "\", \"degrees\": 1},\n";
  s += "\"obj\": {\"type\": \"object\", \"input\": \"n" + std::to_string(transforms) + "\", \"material\": \"m\"}\n";
  s += "},\n\"objects\": [\"obj\"]\n}\n";
  return s;
}

// A scene of `count` spheres, each on its own line, in one union.
std::string wide_scene(std::size_t count) {
  std::string s = "{\n\"materials\": {\"m\": {\"type\": \"diffuse\"}},\n\"nodes\": {\n";
  std::string inputs;
  for (std::size_t i = 0; i < count; ++i) {
    s += "\"s" + std::to_string(i) + "\": {\"type\": \"sphere\"},\n";
    inputs += (i ? ", \"s" : "\"s") + std::to_string(i) + "\"";
  }
  s += "\"all\": {\"type\": \"union\", \"inputs\": [" + inputs + "]},\n";
  s += "\"obj\": {\"type\": \"object\", \"input\": \"all\", \"material\": \"m\"}\n},\n\"objects\": [\"obj\"]\n}\n";
  return s;
}

std::string temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("procsdf_limits_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

}  // namespace

TEST_CASE("limits: a 99000-deep chain loads into one clean error at the node where it passes 1000") {
  Result<Scene> s = load_scene_from_string(chain_scene(99000), "deep.json");
  REQUIRE_FALSE(s.ok());
  REQUIRE(s.errors().size() == 1);
  const Diagnostic& d = s.errors().front();
  INFO(d.format());
  // n0 is 1 deep, n999 is 1000 deep, n1000 the first past the limit; it is on line 1004.
  CHECK(d.file == "deep.json");
  CHECK(d.line == 1004);
  CHECK(d.node == "n1000");
  CHECK(d.message.find("more than 1000 nodes deep here ('n1000' -> 'n999' -> 'n998' -> ... -> 'n0', 1001 nodes)") !=
        std::string::npos);
  CHECK(d.message.find("expected at most 1000 nodes along any chain of inputs") != std::string::npos);
}

TEST_CASE("limits: a chain too deep built in code is an error of the generator - not a stack overflow") {
  Result<Scene> at_limit = load_scene_from_string(chain_scene(998), "deep.json");
  REQUIRE(at_limit.ok());
  // 99,000 more rotations between the object and its shape: far more than the stack would take
  // were the generator (which recurses along inputs) to go down them.
  Scene deep = *at_limit;
  Node object = deep.nodes.back();
  deep.nodes.pop_back();
  const Node rotation = deep.nodes[1];
  for (int i = 999; i < 99990; ++i) {
    Node n = rotation;
    n.name = "n" + std::to_string(i);
    n.inputs = {"n" + std::to_string(i - 1)};
    deep.nodes.push_back(std::move(n));
  }
  object.inputs = {deep.nodes.back().name};
  deep.nodes.push_back(object);
  Result<CompiledScene> compiled = compile_scene(deep);
  REQUIRE_FALSE(compiled.ok());
  CHECK(compiled.error_text().find("more than 1000 nodes deep") != std::string::npos);
}

TEST_CASE("limits: a chain of exactly 1000 nodes loads - compiles with glslang - evaluates on the CPU") {
  // The sphere, 998 rotations and the object: 1000 nodes along the chain.
  Result<Scene> s = load_scene_from_string(chain_scene(998), "deep.json");
  INFO(s.error_text());
  REQUIRE(s.ok());
  Result<CompiledScene> compiled = compile_scene(*s);
  INFO(compiled.error_text());
  REQUIRE(compiled.ok());
  Result<vk::CompileResult> spirv = vk::compile_glsl(*compiled);
  INFO(spirv.error_text());
  CHECK(spirv.ok());
  // Rotations about y leave the sphere at the origin where it was.
  CHECK(CpuField(*s).evaluate(glm::dvec3(0, 2, 0)).distance == doctest::Approx(1.5));
  Result<Scene> one_more = load_scene_from_string(chain_scene(999), "deep.json");
  CHECK_FALSE(one_more.ok());
}

TEST_CASE("limits: a ProcSDF project 100000 links deep is an import error - not a stack overflow") {
  // Sphere (pin 1) -> 100,000 Rotation_X -> Object node -> Final node.
  const int count = 100000;
  std::string g = "\"0\": {\"inputFloat\": [1.0], \"nodeName\": \"Sphere\", \"outputIDS\": [1]},\n";
  std::string ids = "0", links = "[1, 10]";
  for (int i = 1; i <= count; ++i) {
    const int in = 10 * i, out = 10 * i + 1;
    g += "\"" + std::to_string(i) + "\": {\"inputFloat\": [1.0], \"inputIDs\": [" + std::to_string(in) +
         "], \"nodeName\": \"Rotation_X\", \"outputIDS\": [" + std::to_string(out) + "]},\n";
    ids += ", " + std::to_string(i);
    links += ", [" + std::to_string(out) + ", " + std::to_string(10 * (i + 1)) + "]";
  }
  const int object = count + 1, final = count + 2;
  g += "\"" + std::to_string(object) + "\": {\"inputIDs\": [" + std::to_string(10 * object) +
       "], \"materialID\": \"0\", \"nodeName\": \"Object node\", \"outputIDS\": [" + std::to_string(10 * object + 1) + "]},\n";
  g += "\"" + std::to_string(final) + "\": {\"inputIDs\": [" + std::to_string(10 * final) + "], \"nodeName\": \"Final node\"},\n";
  ids += ", " + std::to_string(object) + ", " + std::to_string(final);
  links += ", [" + std::to_string(10 * object + 1) + ", " + std::to_string(10 * final) + "]";
  const std::string project =
      "{\"materialSettings\": {\"0\": {\"color\": [1, 0, 0], \"materialType\": \"Diffuse\"}, \"materialID\": [0]},\n"
      "\"nodeGraphSettings\": {\n" + g + "\"nodeID\": [" + ids + "],\n\"nodeLink\": [" + links + "]},\n"
      "\"renderSettings\": {\"renderDebugColor\": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], \"renderDebugValues\": [false, false, false, false], "
      "\"renderValues\": [16, 10, 16, 1000]},\n"
      "\"worldSettings\": {\"cameraOrigin\": [0, 0, 5], \"focalLength\": 1, \"horizonBottomColor\": [1, 1, 1], "
      "\"horizonTopColor\": [0.5, 0.7, 1]}}\n";
  Result<Scene> s = import_procsdf(project, "deep.procsdf");
  REQUIRE_FALSE(s.ok());
  INFO(s.error_text());
  CHECK(s.errors().size() == 1);
  CHECK(s.error_text().find("deep.procsdf:") == 0);
  CHECK(s.error_text().find("more than 1000 nodes deep here") != std::string::npos);
}

TEST_CASE("limits: more than 100000 nodes are refused at the nodes key - 100000 load and generate") {
  Result<Scene> over = load_scene_from_string(wide_scene(limits::kMaxNodes - 1), "wide.json");  // + union + object
  REQUIRE_FALSE(over.ok());
  REQUIRE(over.errors().size() == 1);
  CHECK(over.errors().front().format() ==
        "wide.json:3: \"nodes\" holds 100001 nodes; expected at most 100000 (docs/ROBUSTNESS.md, \"Limits\")");

  // At the limit the scene loads, validates and generates (each step linear in the nodes).
  Result<Scene> at = load_scene_from_string(wide_scene(limits::kMaxNodes - 2), "wide.json");
  INFO(at.error_text());
  REQUIRE(at.ok());
  CHECK(at->nodes.size() == limits::kMaxNodes);
  Result<CompiledScene> compiled = compile_scene(*at);
  INFO(compiled.error_text());
  CHECK(compiled.ok());

  // A scene built in code is held to the same limit by validate_scene.
  Scene code = *at;
  code.nodes.insert(code.nodes.begin(), code.nodes.front());
  code.nodes.front().name = "one_more";
  const Diagnostics d = validate_scene(code);
  REQUIRE(d.size() == 1);
  CHECK(d.front().message.find("the scene has 100001 nodes; expected at most 100000") != std::string::npos);
}

TEST_CASE("limits: a union of 12000 inputs compiles - no nesting as deep as its inputs") {
  // The fold of an n-ary union as one nested call would be 12,000 calls deep, past the 10,000
  // glslang's parser takes ("memory exhausted"); one statement per step it is flat. One sphere
  // feeds every input, so the shader holds little else.
  std::string inputs = "\"s\"";
  for (int i = 1; i < 12000; ++i) inputs += ", \"s\"";
  Result<Scene> s = load_scene_from_string(
      "{\"materials\": {\"m\": {\"type\": \"diffuse\"}},\n\"nodes\": {\"s\": {\"type\": \"sphere\"},\n"
      "\"all\": {\"type\": \"union\", \"inputs\": [" + inputs + "]},\n"
      "\"obj\": {\"type\": \"object\", \"input\": \"all\", \"material\": \"m\"}},\n\"objects\": [\"obj\"]}\n",
      "wide.json");
  REQUIRE(s.ok());
  Result<CompiledScene> compiled = compile_scene(*s);
  REQUIRE(compiled.ok());
  CHECK(compiled->source.find("op_union(op_union(") == std::string::npos);
  Result<vk::CompileResult> spirv = vk::compile_glsl(*compiled);
  INFO(spirv.error_text().substr(0, 2000));
  CHECK(spirv.ok());
}

TEST_CASE("limits: a small graph that doubles at each level is refused where it passes 1000000 evaluations") {
  // u0 = sphere, u(k) = union(u(k-1), u(k-1)): 2^(k+1) - 1 evaluations per point on the CPU, and
  // as many statements for the generator once transforms make each path a point of its own.
  std::string s = "{\n\"materials\": {\"m\": {\"type\": \"diffuse\"}},\n\"nodes\": {\n\"u0\": {\"type\": \"sphere\"},\n";
  for (int k = 1; k <= 40; ++k) {
    const std::string below = "u" + std::to_string(k - 1);
    s += "\"v" + std::to_string(k) + "\": {\"type\": \"translate\", \"input\": \"" + below + "\", \"offset\": [0.1, 0, 0]},\n";
    s += "\"u" + std::to_string(k) + "\": {\"type\": \"union\", \"inputs\": [\"" + below + "\", \"v" + std::to_string(k) + "\"]},\n";
  }
  s += "\"obj\": {\"type\": \"object\", \"input\": \"u40\", \"material\": \"m\"}\n},\n\"objects\": [\"obj\"]\n}\n";
  Result<Scene> loaded = load_scene_from_string(s, "doubling.json");
  REQUIRE_FALSE(loaded.ok());
  REQUIRE(loaded.errors().size() == 1);
  const Diagnostic& d = loaded.errors().front();
  INFO(d.format());
  // u(k) unfolds into 3 * 2^k - 2 evaluations and v(k) into one more than u(k-1): u(19) is the
  // first past 1,000,000 (1,572,862, from its inputs' 786,430 and 786,431).
  CHECK(d.node == "u19");
  CHECK(d.line == 4 + 2 * 19);
  CHECK(d.message.find("unfolds into more than 1000000 node evaluations per point") != std::string::npos);
}

TEST_CASE("limits: image size and samples are capped for scenes in files and in code") {
  Result<Scene> wide = load_scene_from_string(
      "{\n\"render\": {\"width\": 16385, \"samples\": 16777217},\n\"materials\": {\"m\": {\"type\": \"diffuse\"}},\n"
      "\"nodes\": {\"b\": {\"type\": \"sphere\"}, \"o\": {\"type\": \"object\", \"input\": \"b\", \"material\": \"m\"}},\n"
      "\"objects\": [\"o\"]\n}\n",
      "big.json");
  REQUIRE_FALSE(wide.ok());
  const std::string text = wide.error_text();
  INFO(text);
  CHECK(text.find("big.json:2: render width is 16385; expected an integer in [1, 16384]") != std::string::npos);
  CHECK(text.find("big.json:2: render samples is 16777217; expected an integer in [1, 16777216]") != std::string::npos);

  Result<Scene> ok = load_scene_from_string(chain_scene(0), "small.json");
  REQUIRE(ok.ok());
  Scene code = *ok;
  code.render.width = 100000;
  code.render.height = 0;
  code.render.samples = -1;
  const std::string problems = format_diagnostics(validate_scene(code));
  INFO(problems);
  CHECK(problems.find("render width is 100000; expected an integer in [1, 16384]") != std::string::npos);
  CHECK(problems.find("render height is 0; expected an integer in [1, 16384]") != std::string::npos);
  CHECK(problems.find("render samples is -1; expected an integer in [1, 16777216]") != std::string::npos);
  CHECK_FALSE(compile_scene(code).ok());
}

TEST_CASE("limits: a scene file over 64 MiB is refused by its size before it is read") {
  const std::string dir = temp_dir("big_file");
  const std::string path = dir + "/huge.json";
  {
    std::ofstream f(path, std::ios::binary);
    f << "{";
  }
  // Sparse: the file claims 64 MiB + 1 without the disk holding it.
  fs::resize_file(path, limits::kMaxSceneFileBytes + 1);
  Result<Scene> s = load_scene_file(path);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error_text() == path + ": the scene file is 67108865 bytes; expected at most 67108864 (docs/ROBUSTNESS.md, \"Limits\")");
  // The same text given as a string.
  Result<Scene> text = load_scene_from_string(std::string(limits::kMaxSceneFileBytes + 1, ' '), "huge.json");
  REQUIRE_FALSE(text.ok());
  CHECK(text.error_text().find("huge.json: the scene is 67108865 bytes; expected at most 67108864") == 0);
  // A file without a size (a device that never ends) stops being read at the limit.
  if (fs::exists("/dev/zero")) {
    Result<Scene> endless = load_scene_file("/dev/zero");
    REQUIRE_FALSE(endless.ok());
    CHECK(endless.error_text().find("/dev/zero: the scene file is more than 67108864 bytes") == 0);
  }
  fs::remove_all(dir);
}

TEST_CASE("limits: absurd keys - names - value counts and custom lists are located errors") {
  const std::string object = "\"o\": {\"type\": \"object\", \"input\": \"b\", \"material\": \"m\"}";
  auto scene = [&](const std::string& nodes, const std::string& extra = {}) {
    return "{\n" + extra + "\"materials\": {\"m\": {\"type\": \"diffuse\"}},\n\"nodes\": {\n" + nodes + ",\n" + object +
           "\n},\n\"objects\": [\"o\"]\n}\n";
  };
  SUBCASE("a key longer than 4096 bytes") {
    Result<Scene> s = load_scene_from_string(scene("\"b\": {\"type\": \"sphere\"},\n\"" + std::string(5000, 'k') + "\": {}"), "keys.json");
    REQUIRE_FALSE(s.ok());
    CHECK(s.error_text().find("keys.json:5: a key of 5000 bytes; expected at most 4096") == 0);
  }
  SUBCASE("a node name longer than 1024 bytes") {
    const std::string name(2000, 'n');
    Result<Scene> s = load_scene_from_string(
        scene("\"" + name + "\": {\"type\": \"sphere\"},\n\"b\": {\"type\": \"sphere\"}"), "names.json");
    REQUIRE_FALSE(s.ok());
    REQUIRE(s.errors().size() == 1);
    CHECK(s.errors().front().line == 4);
    CHECK(s.errors().front().node == std::string(60, 'n') + "...");
    CHECK(s.errors().front().message.find("the name is 2000 bytes long; expected at most 1024") == 0);
  }
  SUBCASE("more JSON values than the parser keeps lines for") {
    // Two million and one values in an inputs list of 4 bytes each: refused while parsing.
    std::string inputs = "\"b\"";
    inputs.reserve(4 * limits::kMaxJsonValues + 8);
    for (std::size_t i = 0; i < limits::kMaxJsonValues; ++i) inputs += ",\"b\"";
    Result<Scene> s = load_scene_from_string(
        scene("\"b\": {\"type\": \"sphere\"},\n\"u\": {\"type\": \"union\",\n\"inputs\": [" + inputs + "]}"), "values.json");
    REQUIRE_FALSE(s.ok());
    CHECK(s.error_text().find("values.json:6: node 'u': the file holds more than 2000000 JSON values; expected at most that") == 0);
  }
  SUBCASE("more than 1000 custom files") {
    std::string list = "\"a.glsl\"";
    for (int i = 0; i < 1000; ++i) list += ", \"a.glsl\"";
    Result<Scene> s = load_scene_from_string(scene("\"b\": {\"type\": \"sphere\"}", "\"custom\": [" + list + "],\n"), "custom.json");
    REQUIRE_FALSE(s.ok());
    CHECK(s.error_text().find("custom.json:2: \"custom\" lists 1001 files; expected at most 1000") == 0);
  }
  SUBCASE("a custom file over 16 MiB") {
    const std::string dir = temp_dir("big_custom");
    {
      std::ofstream f(dir + "/big.glsl", std::ios::binary);
      f << "// name Big\n";
    }
    fs::resize_file(dir + "/big.glsl", limits::kMaxCustomFileBytes + 1);
    Result<Scene> s = load_scene_from_string(scene("\"b\": {\"type\": \"sphere\"}", "\"custom\": [\"big.glsl\"],\n"),
                                             dir + "/scene.json");
    REQUIRE_FALSE(s.ok());
    INFO(s.error_text());
    CHECK(s.error_text().find("scene.json:2: cannot read custom file 'big.glsl'") != std::string::npos);
    CHECK(s.error_text().find("it is 16777217 bytes; expected at most 16777216") != std::string::npos);
    fs::remove_all(dir);
  }
}

TEST_CASE("validate_scene: a cylinder whose two ends are one point is refused - its distance would be NaN") {
  Result<Scene> s = load_scene_from_string(
      "{\n\"materials\": {\"m\": {\"type\": \"diffuse\"}},\n\"nodes\": {\n"
      "\"c\": {\"type\": \"cylinder\", \"a\": [1, 2, 3], \"b\": [1, 2, 3]},\n"
      "\"o\": {\"type\": \"object\", \"input\": \"c\", \"material\": \"m\"}\n},\n\"objects\": [\"o\"]\n}\n",
      "cylinder.json");
  REQUIRE_FALSE(s.ok());
  CHECK(s.error_text() == "cylinder.json:4: node 'c': a cylinder's ends a and b must differ");
}
