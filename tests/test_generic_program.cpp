// The generic program (GeneratorOptions::generic, generator.h): one kernel text for every scene of
// built-in types, which interprets the graph from the parameter block. Its images must be the
// scene's own kernel's within noise; a change of structure must reach a renderer as a new
// parameter block with nothing compiled; and a scene it cannot take must be refused with the
// node and the reason. (Its distances are held to the CPU evaluator in test_every_node.cpp.)
#include <doctest/doctest.h>

#include <filesystem>
#include <set>

#include "procsdf/generator.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/renderer.h"
#include "test_support.h"

using namespace procsdf;

namespace {

constexpr std::uint32_t kAlbedoView = 4;

CompiledScene program_of(const Scene& scene, bool generic) {
  GeneratorOptions options;
  options.generic = generic;
  auto compiled = compile_scene(scene, options);
  INFO(compiled.error_text());
  REQUIRE(compiled.ok());
  return std::move(compiled).value();
}

Scene load_file(const std::string& relative) {
  LoadOptions options;
  options.allow_custom_outside = true;
  auto s = load_scene_file(test::source_path(relative), options);
  INFO(s.error_text());
  REQUIRE(s.ok());
  return std::move(s).value();
}

// The bench scenes of built-in types, the 20-node graph and the every-node sample: every node type,
// every material, sphere lights, transform chains at the top of the graph and below, planes.
std::vector<Scene> builtin_scenes() {
  std::vector<Scene> out;
  for (const char* name : {"primitives", "taj17", "glass_metal", "lights"})
    out.push_back(load_file(std::string("samples/bench/") + name + ".json"));
  out.push_back(load_file("samples/bench/edit/twenty_nodes.json"));
  out.push_back(load_file("samples/scenes/every_node.json"));
  return out;
}

// Renders `program` from scratch on `renderer`, checking no sample was NaN or cut short.
ImageRGBA32F render_program(vk::Renderer& renderer, const CompiledScene& program, std::uint32_t samples,
                            std::uint32_t view = 0) {
  INFO(program.source_name);
  Status set = renderer.set_program(program);
  INFO(set.error_text());
  REQUIRE(set.ok());
  renderer.set_view(view);
  renderer.reset_accumulation();
  REQUIRE(renderer.render(samples).ok());
  CHECK(renderer.stats().counters[shader_interface::kCounterNanDropped] == 0);
  CHECK(renderer.stats().counters[shader_interface::kCounterLoopLimited] == 0);
  auto image = renderer.read_image();
  REQUIRE(image.ok());
  return std::move(image).value();
}

std::unique_ptr<vk::Renderer> renderer_for(vk::VulkanContext& context, const CompiledScene& program, int width,
                                           int height) {
  auto created = vk::Renderer::create(context, program, width, height);
  INFO(created.error_text());
  REQUIRE(created.ok());
  return std::move(created).value();
}

}  // namespace

TEST_CASE("generic program: scenes of different structure share one kernel text") {
  const std::vector<Scene> scenes = builtin_scenes();
  const CompiledScene first = program_of(scenes[0], true);
  std::set<std::string> own_sources;
  std::set<std::uint32_t> sizes;
  for (const Scene& scene : scenes) {
    CAPTURE(scene.source_file);
    const CompiledScene generic = program_of(scene, true);
    CHECK(generic.generic);
    CHECK(generic.source == first.source);
    CHECK(generic.source_hash == first.source_hash);
    sizes.insert(generic.layout.size_bytes());
    own_sources.insert(program_of(scene, false).source);
    // Values pack by the generic program's layout as by any other.
    auto packed = pack_parameters(scene, generic);
    REQUIRE(packed.ok());
    CHECK(*packed == generic.params);
  }
  CHECK(own_sources.size() == scenes.size());  // each scene's own kernel is its own text
  CHECK(sizes.size() > 1);                     // the structure is in the block
  // The probe kernel is another text, shared the same way.
  GeneratorOptions probe;
  probe.kind = KernelKind::Probe;
  probe.generic = true;
  const auto probe_a = compile_scene(scenes[0], probe), probe_b = compile_scene(scenes[1], probe);
  REQUIRE(probe_a.ok());
  REQUIRE(probe_b.ok());
  CHECK(probe_a->source == probe_b->source);
  CHECK(probe_a->source != first.source);
}

TEST_CASE("generic program: a scene it cannot take is refused with the node and the reason") {
  GeneratorOptions generic;
  generic.generic = true;
  SUBCASE("a custom node type") {
    const Scene scene = load_file("samples/bench/grid_ten.json");
    const auto refused = compile_scene(scene, generic);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error_text().find("node type 'SphereGrid' is custom GLSL") != std::string::npos);
    CHECK(refused.error_text().find("layer") != std::string::npos);
    CHECK(compile_scene(scene).ok());
  }
  SUBCASE("a custom material") {
    Scene scene = load_file("samples/custom/custom_showcase.json");
    Node ball;
    ball.name = "o_ball";
    ball.type = "object";
    ball.inputs = {"ball_up"};
    ball.params = {ParamValue{glm::dvec3(0), "stripes"}};
    scene.nodes.push_back(ball);
    scene.objects = {"o_ground", "o_ball"};
    REQUIRE(validate_scene(scene).empty());
    const auto refused = compile_scene(scene, generic);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error_text().find("material 'stripes' is of the custom type 'Stripes'") != std::string::npos);
    CHECK(compile_scene(scene).ok());
  }
  SUBCASE("more distances at once than its stack holds") {
    // Unions nested to the right: each level keeps one more distance waiting.
    std::string nodes = R"("ball": {"type": "sphere", "radius": 0.3}, "u0": {"type": "union", "inputs": ["ball", "ball"]})";
    for (int i = 1; i < 10; ++i)
      nodes += ",\"u" + std::to_string(i) + "\": {\"type\": \"union\", \"inputs\": [\"ball\", \"u" + std::to_string(i - 1) + "\"]}";
    const Scene scene = test::load_text(R"({"procsdf": 1, "materials": {"m": {"type": "diffuse"}}, "nodes": {)" + nodes +
                                        R"(, "o": {"type": "object", "input": "u9", "material": "m"}}, "objects": ["o"]})");
    const auto refused = compile_scene(scene, generic);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error_text().find("distances at once") != std::string::npos);
    CHECK(refused.error_text().find("'ball'") != std::string::npos);
    CHECK(compile_scene(scene).ok());
  }
  SUBCASE("transform chains nested deeper than its point stack") {
    // Each round breaks the chain of translations, so each translate is a chain of its own.
    std::string nodes = R"("ball": {"type": "sphere", "radius": 0.3})";
    std::string below = "ball";
    for (int i = 0; i < 7; ++i) {
      const std::string t = "t" + std::to_string(i), r = "r" + std::to_string(i);
      nodes += ",\"" + t + "\": {\"type\": \"translate\", \"input\": \"" + below + "\", \"offset\": [0.1, 0, 0]}";
      nodes += ",\"" + r + "\": {\"type\": \"round\", \"input\": \"" + t + "\", \"radius\": 0.01}";
      below = r;
    }
    const Scene scene = test::load_text(R"({"procsdf": 1, "materials": {"m": {"type": "diffuse"}}, "nodes": {)" + nodes +
                                        R"(, "o": {"type": "object", "input": ")" + below +
                                        R"(", "material": "m"}}, "objects": ["o"]})");
    const auto refused = compile_scene(scene, generic);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error_text().find("transform chains nest more than 5 deep") != std::string::npos);
    CHECK(compile_scene(scene).ok());
  }
  SUBCASE("more instructions than lavapipe's loop limit leaves room for") {
    const Scene scene = load_file("samples/bench/grid_thousand.json");
    const auto refused = compile_scene(scene, generic);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error_text().find("instructions of the generic program; it takes at most 256") != std::string::npos);
  }
  SUBCASE("a material-test kernel") {
    generic.kind = KernelKind::MaterialTest;
    const auto refused = compile_scene(builtin_scenes()[0], generic);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error_text().find("render and probe kernels only") != std::string::npos);
  }
}

// The reference is the scene's own kernel; the noise is that kernel against itself at another
// seed. With the same seed the generic program takes the same samples, and it evaluates the same
// field in the same order, culls the same objects and meets the same planes by intersection: the
// same image but for float contraction (on lavapipe, the same bits). Scenes of the hierarchy's
// size are not the generic program's (refused, above).
TEST_CASE("generic program: renders equal the scene's own kernel within noise") {
  auto context = test::make_context();
  const std::vector<Scene> scenes = builtin_scenes();
  // One renderer for every scene's generic program: each scene is a structural edit of the last.
  std::unique_ptr<vk::Renderer> generic_renderer = renderer_for(*context, program_of(scenes[0], true), 48, 32);
  std::size_t pipelines = 0;  // after the first scene: the kernel and its debug views' kernel
  for (Scene scene : scenes) {
    CAPTURE(scene.source_file);
    scene.render.width = 48;
    scene.render.height = 32;
    const std::uint32_t samples = 16;
    const CompiledScene own = program_of(scene, false);
    std::unique_ptr<vk::Renderer> own_renderer = renderer_for(*context, own, 48, 32);
    const ImageRGBA32F reference = render_program(*own_renderer, own, samples);
    const ImageRGBA32F own_albedo = render_program(*own_renderer, own, samples, kAlbedoView);
    Scene other_seed = scene;
    other_seed.render.seed += 1;
    const double noise = test::rmse(reference, render_program(*own_renderer, program_of(other_seed, false), samples));
    REQUIRE(noise > 0);
    const CompiledScene generic = program_of(scene, true);
    const double difference = test::rmse(reference, render_program(*generic_renderer, generic, samples));
    const double albedo_difference =
        test::rmse(own_albedo, render_program(*generic_renderer, generic, samples, kAlbedoView));
    CAPTURE(noise);
    CAPTURE(difference);
    CAPTURE(albedo_difference);
    CHECK(difference <= 0.01 * noise);
    CHECK(albedo_difference <= 0.001);
    // Without culling as well.
    Scene plain = scene;
    plain.render.culling = false;
    const CompiledScene own_plain = program_of(plain, false);
    std::unique_ptr<vk::Renderer> plain_renderer = renderer_for(*context, own_plain, 48, 32);
    const ImageRGBA32F plain_reference = render_program(*plain_renderer, own_plain, samples);
    const double plain_difference =
        test::rmse(plain_reference, render_program(*generic_renderer, program_of(plain, true), samples));
    CAPTURE(plain_difference);
    CHECK(plain_difference <= 0.01 * noise);
    if (pipelines == 0) pipelines = generic_renderer->pipelines_created();
    CHECK(generic_renderer->pipelines_created() == pipelines);
  }
  test::check_validation_clean(*context);
}

TEST_CASE("generic program: a structural edit compiles nothing and renders what a fresh renderer does") {
  auto context = test::make_context();
  const Scene a = load_file("samples/bench/edit/twenty_nodes.json");
  const Scene b = load_file("samples/scenes/every_node.json");
  const CompiledScene generic_a = program_of(a, true), generic_b = program_of(b, true);
  REQUIRE(generic_a.layout.size_bytes() != generic_b.layout.size_bytes());
  std::unique_ptr<vk::Renderer> edited = renderer_for(*context, generic_a, 40, 30);
  const std::size_t pipelines = edited->pipelines_created();
  const vk::SpirvCacheStats cache = edited->stats().spirv_cache;
  CHECK(edited->is_warm(generic_b));
  CHECK_FALSE(edited->is_warm(program_of(b, false)));

  const ImageRGBA32F b_edited = render_program(*edited, generic_b, 4);
  const ImageRGBA32F a_again = render_program(*edited, generic_a, 4);
  CHECK(edited->pipelines_created() == pipelines);
  CHECK(edited->stats().spirv_cache.compiled == cache.compiled);
  CHECK(edited->stats().spirv_cache.from_memory == cache.from_memory);
  CHECK(edited->stats().spirv_cache.from_disk == cache.from_disk);

  std::unique_ptr<vk::Renderer> fresh_b = renderer_for(*context, generic_b, 40, 30);
  std::unique_ptr<vk::Renderer> fresh_a = renderer_for(*context, generic_a, 40, 30);
  CHECK(test::rmse(b_edited, render_program(*fresh_b, generic_b, 4)) == 0);
  CHECK(test::rmse(a_again, render_program(*fresh_a, generic_a, 4)) == 0);

  // A program kept warm is taken again, not built, when it becomes current.
  const CompiledScene own_b = program_of(b, false);
  auto prepared = edited->prepare_program(own_b);
  REQUIRE(prepared.ok());
  edited->keep_warm(std::move(prepared).value());
  CHECK(edited->is_warm(own_b));
  const std::size_t built = edited->pipelines_created();
  const std::uint32_t reused = edited->stats().spirv_cache.pipelines_reused;
  render_program(*edited, own_b, 1);
  CHECK(edited->pipelines_created() == built);
  CHECK(edited->stats().spirv_cache.pipelines_reused == reused + 1);
  CHECK(edited->is_warm(generic_a));  // the generic program, replaced, is still warm
  test::check_validation_clean(*context);
}
