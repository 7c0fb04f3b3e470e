// The scene file's JSON Schema and the loader agree: every mistake the schema test plants in a
// sample scene (tests/data/schema_mistakes.json, checked against docs/scene.schema.json by
// tests/check_scene_schema.py) is one the loader refuses too, and the "$schema" key an editor
// reads is one the loader accepts and ignores.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "procsdf/scene_io.h"
#include "procsdf/scene_schema.h"

namespace fs = std::filesystem;
using namespace procsdf;
using Json = nlohmann::ordered_json;

namespace {

Json read_json(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in, "cannot read " << path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return Json::parse(s.str());
}

fs::path samples_dir() { return fs::path(PROCSDF_SOURCE_DIR) / "samples"; }

}  // namespace

TEST_CASE("scene schema: the loader refuses every mistake the schema test plants") {
  const Json cases = read_json(fs::path(PROCSDF_TEST_DATA_DIR) / "schema_mistakes.json")["cases"];
  REQUIRE(cases.size() > 0);
  for (const Json& c : cases) {
    const fs::path scene_path = samples_dir() / c["scene"].get<std::string>();
    Json scene = read_json(scene_path);
    // Named, not temporaries: a range-for over items() of a temporary would outlive it.
    const Json removed = c.value("remove", Json::array()), set = c.value("set", Json::object());
    for (const Json& pointer : removed) {
      const Json::json_pointer p(pointer.get<std::string>());
      scene.at(p.parent_pointer()).erase(p.back());
    }
    for (const auto& item : set.items()) scene[Json::json_pointer(item.key())] = item.value();
    const std::string name = c["name"].get<std::string>();
    // Loaded as if from the sample's own path, so a scene's custom files are found beside it.
    const Result<Scene> loaded = load_scene_from_string(scene.dump(2), scene_path.string());
    CHECK_MESSAGE(!loaded, "the loader accepts " << name);
  }
}

TEST_CASE("scene schema: the loader accepts a $schema key and ignores it") {
  const fs::path path = samples_dir() / "scenes" / "default.json";
  Json scene = read_json(path);
  const Result<Scene> plain = load_scene_from_string(scene.dump(), path.string());
  REQUIRE(plain);
  scene["$schema"] = "../../docs/scene.schema.json";
  const Result<Scene> with_schema = load_scene_from_string(scene.dump(), path.string());
  REQUIRE_MESSAGE(with_schema, with_schema.error_text());
  CHECK(*with_schema == *plain);
}

TEST_CASE("scene schema: it is JSON of draft-07 with a definition for every built-in type") {
  const Json schema = Json::parse(scene_schema_json());
  CHECK(schema["$schema"] == "http://json-schema.org/draft-07/schema#");
  for (const NodeType& t : node_types()) {
    CAPTURE(t.name);
    REQUIRE(schema["definitions"].contains("node." + t.name));
    for (const ParamSpec& p : t.params) CHECK(schema["definitions"]["node." + t.name]["properties"].contains(p.name));
  }
  for (const MaterialType& t : material_types()) {
    CAPTURE(t.name);
    REQUIRE(schema["definitions"].contains("material." + t.name));
    for (const ParamSpec& p : t.params) CHECK(schema["definitions"]["material." + t.name]["properties"].contains(p.name));
  }
}
