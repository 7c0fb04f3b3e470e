// The viewer's parts that need no window: the display conversion (what the window shows) against
// the PNG encoding, the program switch split into prepare (any thread) and swap, the camera moves,
// and the camera block the viewer prints. The window itself is tested under Xvfb by
// tests/viewer_xvfb_test.sh.
#include <doctest/doctest.h>

#include <cmath>
#include <thread>

#include "orbit_camera.h"
#include "procsdf/generator.h"
#include "procsdf/image.h"
#include "procsdf/vk/presenter.h"
#include "procsdf/vk/renderer.h"
#include "test_support.h"

namespace procsdf {
namespace {

std::unique_ptr<vk::Renderer> make_renderer(vk::VulkanContext& context, const Scene& scene, int w,
                                            int h) {
  Result<CompiledScene> compiled = compile_scene(scene);
  INFO(compiled.error_text());
  REQUIRE(compiled.ok());
  auto renderer = vk::Renderer::create(context, *compiled, w, h);
  INFO(renderer.error_text());
  REQUIRE(renderer.ok());
  return std::move(renderer).value();
}

}  // namespace

// The window must show what `procsdf render` writes. Both encode the same float image; the GPU's
// pow() and division may differ from the CPU's in the last bits, which can move a value across a
// rounding boundary by one level, never more. Exposure, the filmic curve and sRGB all take part.
TEST_CASE("viewer: the display kernel encodes as encode_srgb8 - within one level") {
  auto context = test::make_context();
  Scene scene = test::load_sample("default.json");
  auto renderer = make_renderer(*context, scene, 48, 32);
  REQUIRE(renderer->render(4).ok());
  Result<ImageRGBA32F> image = renderer->read_image();
  REQUIRE(image.ok());
  for (const OutputSettings& settings :
       {OutputSettings{0, ToneMap::Clamp}, OutputSettings{1.5, ToneMap::Filmic},
        OutputSettings{-2, ToneMap::Clamp}}) {
    Result<std::vector<std::uint8_t>> shown = vk::read_display_pixels(*renderer, settings);
    INFO(shown.error_text());
    REQUIRE(shown.ok());
    REQUIRE(shown->size() == image->pixels.size());
    int worst = 0, off = 0;
    for (std::size_t i = 0; i < image->pixels.size(); ++i) {
      if (i % 4 == 3) {
        CHECK((*shown)[i] == 255);
        continue;
      }
      const int diff = std::abs(int((*shown)[i]) - int(encode_srgb8(image->pixels[i], settings)));
      worst = std::max(worst, diff);
      off += diff != 0;
    }
    INFO("exposure " << settings.exposure << ": " << off << " channels differ");
    CHECK(worst <= 1);
    CHECK(off <= int(image->pixels.size() / 100));
  }
  test::check_validation_clean(*context);
}

TEST_CASE("viewer: a reset with no pass since displays black") {
  auto context = test::make_context();
  auto renderer = make_renderer(*context, test::load_sample("default.json"), 16, 8);
  REQUIRE(renderer->render(2).ok());
  renderer->reset_accumulation();
  Result<std::vector<std::uint8_t>> shown = vk::read_display_pixels(*renderer, {});
  REQUIRE(shown.ok());
  for (std::size_t i = 0; i < shown->size(); ++i) CHECK((*shown)[i] == (i % 4 == 3 ? 255 : 0));
  test::check_validation_clean(*context);
}

// The viewer prepares a new structure on a worker thread while the render thread keeps using the
// renderer, then swaps it in; the result must be the program a plain set_program gives.
TEST_CASE("viewer: prepare_program on another thread - then the swap - matches set_program") {
  auto context = test::make_context();
  Scene scene = test::load_sample("default.json");
  auto renderer = make_renderer(*context, scene, 32, 24);
  const std::size_t pipelines = renderer->pipelines_created();

  Scene other = scene;
  other.nodes.push_back(Node{"ball2", "sphere", {}, {}, 0});
  other.nodes.back().params = scene.find_node("ball")->params;
  other.nodes.push_back(Node{"ball2_obj", "object", {"ball2"}, {}, 0});
  other.nodes.back().params = scene.find_node("sphere_obj")->params;
  other.objects.push_back("ball2_obj");
  REQUIRE(validate_scene(other).empty());
  Result<CompiledScene> compiled = compile_scene(other);
  REQUIRE(compiled.ok());
  REQUIRE(compiled->source_hash != compile_scene(scene)->source_hash);

  std::optional<Result<vk::PreparedProgram>> prepared;
  std::thread worker([&] { prepared.emplace(renderer->prepare_program(*compiled)); });
  REQUIRE(renderer->render(2).ok());  // the render thread keeps going meanwhile
  worker.join();
  INFO(prepared->error_text());
  REQUIRE(prepared->ok());
  CHECK(prepared->value().source_hash() == compiled->source_hash);
  CHECK(renderer->pipelines_created() == pipelines + 1);
  REQUIRE(renderer->set_program(std::move(prepared->value())).ok());
  CHECK(renderer->samples_done() == 0);
  REQUIRE(renderer->render(4).ok());
  Result<ImageRGBA32F> swapped = renderer->read_image();
  REQUIRE(swapped.ok());

  auto direct = make_renderer(*context, other, 32, 24);
  REQUIRE(direct->render(4).ok());
  Result<ImageRGBA32F> reference = direct->read_image();
  REQUIRE(reference.ok());
  CHECK(swapped->pixels == reference->pixels);  // same program, same samples: same bits
  test::check_validation_clean(*context);
}

TEST_CASE("viewer: orbit keeps the distance and stops short of the poles - pan and zoom move as dragged") {
  Camera c;
  c.position = {0, 1, 5};
  c.target = {0, 0.5, 0};
  const double distance = glm::length(c.position - c.target);
  cli::orbit_camera(c, 0.7, 0.3);
  CHECK(glm::length(c.position - c.target) == doctest::Approx(distance));
  cli::orbit_camera(c, 0, 10);  // far past the top
  const glm::dvec3 dir = glm::normalize(c.position - c.target);
  CHECK(glm::dot(dir, c.up) < 1.0);
  CHECK(glm::dot(dir, c.up) > 0.99);
  CHECK(glm::length(c.position - c.target) == doctest::Approx(distance));

  Camera p;
  const glm::dvec3 offset = p.position - p.target;
  cli::pan_camera(p, 0.25, 0);
  CHECK(glm::length((p.position - p.target) - offset) == doctest::Approx(0).epsilon(1e-12));
  CHECK(p.target.x < 0);  // dragging right moves the camera left

  Camera z;
  const double before = glm::length(z.position - z.target);
  cli::zoom_camera(z, 1);
  CHECK(glm::length(z.position - z.target) == doctest::Approx(before * 0.9));
}

TEST_CASE("viewer: the printed camera block pastes back into a scene") {
  Camera c;
  c.position = {1.25, 2, -3.5};
  c.target = {0, 0.5, 0};
  c.fov_y = 35;
  cli::orbit_camera(c, 0.3, 0.1);
  const std::string text = "{ \"procsdf\": 1, " + camera_to_json(c) +
                           ", \"materials\": {\"m\": {\"type\": \"diffuse\"}},"
                           " \"nodes\": {\"s\": {\"type\": \"sphere\"}, \"o\": {\"type\": \"object\","
                           " \"input\": \"s\", \"material\": \"m\"}}, \"objects\": [\"o\"] }";
  Result<Scene> scene = load_scene_from_string(text, "pasted.json");
  INFO(text);
  INFO(scene.error_text());
  REQUIRE(scene.ok());
  CHECK(scene->camera == c);
}

}  // namespace procsdf
