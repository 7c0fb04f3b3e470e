// Large folds (issue: thousands of primitives in one shape): a long chain of operations loads
// and is one fold; a fold of many elements is evaluated from the parameter block over a grid
// whose cells list the elements that can change its value; the pruned field equals the full one.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "../core/src/fold_pruning.h"
#include "procsdf/bounds.h"
#include "procsdf/cpu_field.h"
#include "procsdf/generator.h"
#include "procsdf/procsdf.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/probe.h"
#include "test_support.h"

using namespace procsdf;

namespace {

Node make_node(const std::string& type_name, const std::string& name, std::vector<std::string> inputs) {
  const NodeType& type = *TypeRegistry::builtin()->find_node_type(type_name);
  Node n;
  n.name = name;
  n.type = type_name;
  n.inputs = std::move(inputs);
  for (const ParamSpec& p : type.params) n.params.push_back(ParamValue{p.default_value, ""});
  return n;
}

// A scene of one object over `top`, with a diffuse material.
Scene scene_with(std::vector<Node> nodes, const std::string& top) {
  Scene s;
  s.materials.push_back({"m", "diffuse", {ParamValue{glm::dvec3(0.7, 0.5, 0.4), ""}}, 0});
  s.nodes = std::move(nodes);
  Node object = make_node("object", "obj", {top});
  object.params[0].text = "m";
  s.nodes.push_back(object);
  s.objects = {"obj"};
  return s;
}

// The molecule of make_molecule_scenes.py in code: n spheres in a ball of radius 1 about
// (0, 1.2, 0), smooth-unioned over k, as one n-ary node or as a left-deep chain of binary ones.
std::vector<Node> molecule(int n, bool chain, std::uint32_t seed, std::string& top) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const double radius = std::cbrt(0.9 / n), k = 0.5 * radius;
  std::vector<Node> nodes;
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) {
    glm::dvec3 p;
    do p = {u(rng), u(rng), u(rng)};
    while (glm::dot(p, p) > 1);
    Node s = make_node("sphere", "s" + std::to_string(i), {});
    s.params[0].v.x = radius * (1.0 + 0.2 * u(rng));
    Node t = make_node("translate", "a" + std::to_string(i), {s.name});
    t.params[0].v = p + glm::dvec3(0, 1.2, 0);
    names.push_back(t.name);
    nodes.push_back(s);
    nodes.push_back(t);
  }
  if (chain) {
    top = names[0];
    for (int i = 1; i < n; ++i) {
      Node link = make_node("smooth_union", "u" + std::to_string(i), {top, names[std::size_t(i)]});
      link.params[0].v.x = k;
      top = link.name;
      nodes.push_back(link);
    }
  } else {
    Node blob = make_node("smooth_union", "blob", names);
    blob.params[0].v.x = k;
    nodes.push_back(blob);
    top = "blob";
  }
  return nodes;
}

Scene molecule_scene(int n, bool chain, int width = 32, int height = 24) {
  std::string top;
  std::vector<Node> nodes = molecule(n, chain, 7, top);
  Scene s = scene_with(std::move(nodes), top);
  s.camera.position = {0, 1.6, 4.2};
  s.camera.target = {0, 1.2, 0};
  s.render.width = width;
  s.render.height = height;
  s.render.samples = 4;
  s.render.max_bounces = 3;
  return s;
}

// The scene rendered at its size and samples, with no NaN and no loop cut short (render_scene).
ImageRGBA32F render(const Scene& scene) {
  auto context = test::make_context();
  ImageRGBA32F image = test::render_scene(*context, scene);
  test::check_validation_clean(*context);
  return image;
}

// A placed primitive: a random bounded built-in primitive under a random similarity (one to
// three transforms), named with `tag`.
std::string placed_primitive(std::vector<Node>& nodes, const std::string& tag, std::mt19937& rng) {
  static const char* kTypes[] = {"sphere", "box", "round_box", "torus", "capsule", "hex_prism", "box_frame"};
  std::uniform_int_distribution<int> pick(0, 6), transforms(1, 3), kind(0, 4);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::string type = kTypes[pick(rng)];
  Node prim = make_node(type, tag + "_p", {});
  const NodeType& row = *TypeRegistry::builtin()->find_node_type(type);
  for (std::size_t i = 0; i < row.params.size(); ++i) prim.params[i].v = 0.3 * test::random_param_value(row.params[i], rng);
  for (std::size_t i = 0; i < row.params.size(); ++i)
    if (row.params[i].kind == ParamKind::Float || row.params[i].kind == ParamKind::Vec3)
      prim.params[i].v = glm::abs(prim.params[i].v) + 0.02;  // sizes stay positive
  if (row.check_params && !row.check_params(prim.params).empty()) prim.params = make_node(type, "", {}).params;
  std::string below = prim.name;
  nodes.push_back(prim);
  const int count = transforms(rng);
  for (int t = 0; t < count; ++t) {
    const int k = kind(rng);
    Node n = make_node(k == 0 ? "rotate_x" : k == 1 ? "rotate_y" : k == 2 ? "scale" : "translate",
                       tag + "_t" + std::to_string(t), {below});
    if (k <= 1) n.params[0].v.x = 180 * u(rng);
    else if (k == 2) n.params[0].v.x = 0.5 + 0.5 * (u(rng) + 1);
    else n.params[0].v = 2.0 * glm::dvec3(u(rng), u(rng), u(rng));
    below = n.name;
    nodes.push_back(n);
  }
  return below;
}

// The probe kernel's distances at `points` against the CPU's field of `scene`: the worst error,
// relative where the distance is over 1.
double worst_probe_error(vk::VulkanContext& context, const CompiledScene& probe, const Scene& scene,
                         const std::vector<std::array<float, 3>>& points) {
  auto gpu = vk::probe_distances(context, probe, points);
  INFO(gpu.error_text());
  REQUIRE(gpu.ok());
  const CpuField field(scene);
  double worst = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double cpu = field.evaluate(glm::dvec3(points[i][0], points[i][1], points[i][2])).distance;
    test::keep_worst(worst, std::abs(double((*gpu)[i]) - cpu) / std::max(1.0, std::abs(cpu)));
  }
  return worst;
}

// A random large fold: 64 to 320 elements (placed primitives, one in sixteen a small union of two),
// as one n-ary node or a left-deep chain of links of random operations, under a transform, and
// sometimes the cutter of a subtraction.
Scene random_large_fold(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> count(64, 320), coin(0, 3), op(0, 5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Node> nodes;
  const int n = count(rng);
  std::vector<std::string> elements;
  for (int i = 0; i < n; ++i) {
    const std::string tag = "e" + std::to_string(i);
    if (coin(rng) == 0 && coin(rng) == 0) {
      Node pair = make_node("union", tag + "_pair", {placed_primitive(nodes, tag + "a", rng), placed_primitive(nodes, tag + "b", rng)});
      nodes.push_back(pair);
      elements.push_back(pair.name);
    } else {
      elements.push_back(placed_primitive(nodes, tag, rng));
    }
  }
  static const char* kOps[] = {"union", "smooth_union", "intersection", "smooth_intersection", "subtraction", "smooth_subtraction"};
  std::string top;
  const bool chain = coin(rng) < 2;
  // Mostly unions (a fold of many intersections is mostly empty), some steps of each other kind.
  auto random_op = [&] { return u(rng) < 0.8 ? kOps[op(rng) % 2] : kOps[op(rng)]; };
  if (chain) {
    top = elements[0];
    for (int i = 1; i < n; ++i) {
      const std::string type = random_op();
      const bool binary = type.find("subtraction") != std::string::npos;
      Node link = make_node(type, "link" + std::to_string(i), {top, elements[std::size_t(i)]});
      if (!binary && coin(rng) == 0 && i + 1 < n) link.inputs.push_back(elements[std::size_t(++i)]);
      if (type.rfind("smooth_", 0) == 0) link.params[0].v.x = 0.6 * u(rng);
      top = link.name;
      nodes.push_back(link);
    }
  } else {
    const std::string type = kOps[op(rng) % 2];
    Node all = make_node(type, "all", elements);
    if (type.rfind("smooth_", 0) == 0) all.params[0].v.x = 0.6 * u(rng);
    nodes.push_back(all);
    top = "all";
  }
  Node moved = make_node("rotate_y", "turned", {top});
  moved.params[0].v.x = 37;
  nodes.push_back(moved);
  top = moved.name;
  if (coin(rng) == 0) {
    Node block = make_node("box", "block", {});
    block.params[0].v = glm::dvec3(5);
    nodes.push_back(block);
    Node cut = make_node("subtraction", "cut", {"block", top});
    nodes.push_back(cut);
    top = "cut";
  }
  return scene_with(std::move(nodes), top);
}

// Spheres and boxes, whose fields are exact, at random places under random steps: unions,
// smooth ones on odd seeds, and on every third seed intersections and subtractions among them.
struct RandomFold {
  std::vector<FoldElement> elements;
  std::vector<bool> is_box;
  std::vector<glm::dvec3> half;
  std::vector<std::uint32_t> all;
  BoundingBox box{glm::dvec3(-3.6), glm::dvec3(3.6)};

  explicit RandomFold(std::uint32_t seed, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1, 1), size(0.05, 0.4), k(0, 0.5), kind(0, 1);
    const std::size_t n = 200 + std::size_t(seed) * 40;
    elements.resize(n);
    is_box.resize(n);
    half.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      FoldElement& e = elements[i];
      is_box[i] = kind(rng) < 0.5;
      half[i] = glm::dvec3(size(rng), size(rng), size(rng));
      e.sphere.center = 3.0 * glm::dvec3(u(rng), u(rng), u(rng));
      e.sphere.radius = is_box[i] ? glm::length(half[i]) : half[i].x;
      e.center_value = is_box[i] ? -std::min({half[i].x, half[i].y, half[i].z}) : -half[i].x;
      const double r = kind(rng);
      e.op = seed % 3 == 0 ? (r < 0.7 ? FoldOp::Union : r < 0.85 ? FoldOp::Intersection : FoldOp::Subtraction) : FoldOp::Union;
      e.k = seed % 2 == 0 ? 0.0 : k(rng);
      all.push_back(std::uint32_t(i));
    }
  }
  double field(std::size_t i, const glm::dvec3& p) const {
    const glm::dvec3 q = p - elements[i].sphere.center;
    if (!is_box[i]) return glm::length(q) - half[i].x;
    const glm::dvec3 d = glm::abs(q) - half[i];
    return glm::length(glm::max(d, 0.0)) + std::min(std::max(d.x, std::max(d.y, d.z)), 0.0);
  }
  // The fold over `order` at p.
  double value(const glm::dvec3& p, const std::vector<std::uint32_t>& order) const {
    std::vector<double> values(elements.size());
    for (std::uint32_t i : order) values[i] = field(i, p);
    return fold_value(elements, values, order);
  }
  std::size_t cell_of(const FoldGrid& grid, const glm::dvec3& p) const {
    const int r = grid.resolution;
    const glm::ivec3 c = glm::min(glm::ivec3((p - box.min) / (box.max - box.min) * double(r)), r - 1);
    return (std::size_t(c.z) * std::size_t(r) + std::size_t(c.y)) * std::size_t(r) + std::size_t(c.x);
  }
  std::vector<std::uint32_t> list(const FoldGrid& grid, std::size_t cell) const {
    return {grid.lists.begin() + grid.first[cell], grid.lists.begin() + grid.first[cell] + grid.count[cell]};
  }
};

}  // namespace

TEST_CASE("pruned folds: each cell's list gives the full fold's value at random points") {
  // The fold over a cell's list against the fold over every element, in double, where the only
  // difference is the left-out steps, each a no-op.
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    CAPTURE(seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    const RandomFold fold(seed, rng);
    const std::size_t n = fold.elements.size();
    const FoldGrid grid = prune_fold(fold.elements, fold.box, fold_grid_resolution(n), kMaxFoldWords);
    const int resolution = grid.resolution;
    CAPTURE(resolution);
    REQUIRE(grid.first.size() == std::size_t(resolution * resolution * resolution));
    // A union's grid refines: each level's lists are shorter.
    if (seed % 3 != 0) CHECK(resolution >= 16);
    double worst = 0;
    for (int probe = 0; probe < 2000; ++probe) {
      const glm::dvec3 p = 3.6 * glm::dvec3(u(rng), u(rng), u(rng));
      const std::vector<std::uint32_t> list = fold.list(grid, fold.cell_of(grid, p));
      REQUIRE_FALSE(list.empty());
      const double full = fold.value(p, fold.all), pruned = fold.value(p, list);
      test::keep_worst(worst, std::abs(full - pruned) / std::max(1.0, std::abs(full)));
    }
    INFO("worst relative difference " << worst);
    CHECK(worst <= 1e-12);
    // And it prunes: a cell lists a small part of the elements of a union. Intersections and
    // subtractions in between widen the value so far, and what comes after them prunes less.
    const double mean = double(grid.lists.size()) / double(grid.first.size());
    INFO("elements per cell " << mean << " of " << n);
    CHECK(mean < (seed % 3 == 0 ? 0.5 : 0.1) * double(n));
  }
}

TEST_CASE("pruned folds: a render grid's skipped cells are at least their bound from the surface") {
  // A render kernel's grid (no lists where cells are skipped): at random points of a skipped
  // cell, the bound the kernel returns there against the distance to points where the full fold
  // is at most 0, sampled in the cells that are not skipped (the surface lies in those); at
  // random points of the other cells, their lists give the full fold.
  int skipped_seen = 0;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    CAPTURE(seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1), unit(0, 1);
    const RandomFold fold(seed, rng);
    const std::size_t n = fold.elements.size();
    const FoldGrid grid = prune_fold(fold.elements, fold.box, fold_grid_resolution(n), kMaxFoldWords, false);
    const FoldGrid every = prune_fold(fold.elements, fold.box, fold_grid_resolution(n), kMaxFoldWords, true);
    const int r = grid.resolution;
    CAPTURE(r);
    const glm::dvec3 cell_size = grid.cell_size();
    const double edge = grid.edge();
    std::vector<std::size_t> kept_cells;
    for (std::size_t c = 0; c < grid.first.size(); ++c)
      if (!grid.skipped(c)) kept_cells.push_back(c);
    // Points inside the shape, in the kept cells. (A fold of intersections can be empty, and
    // every cell skipped.)
    std::vector<glm::dvec3> inside;
    for (int i = 0; i < 40000 && !kept_cells.empty(); ++i) {
      const std::size_t c = kept_cells[std::size_t(unit(rng) * double(kept_cells.size())) % kept_cells.size()];
      const glm::dvec3 at(double(c % std::size_t(r)), double(c / std::size_t(r) % std::size_t(r)), double(c / std::size_t(r * r)));
      const glm::dvec3 q = fold.box.min + (at + glm::dvec3(unit(rng), unit(rng), unit(rng))) * cell_size;
      if (fold.value(q, fold.list(every, fold.cell_of(every, q))) <= 0) inside.push_back(q);
    }
    INFO(inside.size() << " points inside");
    double worst_list = 0, worst_excess = 0;
    int skipped = 0;
    for (int probe = 0; probe < 1500; ++probe) {
      const glm::dvec3 p = 3.6 * glm::dvec3(u(rng), u(rng), u(rng));
      const std::size_t c = fold.cell_of(grid, p);
      if (!grid.skipped(c)) {
        const double full = fold.value(p, fold.all), pruned = fold.value(p, fold.list(grid, c));
        test::keep_worst(worst_list, std::abs(full - pruned) / std::max(1.0, std::abs(full)));
        continue;
      }
      ++skipped;
      // The kernel's bound (generator_folds.cpp), in double.
      const glm::dvec3 cell = (p - fold.box.min) / cell_size;
      const glm::dvec3 in = cell - glm::floor(cell);
      const glm::dvec3 out_of_cell = glm::min(in, 1.0 - in) * cell_size;
      const glm::dvec3 out_of_clear = out_of_cell + double(grid.layers[c]) * cell_size;
      const double bound = std::max(double(grid.low[c]) + std::min({out_of_cell.x, out_of_cell.y, out_of_cell.z}),
                                    std::min({out_of_clear.x, out_of_clear.y, out_of_clear.z}));
      CHECK(bound >= edge);
      CHECK(fold.value(p, fold.all) > 0);
      double nearest = INFINITY;
      for (const glm::dvec3& q : inside) nearest = std::min(nearest, glm::length(p - q));
      test::keep_worst(worst_excess, bound - nearest);
    }
    skipped_seen += skipped;
    INFO(skipped << " points in skipped cells");
    CHECK(worst_list <= 1e-12);
    // The bound is at most the distance to every point inside.
    CHECK(worst_excess <= 0);
    // And the skipped cells keep no list: the render grid is smaller.
    CHECK(grid.lists.size() < every.lists.size());
  }
  CHECK(skipped_seen > 1500);
}

TEST_CASE("large folds: the probe kernel's pruned field equals the CPU's full field on random large graphs") {
  auto context = test::make_context();
  int pruned = 0;
  for (std::uint32_t seed = 100; seed < 108; ++seed) {
    CAPTURE(seed);
    const Scene scene = random_large_fold(seed);
    INFO(format_diagnostics(validate_scene(scene)));
    REQUIRE(validate_scene(scene).empty());
    auto probe = compile_scene(scene, GeneratorOptions{KernelKind::Probe, false});
    INFO(probe.error_text());
    REQUIRE(probe.ok());
    // The fold went to the block; its code is one function, not one statement an element.
    const bool data = probe->source.find("float fold0(vec3 p)") != std::string::npos;
    CHECK(data);
    pruned += data;
    const std::optional<Bounds> bounds = node_bounds(scene, scene.node_index("obj"));
    REQUIRE(bounds.has_value());
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.3, 1.3);
    std::vector<std::array<float, 3>> points(1500);
    for (auto& p : points) {
      const glm::dvec3 q = bounds->box.center() + bounds->box.half_size() * glm::dvec3(u(rng), u(rng), u(rng));
      p = {float(q.x), float(q.y), float(q.z)};
    }
    const double worst = worst_probe_error(*context, *probe, scene, points);
    INFO("worst relative error " << worst);
    CHECK(worst <= 1e-4);
  }
  CHECK(pruned == 8);
  test::check_validation_clean(*context);
}

TEST_CASE("large folds: a 10000-long union chain loads and compiles to bounded code and renders as its n-ary form") {
  // Through the loader, as a file would come.
  const Scene built = molecule_scene(10000, true, 16, 12);
  Result<Scene> loaded = load_scene_from_string(save_scene_to_string(built), "chain.json");
  INFO(loaded.error_text());
  REQUIRE(loaded.ok());
  const Scene& chain = *loaded;
  const Scene nary = molecule_scene(10000, false, 16, 12);
  // The CPU evaluator walks the chain as the n-ary fold: the same value to the bit.
  const CpuField a(chain), b(nary);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    const glm::dvec3 p(u(rng), 1.2 + u(rng), u(rng));
    REQUIRE(a.evaluate(p).distance == b.evaluate(p).distance);
  }
  auto compiled = compile_scene(chain);
  INFO(compiled.error_text());
  REQUIRE(compiled.ok());
  INFO("source bytes " << compiled->source.size());
  CHECK(compiled->source.size() < 200'000);  // one case for the ten thousand spheres
  const ImageRGBA32F chain_image = render(chain);
  double sum = 0;
  for (float v : chain_image.pixels) sum += v;
  CHECK(std::isfinite(sum));
  // The same elements in the same order: the same grid, the same kernel but its comments, the
  // same image to the bit.
  const ImageRGBA32F nary_image = render(nary);
  CHECK(chain_image.pixels == nary_image.pixels);
}

// As the bounds' test of culling does (test_bounds.cpp): what a camera ray hits (the albedo view,
// at the same sample positions) agrees but for the odd silhouette sample, and the image differs
// from the full one's by no more than that differs from itself under another seed (a march that
// steps elsewhere lands a hair away, and its path may go on differently).
TEST_CASE("large folds: a 1000-primitive object renders the same pruned as with every primitive compiled") {
  constexpr std::uint32_t kAlbedoView = 4;
  Scene pruned = molecule_scene(1000, false, 48, 32);
  pruned.render.samples = 8;
  Scene full = pruned;
  full.render.culling = false;  // every element code, every element everywhere
  auto compiled = compile_scene(pruned);
  REQUIRE(compiled.ok());
  REQUIRE(compiled->source.find("float fold0(vec3 p)") != std::string::npos);
  auto compiled_full = compile_scene(full);
  REQUIRE(compiled_full.ok());
  REQUIRE(compiled_full->source.find("float fold0(vec3 p)") == std::string::npos);
  auto context = test::make_context();
  const ImageRGBA32F reference = test::render_scene(*context, full);
  const ImageRGBA32F reference_albedo = test::render_scene(*context, full, nullptr, kAlbedoView);
  Scene reseeded = full;
  reseeded.render.seed += 1;
  const double noise = test::rmse(reference, test::render_scene(*context, reseeded));
  REQUIRE(noise > 0);
  const double albedo_difference = test::rmse(reference_albedo, test::render_scene(*context, pruned, nullptr, kAlbedoView));
  const double difference = test::rmse(reference, test::render_scene(*context, pruned));
  INFO("albedo " << albedo_difference << ", beauty " << difference << " against another seed's " << noise);
  CHECK(albedo_difference < 0.02);
  CHECK(difference < 1.1 * noise);
  test::check_validation_clean(*context);
}

TEST_CASE("large folds: moving one primitive of a 1000-primitive union is a buffer write and a re-prune") {
  Scene scene = molecule_scene(1000, false, 24, 18);
  RendererOptions options;
  const char* v = std::getenv("PROCSDF_TEST_VALIDATION");
  options.validation = v && std::string(v) == "1";
  options.disk_cache = false;
  Result<Renderer> r = Renderer::create(scene, options);
  INFO(r.error_text());
  REQUIRE(r.ok());
  REQUIRE(r->render(2).ok());
  const std::size_t pipelines = r->backend().pipelines_created();
  const auto compiled = r->backend().stats().spirv_cache.compiled;
  // Out of the blob, past its bounds: the grid's box and every cell's list change.
  REQUIRE(r->set_parameter("a17", "offset", glm::dvec3(1.9, 2.4, -0.3)).ok());
  CHECK(r->backend().pipelines_created() == pipelines);
  CHECK(r->backend().stats().spirv_cache.compiled == compiled);
  r->backend().reset_accumulation();
  REQUIRE(r->render(2).ok());
  const Result<ImageRGBA32F> edited = r->read_linear();
  REQUIRE(edited.ok());
  // A renderer made for the moved scene renders the same bits.
  Scene moved = scene;
  REQUIRE(set_parameter(moved, "a17", "offset", glm::dvec3(1.9, 2.4, -0.3)).ok());
  Result<Renderer> fresh = Renderer::create(moved, options);
  REQUIRE(fresh.ok());
  REQUIRE(fresh->render(2).ok());
  const Result<ImageRGBA32F> expected = fresh->read_linear();
  REQUIRE(expected.ok());
  CHECK(edited->pixels == expected->pixels);
  const Result<ImageRGBA32F> before = [&] {
    Result<Renderer> old = Renderer::create(scene, options);
    REQUIRE(old.ok());
    REQUIRE(old->render(2).ok());
    return old->read_linear();
  }();
  REQUIRE(before.ok());
  CHECK(before->pixels != edited->pixels);  // the edit shows
}
