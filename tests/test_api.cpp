// The embedding API (procsdf/procsdf.h, issue 8): the builder, parameter edits, cancellation, every
// failure path with its diagnostic (each followed by a render that shows the renderer still works),
// and the split render: tiles and crops rendered apart equal the full render bit for bit.
#include <doctest/doctest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "procsdf/procsdf.h"
#include "test_support.h"

namespace procsdf {
namespace {

namespace fs = std::filesystem;

RendererOptions test_options() {
  RendererOptions o;
  const char* v = std::getenv("PROCSDF_TEST_VALIDATION");
  o.validation = v && std::string(v) == "1";
  return o;
}

// A small version of samples/scenes/default.json built in code: a ball on a floor under the sky.
Scene small_scene(int width = 48, int height = 36, int samples = 4) {
  SceneBuilder b;
  b.sphere("ball", 0.6)
      .translate("lifted", "ball", {0, 0.6, 0})
      .plane("floor", {0, 1, 0}, 0)
      .diffuse("clay", {0.8, 0.3, 0.2})
      .diffuse("ground", {0.6, 0.6, 0.6})
      .object("ball_obj", "lifted", "clay")
      .object("floor_obj", "floor", "ground")
      .camera({0, 1.2, 4.5}, {0, 0.6, 0})
      .image(width, height, samples);
  Result<Scene> scene = b.build();
  INFO(scene.error_text());
  REQUIRE(scene.ok());
  return std::move(scene).value();
}

Renderer make_renderer(const Scene& scene, RendererOptions options = test_options()) {
  Result<Renderer> r = Renderer::create(scene, options);
  INFO(r.error_text());
  REQUIRE(r.ok());
  return std::move(r).value();
}

ImageRGBA32F render_linear(Renderer& r, std::uint32_t samples, RenderCallbacks callbacks = {}) {
  Status s = r.render(samples, callbacks);
  INFO(s.error_text());
  REQUIRE(s.ok());
  Result<ImageRGBA32F> image = r.read_linear();
  REQUIRE(image.ok());
  return std::move(image).value();
}

void check_clean(Renderer& r) { test::check_validation_clean(r.context()); }

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string file_bytes(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The pixels of `full` inside `rect`, bit for bit equal to `part`.
bool same_pixels(const ImageRGBA32F& full, const PixelRect& rect, const ImageRGBA32F& part) {
  if (part.width != rect.width() || part.height != rect.height()) return false;
  for (int y = 0; y < rect.height(); ++y)
    if (std::memcmp(full.at(rect.x0, rect.y0 + y), part.at(0, y), sizeof(float) * 4 * part.width) != 0)
      return false;
  return true;
}

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("procsdf_test_api_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST_CASE("api: the builder reports every mistake located by node and builds a valid scene") {
  SceneBuilder b;
  b.sphere("ball", -1).node("ring", "tours").object("obj", "ball", "nothing").param("radius", 2);
  Result<Scene> scene = b.build();
  REQUIRE_FALSE(scene.ok());
  const std::string text = scene.error_text();
  INFO(text);
  CHECK(contains(text, "node 'ball': parameter 'radius' is -1"));
  CHECK(contains(text, "node 'ring': unknown node type 'tours'; known types: sphere"));
  CHECK(contains(text, "material 'nothing' is not defined"));
  CHECK(contains(text, "no parameter 'radius' for a object node"));

  const Scene good = small_scene();
  CHECK(good.nodes.size() == 5);
  CHECK(good.objects == std::vector<std::string>{"ball_obj", "floor_obj"});
  // What the builder makes is an ordinary scene: it saves and loads back equal.
  Result<Scene> again = load_scene_from_string(save_scene_to_string(good));
  REQUIRE(again.ok());
  CHECK(*again == good);
}

TEST_CASE("api: the builder registers a custom node from a string and its errors name that file") {
  const std::string glsl = "// type primitive\n// name blob\n// float_params size\n// default size 0.5\n"
                           "float blob(vec3 p, float size) { return length(p) - size; }\n";
  SceneBuilder b;
  b.custom("blob.glsl", glsl).node("b", "blob").param("size", 0.7);
  b.diffuse("clay", {0.8, 0.3, 0.2}).object("b_obj", "b", "clay").image(16, 12, 1);
  Result<Scene> scene = b.build();
  INFO(scene.error_text());
  REQUIRE(scene.ok());
  Renderer r = make_renderer(*scene);
  CHECK(render_linear(r, 1).width == 16);
  REQUIRE(r.set_parameter("b", "size", 0.4).ok());  // a custom parameter is a buffer write too
  check_clean(r);

  SceneBuilder bad;
  bad.custom("blob.glsl", "// type primitive\n// nmae blob\nfloat blob(vec3 p) { return length(p); }\n");
  Result<Scene> failed = bad.build();
  REQUIRE_FALSE(failed.ok());
  INFO(failed.error_text());
  CHECK(contains(failed.error_text(), "blob.glsl:1: missing `// name N`"));
}

TEST_CASE("api: a loaded scene renders and reads back as linear and 8-bit sRGB and saves") {
  Result<Scene> loaded = load_scene_file(test::source_path("samples/scenes/default.json"));
  REQUIRE(loaded.ok());
  Scene scene = std::move(loaded).value();
  scene.render.width = 32;
  scene.render.height = 24;
  Renderer r = make_renderer(scene);
  const ImageRGBA32F linear = render_linear(r, 2);
  CHECK(r.samples_done() == 2);
  CHECK(linear.width == 32);
  CHECK(linear.height == 24);
  Result<ImageSRGB8> srgb = r.read_srgb8();
  REQUIRE(srgb.ok());
  REQUIRE(srgb->pixels.size() == linear.pixels.size());
  for (std::size_t i = 0; i < linear.pixels.size(); i += 4) {
    CHECK(srgb->pixels[i] == encode_srgb8(linear.pixels[i], r.output_settings()));
    CHECK(srgb->pixels[i + 3] == 255);
  }
  const fs::path dir = temp_dir("save");
  CHECK(r.save((dir / "a.png").string()).ok());
  CHECK(r.save((dir / "a.hdr").string()).ok());
  CHECK(fs::file_size(dir / "a.png") > 0);
  Status bad = r.save((dir / "a.tiff").string());
  REQUIRE_FALSE(bad.ok());
  CHECK(contains(bad.error_text(), "expected a path ending in .png, .hdr or .pfm"));
  check_clean(r);
}

TEST_CASE("api: progress is reported per pass and cancellation stops early without an error") {
  Renderer r = make_renderer(small_scene());
  std::vector<std::uint32_t> reports;
  RenderCallbacks callbacks;
  callbacks.samples_per_pass = 1;
  callbacks.progress = [&](std::uint32_t done, std::uint32_t total) {
    reports.push_back(done);
    CHECK(total == 8);
  };
  callbacks.cancelled = [&] { return reports.size() == 3; };
  Status s = r.render(8, callbacks);
  CHECK(s.ok());
  CHECK(reports == std::vector<std::uint32_t>{1, 2, 3});
  CHECK(r.samples_done() == 3);
  check_clean(r);
}

TEST_CASE("api: a parameter edit is a buffer write and an unknown parameter is an error that "
          "leaves the renderer as it was") {
  const Scene scene = small_scene();
  Renderer r = make_renderer(scene);
  const ImageRGBA32F before = render_linear(r, 2);
  const std::size_t pipelines = r.backend().pipelines_created();

  Status unknown = r.set_parameter("ball", "radiuss", 0.3);
  REQUIRE_FALSE(unknown.ok());
  CHECK(contains(unknown.error_text(), "node 'ball': no parameter 'radiuss' for a sphere node; its parameters are: radius"));
  Status no_node = r.set_parameter("bal", "radius", 0.3);
  REQUIRE_FALSE(no_node.ok());
  CHECK(contains(no_node.error_text(), "no node or material named 'bal'"));
  Status range = r.set_parameter("ball", "radius", -2.0);
  REQUIRE_FALSE(range.ok());
  CHECK(contains(range.error_text(), "parameter 'radius' is -2; expected a value in"));
  // Still usable, and still the old scene: the same samples give the same bits.
  CHECK(r.scene().find_node("ball")->params[0].v.x == 0.6);
  r.backend().reset_accumulation();
  const ImageRGBA32F same = render_linear(r, 2);
  CHECK(same.pixels == before.pixels);

  REQUIRE(r.set_parameter("ball", "radius", 0.3).ok());
  REQUIRE(r.set_parameter("clay", "color", glm::dvec3(0.1, 0.8, 0.1)).ok());
  CHECK(r.samples_done() == 0);  // the edit restarted accumulation
  const ImageRGBA32F edited = render_linear(r, 2);
  CHECK(edited.pixels != before.pixels);
  CHECK(r.backend().pipelines_created() == pipelines);  // no recompile
  check_clean(r);
}

TEST_CASE("api: a bad scene is an error with its location and the renderer keeps the old scene") {
  Result<Scene> bad = load_scene_from_string(R"({"procsdf": 1, "nodes": {"ring": {"type": "tours"}},
    "objects": []})", "bad.json");
  REQUIRE_FALSE(bad.ok());
  CHECK(contains(bad.error_text(), "bad.json:1: node 'ring': unknown node type 'tours'"));

  Renderer r = make_renderer(small_scene());
  const ImageRGBA32F before = render_linear(r, 2);
  Scene broken = small_scene();
  broken.nodes[0].inputs.push_back("nowhere");  // a sphere takes no inputs
  Status replaced = r.set_scene(broken);
  REQUIRE_FALSE(replaced.ok());
  CHECK(contains(replaced.error_text(), "node 'ball': a sphere node takes no inputs, got 1"));
  Result<Renderer> not_created = Renderer::create(broken, test_options());
  REQUIRE_FALSE(not_created.ok());
  CHECK(contains(not_created.error_text(), "input 'nowhere' names no node of this scene"));

  r.backend().reset_accumulation();
  CHECK(render_linear(r, 2).pixels == before.pixels);
  // A structural change through set_scene compiles the new program.
  Scene bigger = small_scene();
  bigger.nodes.push_back(bigger.nodes[0]);
  bigger.nodes.back().name = "ball2";
  REQUIRE(r.set_scene(bigger).ok());
  CHECK(r.scene().find_node("ball2") != nullptr);
  CHECK(render_linear(r, 1).width == before.width);
  check_clean(r);
}

TEST_CASE("api: no device of that name is an error listing the devices and the next create works") {
  RendererOptions options = test_options();
  options.device = "no-such-device-procsdf";
  Result<Renderer> none = Renderer::create(small_scene(), options);
  REQUIRE_FALSE(none.ok());
  INFO(none.error_text());
  CHECK(contains(none.error_text(), "no-such-device-procsdf"));
  Renderer r = make_renderer(small_scene());
  CHECK_FALSE(r.device_name().empty());
  CHECK(render_linear(r, 1).width == 48);
  check_clean(r);
}

// Run by ctest with VK_ICD_FILENAMES pointing nowhere (tests/CMakeLists.txt); skipped otherwise.
TEST_CASE("api: without a Vulkan driver create fails with a clear diagnostic" * doctest::skip()) {
  Result<Renderer> none = Renderer::create(small_scene(), test_options());
  REQUIRE_FALSE(none.ok());
  INFO(none.error_text());
  CHECK(contains(none.error_text(), "no Vulkan driver found"));
  // The device-free half of the library still works: scenes build, load and compile.
  CHECK(small_scene().objects.size() == 2);
  CHECK(load_scene_file(test::source_path("samples/scenes/default.json")).ok());
}

TEST_CASE("api: tiles and crops rendered apart equal the full render bit for bit") {
  const Scene scene = small_scene(50, 37, 6);  // sizes that tile unevenly
  // The full render with automatic pass sizes (timed, so unpredictable)...
  Renderer full_renderer = make_renderer(scene);
  const ImageRGBA32F full = render_linear(full_renderer, 6);
  check_clean(full_renderer);

  // ...and each part with other pass sizes and dispatch tiles: the pixels must not depend on them.
  const fs::path dir = temp_dir("tiles");
  std::vector<std::string> parts;
  for (int i = 0; i < 4; ++i) {
    Result<PixelRect> rect = tile_rect(i, 4, scene.render.width, scene.render.height);
    REQUIRE(rect.ok());
    RendererOptions options = test_options();
    options.crop = *rect;
    options.tile_size = 8 + 8 * i;
    Renderer r = make_renderer(scene, options);
    RenderCallbacks callbacks;
    callbacks.samples_per_pass = std::uint32_t(i + 1);
    const ImageRGBA32F part = render_linear(r, 6, callbacks);
    CHECK(same_pixels(full, *rect, part));
    const std::string path = (dir / ("part" + std::to_string(i) + ".png")).string();
    REQUIRE(r.save(path).ok());
    PartPlacement placement;
    placement.image_width = scene.render.width;
    placement.image_height = scene.render.height;
    placement.rect = *rect;
    placement.scene_hash = scene_hash(r.scene());
    placement.samples = placement.samples_done = 6;
    placement.device = r.device_name();
    REQUIRE(write_part_sidecar(path, placement).ok());
    parts.push_back(path);
    check_clean(r);
  }
  // An arbitrary crop too.
  RendererOptions options = test_options();
  options.crop = PixelRect{7, 5, 31, 29};
  Renderer cropped = make_renderer(scene, options);
  CHECK(same_pixels(full, options.crop, render_linear(cropped, 6)));

  Status merged = merge_parts(parts, (dir / "merged.png").string());
  INFO(merged.error_text());
  REQUIRE(merged.ok());
  REQUIRE(full_renderer.save((dir / "full.png").string()).ok());
  CHECK(file_bytes(dir / "merged.png") == file_bytes(dir / "full.png"));

  // Merge errors: a missing part, and a part given twice.
  Status missing = merge_parts({parts[0], parts[1], parts[3]}, (dir / "m.png").string());
  REQUIRE_FALSE(missing.ok());
  CHECK(contains(missing.error_text(), "pixels are in no part"));
  Status twice = merge_parts({parts[0], parts[1], parts[1], parts[2], parts[3]}, (dir / "m.png").string());
  REQUIRE_FALSE(twice.ok());
  CHECK(contains(twice.error_text(), "also in an earlier part"));
}

TEST_CASE("api: a crop outside the image is refused with the image size") {
  RendererOptions options = test_options();
  options.crop = PixelRect{10, 10, 60, 20};
  Result<Renderer> r = Renderer::create(small_scene(), options);
  REQUIRE_FALSE(r.ok());
  CHECK(contains(r.error_text(), "crop 10,10,60,20 is not inside the 48x36 image"));
}

TEST_CASE("api: tile rectangles cover the image once and crops and tracks and frame paths parse") {
  for (int n : {1, 2, 3, 4, 7}) {
    int next_row = 0;
    for (int i = 0; i < n; ++i) {
      Result<PixelRect> r = tile_rect(i, n, 10, 37);
      REQUIRE(r.ok());
      CHECK(r->y0 == next_row);
      CHECK(r->x0 == 0);
      CHECK(r->x1 == 10);
      next_row = r->y1;
    }
    CHECK(next_row == 37);
  }
  CHECK(contains(tile_rect(4, 4, 10, 10).error_text(), "0 <= I < N"));
  CHECK(contains(tile_rect(0, 11, 10, 10).error_text(), "cannot split 10 rows into 11 tiles"));

  CHECK(*parse_crop("1,2,30,40") == PixelRect{1, 2, 30, 40});
  CHECK_FALSE(parse_crop("1,2,30").ok());
  CHECK_FALSE(parse_crop("1,2,30,40,5").ok());

  Result<ParameterTrack> t = parse_parameter_track("lifted.offset=0,0,0:0,1.5,0");
  REQUIRE(t.ok());
  CHECK(t->node == "lifted");
  CHECK(t->param == "offset");
  CHECK(t->to == glm::dvec3(0, 1.5, 0));
  CHECK(parse_parameter_track("ball.radius=0.5:1")->from.x == 0.5);
  CHECK_FALSE(parse_parameter_track("ball.radius=0.5").ok());
  CHECK_FALSE(parse_parameter_track("ball.radius=1,2,3:4").ok());
  CHECK_FALSE(parse_parameter_track("radius=1:2").ok());

  CHECK(frame_path("out/f-####.png", 7) == "out/f-0007.png");
  CHECK(frame_path("f#.png", 12) == "f12.png");
  CHECK(frame_path("out.d/frame.png", 3) == "out.d/frame-0003.png");
  CHECK(frame_path("out.d/frame", 3) == "out.d/frame-0003");
}

TEST_CASE("api: tracks set parameters per frame from the first value to the last") {
  Renderer r = make_renderer(small_scene());
  const std::vector<ParameterTrack> tracks = {{"ball", "radius", glm::dvec3(0.2), glm::dvec3(0.6)}};
  REQUIRE(apply_tracks(r, tracks, 10, 10, 14).ok());
  CHECK(r.scene().find_node("ball")->params[0].v.x == doctest::Approx(0.2));
  REQUIRE(apply_tracks(r, tracks, 12, 10, 14).ok());
  CHECK(r.scene().find_node("ball")->params[0].v.x == doctest::Approx(0.4));
  REQUIRE(apply_tracks(r, tracks, 14, 10, 14).ok());
  CHECK(r.scene().find_node("ball")->params[0].v.x == doctest::Approx(0.6));
  Status bad = apply_tracks(r, {{"ball", "size", glm::dvec3(1), glm::dvec3(2)}}, 10, 10, 14);
  CHECK(contains(bad.error_text(), "no parameter 'size' for a sphere node"));
  CHECK(render_linear(r, 1).width == 48);
  check_clean(r);
}

}  // namespace
}  // namespace procsdf
