// Tests of vk_backend on whatever Vulkan device there is (lavapipe on the build machines), with
// small hand-written kernels instead of generated ones, so a failure here is the backend's and not
// the generator's. Every kernel is interface.glsl + a SceneParams block from a ParamLayout + main.
// Expected values are exact (constant colours, integer counts) or a float tolerance of 1e-5 for the
// probe's length(), so no tolerance here depends on sampling noise.
#include <doctest/doctest.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "procsdf/compiled_scene.h"
#include "procsdf/generator.h"
#include "procsdf/scene_io.h"
#include "procsdf/glsl_templates.h"
#include "procsdf/shader_interface.h"
#include "procsdf/vk/context.h"
#include "procsdf/vk/probe.h"
#include "procsdf/vk/renderer.h"
#include "procsdf/vk/shader_compiler.h"

namespace {

using namespace procsdf;
using namespace procsdf::vk;
namespace si = procsdf::shader_interface;

// Source assembled line by line, each line with the origin a generator would record for it.
struct KernelSource {
  std::vector<std::pair<std::string, LineOrigin>> lines;

  void add(const std::string& text, LineOrigin origin = {}) {
    std::size_t start = 0;
    while (start <= text.size()) {
      const std::size_t end = text.find('\n', start);
      const std::string line = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
      if (end == std::string::npos && line.empty()) break;
      lines.push_back({line, origin});
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
};

// A complete kernel: header, interface.glsl, the params block of `layout` (declared from
// `shader_layout` when given, to build a shader that disagrees with its layout), then `body`.
CompiledScene make_kernel(KernelKind kind, const ParamLayout& layout, const KernelSource& body,
                          const ParamLayout* shader_layout = nullptr) {
  KernelSource src;
  src.add("#version 460");
  src.add("#extension GL_GOOGLE_cpp_style_line_directive : require");
  src.add("#extension GL_KHR_shader_subgroup_arithmetic : require");  // interface.glsl's lists
  const char* interface = find_glsl_template("interface.glsl");
  REQUIRE(interface != nullptr);
  src.add(interface);
  src.add("layout(std430, set = 0, binding = 1) readonly buffer SceneParams {");
  src.add((shader_layout ? *shader_layout : layout).glsl_members());
  src.add("} P;");
  src.lines.insert(src.lines.end(), body.lines.begin(), body.lines.end());

  CompiledScene scene;
  scene.kind = kind;
  for (std::size_t i = 0; i < src.lines.size(); ++i) {
    scene.source += src.lines[i].first + "\n";
    LineOrigin origin = src.lines[i].second;
    // Lines without an origin of their own are generated lines, numbered as in the source.
    if (origin.file.empty()) origin = {scene.source_name, static_cast<int>(i + 1), ""};
    scene.line_origins.push_back(origin);
  }
  scene.layout = layout;
  scene.params = ParamBlock(layout);
  scene.source_hash = fnv1a_64(scene.source);
  return scene;
}

ParamLayout colour_layout() {
  ParamLayout layout;
  layout.add("gain", FieldType::Float);
  layout.add("colour", FieldType::Vec3);
  return layout;
}

// Adds P.colour * P.gain per sample; counts one RAYS per pixel per dispatch (so the counter tells
// how often each pixel was covered) and sample_count STEPS.
KernelSource constant_colour_main(const std::string& extra = "") {
  KernelSource body;
  body.add(R"(void main() {
    ivec2 local = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(local, push.tile_size))) return;
    ivec2 pixel = push.tile_origin + local;
    vec4 acc = imageLoad(accumulation, pixel);
    acc.rgb += P.colour * P.gain * float(push.sample_count))" + extra + R"(;
    acc.a += float(push.sample_count);
    imageStore(accumulation, pixel, acc);
    atomicAdd(stats.counters[COUNTER_RAYS], 1u);
    atomicAdd(stats.counters[COUNTER_STEPS], push.sample_count);
})");
  return body;
}

CompiledScene constant_colour_kernel(float r, float g, float b, const std::string& extra = "") {
  const ParamLayout layout = colour_layout();
  CompiledScene scene = make_kernel(KernelKind::Render, layout, constant_colour_main(extra));
  scene.params.set_float(layout.find("gain")->offset, 1.0f);
  scene.params.set_vec3(layout.find("colour")->offset, r, g, b);
  return scene;
}

// Writes each pixel's own coordinates, so a misplaced tile shows up as a wrong value.
CompiledScene pixel_coordinate_kernel() {
  KernelSource body;
  body.add(R"(void main() {
    ivec2 local = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(local, push.tile_size))) return;
    ivec2 pixel = push.tile_origin + local;
    vec4 acc = imageLoad(accumulation, pixel);
    acc.rgb += vec3(pixel, P.gain) * float(push.sample_count);
    acc.a += float(push.sample_count);
    imageStore(accumulation, pixel, acc);
    atomicAdd(stats.counters[COUNTER_RAYS], 1u);
})");
  ParamLayout layout;
  layout.add("gain", FieldType::Float);
  CompiledScene scene = make_kernel(KernelKind::Render, layout, body);
  scene.params.set_float(0, 1.0f);
  return scene;
}

CompiledScene sphere_probe_kernel(float radius) {
  KernelSource body;
  body.add(R"(void main() {
    uint i = gl_WorkGroupID.x * 64u + gl_LocalInvocationIndex;
    if (i >= push.probe_count) return;
    vec3 p = probe_points[i].xyz;
    probe_points[i].w = length(p - P.centre) - P.radius;
})");
  ParamLayout layout;
  layout.add("radius", FieldType::Float);
  layout.add("centre", FieldType::Vec3);
  CompiledScene scene = make_kernel(KernelKind::Probe, layout, body);
  scene.params.set_float(layout.find("radius")->offset, radius);
  scene.params.set_vec3(layout.find("centre")->offset, 0.5f, 0.0f, 0.0f);
  return scene;
}

// A context for one test case. With validation on (asked for, or PROCSDF_TEST_VALIDATION set in
// the environment, as ctest does), the test fails if the layer reported any error by its end.
class TestContext {
 public:
  explicit TestContext(bool validation) {
    Result<std::unique_ptr<VulkanContext>> made =
        VulkanContext::create({"", validation || std::getenv("PROCSDF_TEST_VALIDATION") != nullptr});
    REQUIRE_MESSAGE(made.ok(), made.error_text());
    context_ = std::move(made.value());
  }
  ~TestContext() {
    std::string errors;
    for (const std::string& e : context_->validation_errors()) errors += e + "\n";
    CHECK_MESSAGE(context_->validation_error_count() == 0, errors);
  }
  VulkanContext& operator*() { return *context_; }
  VulkanContext* operator->() { return context_.get(); }

 private:
  std::unique_ptr<VulkanContext> context_;
};

TestContext make_context(bool validation = false) { return TestContext(validation); }

// For tests that count glslang compiles: the SPIR-V disk cache (which an earlier run of the suite
// has filled) would make them hits.
RendererOptions memory_cache_only() {
  RendererOptions options;
  options.disk_cache = false;
  return options;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("vk: devices are listed and a CPU device (lavapipe) is among them") {
  Result<std::vector<DeviceInfo>> devices = list_vulkan_devices();
  REQUIRE_MESSAGE(devices.ok(), devices.error_text());
  REQUIRE(!devices->empty());
  bool cpu_found = false;
  for (const DeviceInfo& d : *devices) {
    CHECK(!d.name.empty());
    CHECK(!d.driver.empty());
    if (d.is_cpu) {
      cpu_found = true;
      CHECK(d.type == "cpu");
    }
  }
  CHECK(cpu_found);
}

TEST_CASE("vk: device choice by index - by name - and a clear error for no match") {
  Result<std::vector<DeviceInfo>> devices = list_vulkan_devices();
  REQUIRE(devices.ok());
  const DeviceInfo& first = devices->front();

  Result<std::unique_ptr<VulkanContext>> by_index = VulkanContext::create({"0", false});
  REQUIRE_MESSAGE(by_index.ok(), by_index.error_text());
  CHECK((*by_index)->device().name == first.name);

  // A case-insensitive substring of the name.
  std::string part = first.name.substr(0, 4);
  for (char& c : part) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  Result<std::unique_ptr<VulkanContext>> by_name = VulkanContext::create({part, false});
  REQUIRE_MESSAGE(by_name.ok(), by_name.error_text());

  Result<std::unique_ptr<VulkanContext>> none = VulkanContext::create({"no-such-device-xyz", false});
  REQUIRE(!none.ok());
  const std::string text = none.error_text();
  CHECK(contains(text, "no-such-device-xyz"));
  CHECK(contains(text, "0: " + first.name));  // the list of devices there are

  Result<std::unique_ptr<VulkanContext>> bad_index = VulkanContext::create({"99", false});
  REQUIRE(!bad_index.ok());
  CHECK(contains(bad_index.error_text(), "devices available"));
}

TEST_CASE("vk: a constant colour accumulates to that colour - a params update changes it "
          "without a new pipeline") {
  auto context = make_context();
  const CompiledScene scene = constant_colour_kernel(0.25f, 0.5f, 0.75f);
  RendererOptions options = memory_cache_only();
  options.max_samples_per_dispatch = 3;  // a pass in one dispatch (a CPU device takes one sample)
  Result<std::unique_ptr<Renderer>> made = Renderer::create(*context, scene, 64, 48, options);
  REQUIRE_MESSAGE(made.ok(), made.error_text());
  Renderer& renderer = **made;
  CHECK(renderer.pipelines_created() == 1);

  RenderCallbacks fixed;
  fixed.samples_per_pass = 3;
  REQUIRE(renderer.render(7, fixed).ok());  // passes of 3, 3, 1
  CHECK(renderer.samples_done() == 7);
  Result<ImageRGBA32F> raw = renderer.read_accumulation();
  REQUIRE(raw.ok());
  CHECK(raw->at(10, 20)[3] == 7.0f);
  CHECK(raw->at(63, 47)[0] == doctest::Approx(7 * 0.25f));

  Result<ImageRGBA32F> image = renderer.read_image();
  REQUIRE(image.ok());
  REQUIRE(image->width == 64);
  REQUIRE(image->height == 48);
  CHECK(image->at(5, 5)[0] == doctest::Approx(0.25f));
  CHECK(image->at(5, 5)[1] == doctest::Approx(0.5f));
  CHECK(image->at(5, 5)[2] == doctest::Approx(0.75f));
  CHECK(image->at(5, 5)[3] == 1.0f);
  const RenderStats stats = renderer.stats();
  CHECK(stats.samples_done == 7);
  CHECK(stats.counters[si::kCounterSteps] == 64u * 48u * 7u);
  CHECK(stats.counters[si::kCounterRays] == 64u * 48u * 3u);  // one per pixel per pass
  CHECK(stats.glslang_ms > 0);
  CHECK(stats.wall_ms > 0);

  ParamBlock red = scene.params;
  red.set_vec3(scene.layout.find("colour")->offset, 1.0f, 0.0f, 0.0f);
  REQUIRE(renderer.update_params(red).ok());
  CHECK(renderer.samples_done() == 0);
  CHECK(renderer.stats().counters[si::kCounterSteps] == 0);
  REQUIRE(renderer.render(2).ok());
  image = renderer.read_image();
  REQUIRE(image.ok());
  CHECK(image->at(30, 30)[0] == doctest::Approx(1.0f));
  CHECK(image->at(30, 30)[1] == doctest::Approx(0.0f));
  CHECK(renderer.pipelines_created() == 1);

  // The same source through set_program is a params update too.
  CompiledScene green = scene;
  green.params.set_vec3(scene.layout.find("colour")->offset, 0.0f, 1.0f, 0.0f);
  REQUIRE(renderer.set_program(green).ok());
  REQUIRE(renderer.render(1).ok());
  image = renderer.read_image();
  REQUIRE(image.ok());
  CHECK(image->at(0, 0)[1] == doctest::Approx(1.0f));
  CHECK(renderer.pipelines_created() == 1);

  // A params block of the wrong size is refused.
  CHECK(!renderer.update_params(ParamBlock()).ok());
}

TEST_CASE("vk: tiles of 128 cover a 300x200 image exactly once per pass") {
  auto context = make_context();
  const CompiledScene scene = pixel_coordinate_kernel();
  RendererOptions options;
  options.tile_size = 128;
  options.max_samples_per_dispatch = 2;  // a pass in one dispatch per tile
  Result<std::unique_ptr<Renderer>> made = Renderer::create(*context, scene, 300, 200, options);
  REQUIRE_MESSAGE(made.ok(), made.error_text());
  Renderer& renderer = **made;
  RenderCallbacks fixed;
  fixed.samples_per_pass = 2;
  REQUIRE(renderer.render(6, fixed).ok());  // 3 passes
  CHECK(renderer.stats().counters[si::kCounterRays] == 300u * 200u * 3u);

  Result<ImageRGBA32F> raw = renderer.read_accumulation();
  REQUIRE(raw.ok());
  int wrong = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 300; ++x) {
      const float* p = raw->at(x, y);
      if (p[3] != 6.0f || p[0] != 6.0f * x || p[1] != 6.0f * y || p[2] != 6.0f) ++wrong;
    }
  }
  CHECK(wrong == 0);

  // After a resize the new size is covered the same way.
  REQUIRE(renderer.resize(130, 129).ok());
  CHECK(renderer.samples_done() == 0);
  REQUIRE(renderer.render(1).ok());
  CHECK(renderer.stats().counters[si::kCounterRays] == 130u * 129u);
  Result<ImageRGBA32F> image = renderer.read_image();
  REQUIRE(image.ok());
  CHECK(image->width == 130);
  CHECK(image->at(129, 128)[0] == 129.0f);
  CHECK(image->at(129, 128)[1] == 128.0f);
}

TEST_CASE("vk: progress - automatic pass size and cancellation") {
  auto context = make_context();
  Result<std::unique_ptr<Renderer>> made =
      Renderer::create(*context, constant_colour_kernel(1, 1, 1), 32, 32);
  REQUIRE(made.ok());
  Renderer& renderer = **made;

  std::vector<std::uint32_t> reports;
  RenderCallbacks automatic;
  automatic.progress = [&](std::uint32_t done, std::uint32_t total) {
    CHECK(total == 40);
    reports.push_back(done);
  };
  REQUIRE(renderer.render(40, automatic).ok());
  REQUIRE(!reports.empty());
  CHECK(reports.front() == 1);  // the first pass has one sample
  CHECK(reports.back() == 40);
  CHECK(renderer.samples_done() == 40);

  renderer.reset_accumulation();
  RenderCallbacks cancel_after_first;
  cancel_after_first.samples_per_pass = 4;
  cancel_after_first.cancelled = [] { return true; };
  REQUIRE(renderer.render(100, cancel_after_first).ok());
  CHECK(renderer.samples_done() == 4);
}

// Going back to a structure among the last four replaced takes its pipeline again (no SPIR-V, no
// pipeline, no warm-up); one replaced longer ago comes from the SPIR-V cache with a new pipeline.
TEST_CASE("vk: a new structure makes a new pipeline - an earlier one reuses its pipeline or its SPIR-V") {
  auto context = make_context();
  const CompiledScene a = constant_colour_kernel(0.5f, 0.5f, 0.5f);
  const CompiledScene b = constant_colour_kernel(0.5f, 0.5f, 0.5f, " * 2.0");
  Result<std::unique_ptr<Renderer>> made = Renderer::create(*context, a, 16, 16, memory_cache_only());
  REQUIRE(made.ok());
  Renderer& renderer = **made;
  REQUIRE(renderer.set_program(b).ok());
  CHECK(renderer.pipelines_created() == 2);
  CHECK(renderer.stats().glslang_ms > 0);
  REQUIRE(renderer.render(1).ok());
  Result<ImageRGBA32F> image = renderer.read_image();
  REQUIRE(image.ok());
  CHECK(image->at(3, 3)[0] == doctest::Approx(1.0f));

  REQUIRE(renderer.set_program(a).ok());
  CHECK(renderer.pipelines_created() == 2);  // a's own pipeline again
  CHECK(renderer.stats().spirv_cache.pipelines_reused == 1);
  CHECK(renderer.stats().glslang_ms == 0);
  CHECK(renderer.stats().pipeline_ms == 0);
  CHECK(renderer.samples_done() == 0);
  REQUIRE(renderer.render(1).ok());
  image = renderer.read_image();
  REQUIRE(image.ok());
  CHECK(image->at(3, 3)[0] == doctest::Approx(0.5f));

  // Four more structures push b out of the last four replaced: b comes back from the SPIR-V
  // cache, with a pipeline built again.
  for (const char* factor : {" * 0.25", " * 0.5", " * 0.75", " * 1.5"})
    REQUIRE(renderer.set_program(constant_colour_kernel(0.5f, 0.5f, 0.5f, factor)).ok());
  CHECK(renderer.pipelines_created() == 6);
  REQUIRE(renderer.set_program(b).ok());
  CHECK(renderer.pipelines_created() == 7);
  CHECK(renderer.stats().spirv_cache.pipelines_reused == 1);
  CHECK(renderer.stats().spirv_cache.from_memory == 1);
  CHECK(renderer.stats().glslang_ms == 0);
  REQUIRE(renderer.render(1).ok());
  image = renderer.read_image();
  REQUIRE(image.ok());
  CHECK(image->at(3, 3)[0] == doctest::Approx(1.0f));

  // A broken program leaves the current one (b) in place.
  CompiledScene broken = constant_colour_kernel(0, 0, 0, " * undefined_thing");
  CHECK(!renderer.set_program(broken).ok());
  REQUIRE(renderer.render(1).ok());
  image = renderer.read_image();
  REQUIRE(image.ok());
  CHECK(image->at(3, 3)[0] == doctest::Approx(1.0f));
}

TEST_CASE("vk: a compile error in generated code quotes the offending source line") {
  const CompiledScene scene = constant_colour_kernel(1, 1, 1, " * undefined_thing");
  Result<CompileResult> compiled = compile_glsl(scene);
  REQUIRE(!compiled.ok());
  REQUIRE(!compiled.errors().empty());
  const Diagnostic& d = compiled.errors().front();
  CHECK(d.file == "generated");
  REQUIRE(d.line > 0);
  CHECK(contains(d.message, "'undefined_thing' : undeclared identifier"));
  // The quote holds the failing line, marked with '>' and its number, and its neighbours.
  const std::string failing =
      "acc.rgb += P.colour * P.gain * float(push.sample_count) * undefined_thing;";
  const std::size_t at = d.message.find(failing);
  REQUIRE(at != std::string::npos);
  const std::size_t line_start = d.message.rfind('\n', at) + 1;
  const std::string marked = d.message.substr(line_start, at - line_start);
  CHECK(contains(marked, "> " + std::to_string(d.line) + " | "));
  CHECK(contains(d.message, "vec4 acc = imageLoad(accumulation, pixel);"));  // 1 line before
  CHECK(contains(d.message, "atomicAdd(stats.counters[COUNTER_RAYS], 1u);"));  // 3 lines after
  CHECK(!contains(d.message, "atomicAdd(stats.counters[COUNTER_STEPS]"));     // 4 lines after
}

TEST_CASE("vk: a compile error under a #line directive is reported at that file and node") {
  KernelSource body;
  body.add("void main() {");
  body.add("#line 14 \"scene.json\"", {"scene.json", 13, "ring"});
  body.add("    float d = torus_distance(vec3(0.0));", {"scene.json", 14, "ring"});
  body.add("}", {"scene.json", 15, "ring"});
  ParamLayout layout;
  layout.add("gain", FieldType::Float);
  CompiledScene scene = make_kernel(KernelKind::Render, layout, body);
  Result<CompileResult> compiled = compile_glsl(scene);
  REQUIRE(!compiled.ok());
  const Diagnostic& d = compiled.errors().front();
  CHECK(d.file == "scene.json");
  CHECK(d.line == 14);
  CHECK(d.node == "ring");
  CHECK(contains(d.message, "torus_distance"));
  CHECK(contains(d.message, ">"));
  CHECK(contains(d.message, "float d = torus_distance(vec3(0.0));"));
  CHECK(contains(d.format(), "scene.json:14: node 'ring': "));
}

TEST_CASE("vk: reflection catches a C++ layout that disagrees with the shader") {
  const ParamLayout shader_layout = colour_layout();
  KernelSource body = constant_colour_main();
  // What the reflection check says of a kernel whose shader declares shader_layout while the
  // C++ side describes `layout`: "" when they agree.
  auto complaint = [&](const ParamLayout& layout) {
    const CompiledScene scene = make_kernel(KernelKind::Render, layout, body, &shader_layout);
    Result<CompileResult> compiled = compile_glsl(scene);
    REQUIRE_MESSAGE(compiled.ok(), compiled.error_text());
    const Status checked = check_reflection(compiled->spirv, scene);
    return checked.ok() ? std::string() : checked.error_text();
  };

  SUBCASE("agreeing layout passes") {
    CHECK(complaint(shader_layout).empty());
  }
  SUBCASE("an extra field in the layout") {
    ParamLayout layout = colour_layout();
    layout.add("extra", FieldType::Vec4);
    CHECK(contains(complaint(layout), "'extra'"));
  }
  SUBCASE("fields in another order: both offsets are named") {
    ParamLayout layout;
    layout.add("colour", FieldType::Vec3);  // offset 0, shader has it at 16
    layout.add("gain", FieldType::Float);   // offset 12, shader has it at 0
    const std::string text = complaint(layout);
    CHECK(contains(text, "'colour': shader offset 16, layout offset 0"));
    CHECK(contains(text, "'gain': shader offset 0, layout offset 12"));
  }
  SUBCASE("a field of another type") {
    ParamLayout layout;
    layout.add("gain", FieldType::Int);
    layout.add("colour", FieldType::Vec3);
    CHECK(contains(complaint(layout), "'gain': shader type float, layout type int"));
  }
}

TEST_CASE("vk: the probe kernel returns the distance function at each point") {
  auto context = make_context();
  const CompiledScene scene = sphere_probe_kernel(1.25f);
  std::vector<std::array<float, 3>> points;
  for (int i = 0; i < 130; ++i) {  // three workgroups, the last one partial
    points.push_back({0.1f * i - 6.0f, 0.03f * i, -0.02f * i + 1.0f});
  }
  Result<std::vector<float>> distances = probe_distances(*context, scene, points);
  REQUIRE_MESSAGE(distances.ok(), distances.error_text());
  REQUIRE(distances->size() == points.size());
  int wrong = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const double expected = std::sqrt((p[0] - 0.5) * (p[0] - 0.5) + p[1] * p[1] + p[2] * p[2]) - 1.25;
    if (!(std::abs((*distances)[i] - expected) <= 1e-5)) ++wrong;  // NaN counts as wrong
  }
  CHECK(wrong == 0);

  // A render kernel is not a probe kernel.
  CHECK(!probe_distances(*context, constant_colour_kernel(1, 1, 1), points).ok());
}

TEST_CASE("vk: with validation enabled - a full round gives no validation errors") {
  auto context = make_context(true);
  if (!context->validation_enabled()) {
    MESSAGE("VK_LAYER_KHRONOS_validation is not installed; skipped");
    return;
  }
  {
    Result<std::unique_ptr<Renderer>> made =
        Renderer::create(*context, pixel_coordinate_kernel(), 100, 70, {64});
    REQUIRE_MESSAGE(made.ok(), made.error_text());
    Renderer& renderer = **made;
    REQUIRE(renderer.render(3).ok());
    REQUIRE(renderer.read_image().ok());
    REQUIRE(renderer.set_program(constant_colour_kernel(1, 0, 1)).ok());
    REQUIRE(renderer.resize(33, 17).ok());
    REQUIRE(renderer.render(2).ok());
    REQUIRE(renderer.read_image().ok());
  }
  Result<std::vector<float>> distances =
      probe_distances(*context, sphere_probe_kernel(1.0f), {{0, 0, 0}, {2, 0, 0}});
  REQUIRE(distances.ok());
  CHECK((*distances)[1] == doctest::Approx(0.5f));  // |(2,0,0) - (0.5,0,0)| - 1
  // ~TestContext checks that the layer reported no error.
}

// The debug views' code is compiled only into a second pipeline, specialised with DEBUG_VIEWS on
// and made when a debug view first renders; the beauty pipeline is specialised without it.
TEST_CASE("vk: debug views get their own pipeline on first use - beauty renders never make it") {
  auto context = make_context();
  const Scene scene = load_scene_from_string(R"({"procsdf": 1,
    "render": {"width": 16, "height": 12, "samples": 1},
    "materials": {"c": {"type": "diffuse", "color": [0.2, 0.4, 0.6]}},
    "nodes": {"s": {"type": "sphere"}, "o": {"type": "object", "input": "s", "material": "c"}},
    "objects": ["o"]})", "views.json").value();
  Result<CompiledScene> compiled = compile_scene(scene);
  REQUIRE(compiled.ok());
  // The kernel declares the constant the renderer specialises (SpecId 0): OpDecorate id SpecId 0.
  Result<CompileResult> spirv = compile_glsl(*compiled);
  REQUIRE(spirv.ok());
  bool spec_id_0 = false;
  for (std::size_t i = 0; i + 3 < spirv->spirv.size(); ++i)
    spec_id_0 |= spirv->spirv[i] == ((4u << 16) | 71u) && spirv->spirv[i + 2] == 1u && spirv->spirv[i + 3] == 0u;
  CHECK(spec_id_0);

  Result<std::unique_ptr<Renderer>> made = Renderer::create(*context, *compiled, 16, 12, memory_cache_only());
  REQUIRE(made.ok());
  Renderer& renderer = **made;
  REQUIRE(renderer.render(2).ok());
  const ImageRGBA32F beauty = renderer.read_image().value();
  CHECK(renderer.pipelines_created() == 1);
  renderer.set_view(4);  // albedo: the sphere's colour where the camera ray hits it
  REQUIRE(renderer.render(1).ok());
  CHECK(renderer.pipelines_created() == 2);
  const ImageRGBA32F albedo = renderer.read_image().value();
  const std::size_t centre = (std::size_t(6) * 16 + 8) * 4;
  CHECK(albedo.pixels[centre + 0] == doctest::Approx(0.2).epsilon(1e-4));
  CHECK(albedo.pixels[centre + 2] == doctest::Approx(0.6).epsilon(1e-4));
  renderer.set_view(1);  // normals: the same debug pipeline
  REQUIRE(renderer.render(1).ok());
  CHECK(renderer.pipelines_created() == 2);
  renderer.set_view(0);  // back to beauty: the first pipeline, the same bits as before
  REQUIRE(renderer.render(2).ok());
  CHECK(renderer.pipelines_created() == 2);
  CHECK(renderer.read_image().value().pixels == beauty.pixels);
}
