// Untrusted scenes (docs/ROBUSTNESS.md): custom code is code. Under LoadOptions::allow_custom_code
// = false (`--no-custom-code`) a scene with custom nodes or materials is refused at each entry,
// and without it the same scene loads and renders; a "custom" path that leaves the scene's folder
// (a "../", an absolute path, a symbolic link) is refused unless allow_custom_outside is set.
// Through the public API (procsdf/procsdf.h), as an embedding program would load a scene.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "procsdf/procsdf.h"
#include "procsdf/procsdf_import.h"
#include "test_support.h"

namespace fs = std::filesystem;
using namespace procsdf;

namespace {

const char* kBlob = R"(// type primitive
// name Blob
// float_params size
float Blob(vec3 p, float size) {
    return length(p) - size;
}
)";

// A scene whose node "b" is a Blob from `custom_entry`, its "custom" list on line 2.
std::string blob_scene(const std::string& custom_entry) {
  return "{\n\"custom\": [\"" + custom_entry + "\"],\n"
         "\"render\": {\"width\": 16, \"height\": 12, \"samples\": 2},\n"
         "\"materials\": {\"m\": {\"type\": \"diffuse\"}},\n"
         "\"nodes\": {\"b\": {\"type\": \"Blob\", \"size\": 0.8}, \"o\": {\"type\": \"object\", \"input\": \"b\", \"material\": \"m\"}},\n"
         "\"objects\": [\"o\"]\n}\n";
}

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream f(path, std::ios::binary);
  f << text;
  REQUIRE(f.good());
}

// A fresh folder holding scenes/ (where the scenes are) and outside.glsl beside it.
struct Folders {
  fs::path root, scenes;
  explicit Folders(const std::string& name) {
    root = fs::temp_directory_path() / ("procsdf_untrusted_" + name);
    fs::remove_all(root);
    scenes = root / "scenes";
    write(scenes / "nodes" / "blob.glsl", kBlob);
    write(root / "outside.glsl", kBlob);
  }
  ~Folders() { fs::remove_all(root); }
};

LoadOptions no_custom_code() {
  LoadOptions o;
  o.allow_custom_code = false;
  return o;
}

LoadOptions custom_outside() {
  LoadOptions o;
  o.allow_custom_outside = true;
  return o;
}

}  // namespace

TEST_CASE("untrusted: a scene with custom code is refused under no-custom-code - and renders without it") {
  Folders f("no_custom");
  const fs::path scene = f.scenes / "blob.json";
  write(scene, blob_scene("nodes/blob.glsl"));

  Result<Scene> refused = load_scene_file(scene.string(), no_custom_code());
  REQUIRE_FALSE(refused.ok());
  // Only the refusal: not also "unknown node type 'Blob'" for the node its file would have made.
  REQUIRE(refused.errors().size() == 1);
  const Diagnostic& d = refused.errors().front();
  CHECK(d.file == scene.string());
  CHECK(d.line == 2);
  CHECK(d.message.find("custom file 'nodes/blob.glsl' is refused") == 0);
  CHECK(d.message.find("--no-custom-code") != std::string::npos);

  Result<Scene> trusted = load_scene_file(scene.string());
  INFO(trusted.error_text());
  REQUIRE(trusted.ok());
  CHECK(trusted->registry().find_node_type("Blob") != nullptr);
  auto renderer = Renderer::create(*trusted);
  INFO(renderer.error_text());
  REQUIRE(renderer.ok());
  REQUIRE(renderer->render().ok());
  auto image = renderer->read_linear();
  REQUIRE(image.ok());
  // The Blob fills the middle of the image: its pixel is not the sky's.
  const std::size_t centre = (std::size_t(6) * 16 + 8) * 4, corner = 0;
  CHECK(image->pixels[centre] != doctest::Approx(image->pixels[corner]));

  // Custom code a program passes itself is its own and not refused.
  Result<Scene> in_code = load_scene_from_string(blob_scene("nodes/blob.glsl"), scene.string(), {}, no_custom_code());
  CHECK_FALSE(in_code.ok());
  std::string without_list = blob_scene("x");
  without_list.erase(without_list.find("\"custom\""), std::string("\"custom\": [\"x\"],\n").size());
  Result<Scene> given = load_scene_from_string(without_list, "given.json", {{"blob.glsl", kBlob}}, no_custom_code());
  INFO(given.error_text());
  CHECK(given.ok());
}

TEST_CASE("untrusted: a ProcSDF project that embeds custom code is refused under no-custom-code") {
  const std::string path = std::string(PROCSDF_TEST_DATA_DIR) + "/procsdf-v1/test_checkbox_octahedron.procsdf";
  Result<Scene> trusted = load_scene_file(path);
  INFO(trusted.error_text());
  REQUIRE(trusted.ok());
  Result<Scene> refused = load_scene_file(path, no_custom_code());
  REQUIRE_FALSE(refused.ok());
  const std::string text = refused.error_text();
  INFO(text);
  CHECK(text.find(path + ":") == 0);
  CHECK(text.find("embedded custom code 'octahedron.glsl' is refused") != std::string::npos);
  // A project without custom code loads either way.
  const std::string plain = std::string(PROCSDF_TEST_DATA_DIR) + "/procsdf-v1/saturn_with_rings.procsdf";
  CHECK(load_scene_file(plain, no_custom_code()).ok());
}

TEST_CASE("untrusted: custom paths that leave the scene's folder are refused unless allowed") {
  Folders f("outside");
  SUBCASE("a ../ path") {
    const fs::path scene = f.scenes / "up.json";
    write(scene, blob_scene("../outside.glsl"));
    Result<Scene> refused = load_scene_file(scene.string());
    REQUIRE_FALSE(refused.ok());
    REQUIRE(refused.errors().size() == 1);
    const Diagnostic& d = refused.errors().front();
    INFO(d.format());
    CHECK(d.line == 2);
    CHECK(d.message.find("custom file '../outside.glsl' is refused: its '..' leads out of the folder") == 0);
    CHECK(d.message.find((f.root / "outside.glsl").string()) != std::string::npos);
    CHECK(d.message.find("--allow-custom-outside") != std::string::npos);
    Result<Scene> allowed = load_scene_file(scene.string(), custom_outside());
    INFO(allowed.error_text());
    CHECK(allowed.ok());
    // A ../ that comes back into the folder stays inside it.
    write(scene, blob_scene("../scenes/nodes/blob.glsl"));
    CHECK(load_scene_file(scene.string()).ok());
  }
  SUBCASE("an absolute path") {
    const fs::path scene = f.scenes / "absolute.json";
    write(scene, blob_scene((f.root / "outside.glsl").string()));
    Result<Scene> refused = load_scene_file(scene.string());
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error_text().find("is refused: it is an absolute path") != std::string::npos);
    CHECK(load_scene_file(scene.string(), custom_outside()).ok());
    // An absolute path into the scene's own folder is inside.
    write(scene, blob_scene((f.scenes / "nodes" / "blob.glsl").string()));
    Result<Scene> inside = load_scene_file(scene.string());
    INFO(inside.error_text());
    CHECK(inside.ok());
  }
  SUBCASE("a symbolic link that leads out") {
    std::error_code ec;
    fs::create_symlink(f.root / "outside.glsl", f.scenes / "link.glsl", ec);
    if (ec) {
      MESSAGE("no symbolic links here: " << ec.message());
      return;
    }
    const fs::path scene = f.scenes / "link.json";
    write(scene, blob_scene("link.glsl"));
    Result<Scene> refused = load_scene_file(scene.string());
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error_text().find("is refused: a symbolic link on the way leads out of the folder") != std::string::npos);
    CHECK(load_scene_file(scene.string(), custom_outside()).ok());
  }
  SUBCASE("an empty path") {
    // It would resolve to the folder itself: refused as what it is, not as a way out.
    const fs::path scene = f.scenes / "empty.json";
    write(scene, blob_scene(""));
    Result<Scene> refused = load_scene_file(scene.string());
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error_text().find(scene.string() + ":2: a custom file path must not be empty") == 0);
  }
  SUBCASE("the sample scenes name files inside their folders") {
    for (const char* sample : {"samples/custom/custom_showcase.json"}) {
      Result<Scene> s = load_scene_file(test::source_path(sample));
      INFO(s.error_text());
      CHECK(s.ok());
    }
  }
}
