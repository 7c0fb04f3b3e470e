// Random valid scene graphs (issue 7): seeded, reproducible scenes of random built-in node types
// (operations with several inputs, transforms, nesting, sub-graphs shared by several nodes,
// several objects and materials), with every parameter drawn from its declared range, its ends and
// other extreme-but-valid values included, and odd characters in the names. Each scene must pass
// validation, survive a save and load unchanged, generate GLSL that glslang accepts (no device
// needed), and give finite distances on the double-precision CPU evaluator at 300 points. The
// first 64 also go to the device, where the generic program must give the distances the scene's
// own kernel gives.
//
// A failure prints the seed and the scene's JSON. To run one seed alone:
//   PROCSDF_RANDOM_GRAPH_SEED=1234 ./tests/procsdf_tests -tc="random graphs*"
// and the JSON it prints renders with `procsdf render` as it is. PROCSDF_RANDOM_GRAPH_COUNT=N
// checks N scenes from that seed (or the usual first one) instead of 1,000, to search further.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "procsdf/cpu_field.h"
#include "procsdf/generator.h"
#include "procsdf/node_table.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/probe.h"
#include "procsdf/vk/shader_compiler.h"
#include "test_support.h"

using namespace procsdf;

namespace {

constexpr std::uint32_t kFirstSeed = 7000;
constexpr int kGraphs = 1000;
// Every scene goes through glslang: that is most of the test's time, about 10 ms of CPU a scene
// (11 s of CPU for the 1,000, 16 to 20 s of wall time on a busy two-core machine), against about
// 1 s for generating and evaluating them all, so no subset is needed to stay well under a minute.
constexpr int kPoints = 300;

using Rng = std::mt19937_64;

double uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
int uniform_int(Rng& rng, int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }
bool chance(Rng& rng, double p) { return uniform(rng, 0, 1) < p; }

// One number of [lo, hi]: mostly in the few-units scale scenes are built at, often an end of the
// range or a value just inside it, a tiny one, zero or the default.
double random_number(Rng& rng, double lo, double hi, double fallback) {
  auto clamped = [&](double v) { return std::min(hi, std::max(lo, v)); };
  switch (uniform_int(rng, 0, 11)) {
    case 0: return lo;
    case 1: return hi;
    case 2: return std::nextafter(lo, hi);
    case 3: return std::nextafter(hi, lo);
    case 4: return uniform(rng, lo, hi);
    case 5: return clamped((chance(rng, 0.5) ? 1 : -1) * std::pow(10.0, uniform(rng, -9, -3)));
    case 6: return clamped(0.0);
    case 7: return fallback;
    default: {
      const double a = std::max(lo, -2.0), b = std::min(hi, 2.0);
      return a < b ? uniform(rng, a, b) : uniform(rng, lo, hi);
    }
  }
}

ParamValue random_param(Rng& rng, const ParamSpec& spec) {
  ParamValue v;
  const int components = spec.kind == ParamKind::Vec3 ? 3 : 1;
  for (int attempt = 0; attempt < 20; ++attempt) {
    for (int c = 0; c < components; ++c) v.v[c] = random_number(rng, spec.min, spec.max, spec.default_value[c]);
    if (!spec.nonzero_length || glm::length(v.v) > 0.0) return v;
  }
  v.v = spec.default_value;
  return v;
}

// Names as a user might write them, and some no one would: spaces, quotes, slashes and tildes (JSON
// pointer escapes), backslashes, newlines, tabs, comment markers and non-ASCII letters.
std::string random_name(Rng& rng, const std::string& stem, int index) {
  static const char* const odd[] = {" ", "-", ".", "/", "~", "~1", "\"", "'", "\\", "\n", "\t", "*/",
                                    "//", "#", "%", "$", "{", "}", "é", "日本", "\xF0\x9F\x98\x80", "(a)"};
  // The index right after the stem keeps names unique: no odd part starts with a digit.
  std::string name = stem + std::to_string(index);
  if (chance(rng, 0.3)) {
    const int parts = uniform_int(rng, 1, 3);
    for (int i = 0; i < parts; ++i) name += odd[uniform_int(rng, 0, int(std::size(odd)) - 1)];
  }
  return name;
}

std::vector<const NodeType*> types_of(NodeCategory category) {
  std::vector<const NodeType*> out;
  for (const NodeType& t : node_types())
    if (t.category == category) out.push_back(&t);
  return out;
}

Scene random_scene(std::uint32_t seed) {
  Rng rng(seed);
  static const std::vector<const NodeType*> primitives = types_of(NodeCategory::Primitive);
  static const std::vector<const NodeType*> operations = types_of(NodeCategory::Operation);
  static const std::vector<const NodeType*> transforms = types_of(NodeCategory::Transform);
  auto pick = [&](const std::vector<const NodeType*>& from) { return from[std::size_t(uniform_int(rng, 0, int(from.size()) - 1))]; };
  Scene s;

  // Camera, sky and render settings anywhere in their ranges (the camera never degenerate).
  s.camera.position = glm::dvec3(uniform(rng, -20, 20), uniform(rng, -20, 20), uniform(rng, 5, 30));
  s.camera.target = glm::dvec3(uniform(rng, -2, 2), uniform(rng, -2, 2), uniform(rng, -2, 2));
  s.camera.fov_y = random_number(rng, 0.01, 179, 40);
  if (chance(rng, 0.3)) s.camera.aperture = random_number(rng, 0, 1e3, 0);
  if (chance(rng, 0.3)) s.camera.focus_distance = random_number(rng, 0, 1e3, 0);
  s.world.sky_top = glm::dvec3(random_number(rng, 0, 1e6, 0.5));
  s.world.sky_strength = random_number(rng, 0, 1e6, 1);
  s.render.width = int(random_number(rng, 1, 16384, 640));
  s.render.height = int(random_number(rng, 1, 16384, 480));
  s.render.samples = int(random_number(rng, 1, 1 << 24, 64));
  s.render.max_bounces = int(random_number(rng, 0, 1024, 8));
  s.render.max_steps = int(random_number(rng, 1, 1 << 20, 256));
  s.render.max_distance = random_number(rng, 1e-6, 1e12, 100);
  s.render.seed = std::uint32_t(rng());

  const int material_count = uniform_int(rng, 1, 4);
  for (int i = 0; i < material_count; ++i) {
    const MaterialType& type = material_types()[std::size_t(uniform_int(rng, 0, int(material_types().size()) - 1))];
    Material m;
    m.name = random_name(rng, "mat", i);
    m.type = type.name;
    for (const ParamSpec& p : type.params) m.params.push_back(random_param(rng, p));
    s.materials.push_back(std::move(m));
  }

  // The graph, bottom up: each node takes its inputs from the nodes made before it, half the time
  // the newest (long chains, deep nesting), otherwise any (sub-graphs shared by several nodes).
  // A node that would unfold (shared inputs counted once per use, limits::kMaxUnfoldedNodes)
  // into more than kMaxUnfolded evaluations becomes a primitive instead: such scenes are refused
  // far above this, and this keeps each scene's CPU evaluation quick.
  constexpr std::uint64_t kMaxUnfolded = 5000;
  const int node_count = chance(rng, 0.05) ? uniform_int(rng, 40, 160) : uniform_int(rng, 1, 40);
  std::vector<int> uses;
  std::vector<std::uint64_t> unfolded;
  for (int i = 0; i < node_count; ++i) {
    const double r = uniform(rng, 0, 1);
    const NodeType* type = s.nodes.empty() || r < 0.3 ? pick(primitives) : r < 0.65 ? pick(transforms) : pick(operations);
    const int inputs = type->max_inputs >= 0 ? uniform_int(rng, type->min_inputs, type->max_inputs)
                                             : type->min_inputs + (chance(rng, 0.2) ? uniform_int(rng, 2, 12) : uniform_int(rng, 0, 2));
    std::vector<int> from;
    std::uint64_t size = 1;
    for (int k = 0; k < inputs; ++k) {
      from.push_back(chance(rng, 0.5) ? int(s.nodes.size()) - 1 : uniform_int(rng, 0, int(s.nodes.size()) - 1));
      size += unfolded[std::size_t(from.back())];
    }
    if (size > kMaxUnfolded) {
      type = pick(primitives);
      from.clear();
      size = 1;
    }
    Node n;
    n.name = random_name(rng, "n", i);
    n.type = type->name;
    for (int k : from) {
      n.inputs.push_back(s.nodes[std::size_t(k)].name);
      ++uses[std::size_t(k)];
    }
    // Values each in range, drawn again while they break a rule across parameters (a
    // cylinder's two ends the same point).
    int attempts = 0;
    do {
      n.params.clear();
      for (const ParamSpec& p : type->params) n.params.push_back(random_param(rng, p));
    } while (type->check_params && !type->check_params(n.params).empty() && ++attempts < 20);
    s.nodes.push_back(std::move(n));
    uses.push_back(0);
    unfolded.push_back(size);
  }

  // Objects: mostly on the graph's roots (nodes nothing else uses), sometimes on inner nodes.
  std::vector<int> roots;
  for (std::size_t i = 0; i < s.nodes.size(); ++i)
    if (uses[i] == 0) roots.push_back(int(i));
  const int object_count = uniform_int(rng, 1, 5);
  const int graph_size = int(s.nodes.size());  // objects cannot feed objects
  const NodeType& object_type = *find_node_type("object");
  for (int i = 0; i < object_count; ++i) {
    const int shape = i < int(roots.size()) && chance(rng, 0.8) ? roots[std::size_t(i)]
                                                                : uniform_int(rng, 0, graph_size - 1);
    Node o;
    o.name = random_name(rng, "obj", i);
    o.type = object_type.name;
    o.inputs = {s.nodes[std::size_t(shape)].name};
    o.params = {ParamValue{glm::dvec3(0), s.materials[std::size_t(uniform_int(rng, 0, material_count - 1))].name}};
    s.objects.push_back(o.name);
    s.nodes.push_back(std::move(o));
  }
  return s;
}

std::vector<glm::dvec3> random_points(std::uint32_t seed) {
  Rng rng(seed ^ 0x9e3779b97f4a7c15ull);
  std::vector<glm::dvec3> points = {glm::dvec3(0), glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 1e6),
                                    glm::dvec3(-1e6, 1e6, -1e6)};
  while (points.size() < std::size_t(kPoints)) {
    const double r = uniform(rng, 0, 1);
    const double scale = r < 0.6 ? 4 : r < 0.85 ? 1e3 : 1e6;
    points.emplace_back(uniform(rng, -scale, scale), uniform(rng, -scale, scale), uniform(rng, -scale, scale));
  }
  return points;
}

// What is wrong with one scene, or "" when nothing is.
std::string check_scene(const Scene& scene, std::uint32_t seed) {
  if (Diagnostics d = validate_scene(scene); !d.empty()) return "validation: " + format_diagnostics(d);
  const std::string text = save_scene_to_string(scene);
  Result<Scene> loaded = load_scene_from_string(text, "random_" + std::to_string(seed) + ".json");
  if (!loaded) return "loading the saved scene: " + loaded.error_text();
  if (!(*loaded == scene)) return "the saved scene loads back different";

  Result<CompiledScene> compiled = compile_scene(*loaded);
  if (!compiled) return "generation: " + compiled.error_text();
  Result<vk::CompileResult> spirv = vk::compile_glsl(*compiled);
  if (!spirv) return "glslang: " + spirv.error_text();
  if (Status r = vk::check_reflection(spirv->spirv, *compiled); !r) return "reflection: " + r.error_text();

  // Each object on its own, so a non-finite distance cannot hide behind a finite one of another.
  const std::vector<glm::dvec3> points = random_points(seed);
  for (const std::string& object : loaded->objects) {
    Scene one = *loaded;
    one.objects = {object};
    const CpuField field(one);
    for (const glm::dvec3& p : points) {
      const double d = field.evaluate(p).distance;
      if (!std::isfinite(d)) {
        std::ostringstream out;
        out.precision(17);
        out << "object '" << object << "': the CPU distance at (" << p.x << ", " << p.y << ", " << p.z << ") is " << d;
        return out.str();
      }
    }
  }
  return {};
}

}  // namespace

TEST_CASE("random graphs: 1000 valid scenes validate - generate GLSL glslang accepts - give finite CPU distances") {
  std::uint32_t first = kFirstSeed;
  int count = kGraphs;
  if (const char* one = std::getenv("PROCSDF_RANDOM_GRAPH_SEED")) {
    first = std::uint32_t(std::strtoul(one, nullptr, 10));
    count = 1;
  }
  if (const char* n = std::getenv("PROCSDF_RANDOM_GRAPH_COUNT")) count = std::max(1, std::atoi(n));
  int failures = 0, checked = 0;
  for (int i = 0; i < count && failures < 5; ++i) {
    const std::uint32_t seed = first + std::uint32_t(i);
    const Scene scene = random_scene(seed);
    const std::string problem = check_scene(scene, seed);
    ++checked;
    if (problem.empty()) continue;
    ++failures;
    // The seed reproduces it; the JSON is the scene itself, for procsdf render or a bug report.
    FAIL_CHECK("seed " << seed << " (PROCSDF_RANDOM_GRAPH_SEED=" << seed << "): " << problem << "\nthe scene:\n"
                       << save_scene_to_string(scene));
  }
  if (failures >= 5) FAIL("stopped after 5 failing scenes");
  MESSAGE(checked << " scenes checked, each compiled with glslang");
  CHECK(checked == count);
}

// The generic program interprets the graph that the scene's own kernel has written out: on random
// graphs (shared sub-graphs, deep nesting, extreme values, points out to 1e6) the two probe
// kernels must give the same distances, on the device. A graph deeper than the interpreter's
// stacks, or longer than its cap (shared sub-graphs are written once per use), is refused, saying
// so; most are not.
TEST_CASE("random graphs: the generic program's distances equal the scene's own kernel's on the device") {
  constexpr int kScenes = 64;
  auto context = test::make_context();
  int compared = 0;
  for (int i = 0; i < kScenes; ++i) {
    const std::uint32_t seed = kFirstSeed + std::uint32_t(i);
    CAPTURE(seed);
    const Scene scene = random_scene(seed);
    GeneratorOptions options;
    options.kind = KernelKind::Probe;
    const auto own = compile_scene(scene, options);
    REQUIRE(own.ok());
    options.generic = true;
    const auto generic = compile_scene(scene, options);
    if (!generic) {
      INFO(generic.error_text());
      CHECK((generic.error_text().find("holds no more") != std::string::npos ||
             generic.error_text().find("instructions of the generic program") != std::string::npos));
      continue;
    }
    std::vector<std::array<float, 3>> points;
    for (const glm::dvec3& p : random_points(seed)) points.push_back({float(p.x), float(p.y), float(p.z)});
    const auto own_distances = vk::probe_distances(*context, *own, points);
    const auto generic_distances = vk::probe_distances(*context, *generic, points);
    REQUIRE(own_distances.ok());
    REQUIRE(generic_distances.ok());
    for (std::size_t k = 0; k < points.size(); ++k) {
      const float a = (*own_distances)[k], b = (*generic_distances)[k];
      if (std::isnan(a) && std::isnan(b)) continue;
      CAPTURE(k);
      CAPTURE(a);
      CAPTURE(b);
      // Equal values first: both kernels may give the same infinity, and inf - inf is NaN.
      REQUIRE((a == b || std::abs(double(a) - double(b)) <= 1e-6 * std::max(1.0, std::abs(double(a)))));
    }
    ++compared;
  }
  MESSAGE(compared << " of " << kScenes << " random graphs compared");
  CHECK(compared >= kScenes / 2);
  test::check_validation_clean(*context);
}
