// See bench_scaling.h.
#include "bench_scaling.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string_view>
#include <unordered_map>

#include "procsdf/generator.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/renderer.h"

namespace procsdf::cli {
namespace {

namespace si = shader_interface;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The primitives a point evaluates: each counted once per path from an object (a sphere placed
// by a thousand translations is a thousand), planes left out.
std::size_t primitive_count(const Scene& scene) {
  std::vector<std::size_t> count(scene.nodes.size(), 0);
  std::vector<char> done(scene.nodes.size(), 0);
  std::unordered_map<std::string_view, int> index;
  for (std::size_t i = 0; i < scene.nodes.size(); ++i) index.emplace(scene.nodes[i].name, int(i));
  std::size_t total = 0;
  for (const std::string& object : scene.objects) {
    // Depth first with a stack of our own: a chain of ten thousand unions takes no call stack.
    std::vector<std::pair<int, std::size_t>> path{{index.at(object), 0}};
    while (!path.empty()) {
      auto& [node, next] = path.back();
      const Node& n = scene.nodes[std::size_t(node)];
      if (done[std::size_t(node)]) {
        path.pop_back();
        continue;
      }
      if (next < n.inputs.size()) {
        path.emplace_back(index.at(n.inputs[next++]), 0);
        continue;
      }
      const NodeType* type = scene.registry().find_node_type(n.type);
      std::size_t c = type && type->category == NodeCategory::Primitive && type->name != "plane" ? 1 : 0;
      for (const std::string& in : n.inputs) c += count[std::size_t(index.at(in))];
      count[std::size_t(node)] = c;
      done[std::size_t(node)] = 1;
      path.pop_back();
    }
    total += count[std::size_t(index.at(object))];
  }
  return total;
}

// The first translation of the scene: a primitive's place, moved by a hair for the re-prune.
const Node* first_translation(const Scene& scene) {
  for (const Node& node : scene.nodes)
    if (node.type == "translate") return &node;
  return nullptr;
}

struct Measured {
  ScalingRow row;
  Scene scene;
  CompiledScene compiled;
  std::unique_ptr<vk::Renderer> renderer;
};

}  // namespace

Result<std::vector<ScalingRow>> measure_scaling(vk::VulkanContext& context,
                                                const std::vector<std::pair<std::string, std::filesystem::path>>& files,
                                                int width, int height, std::uint32_t samples, int rounds,
                                                const LoadOptions& load_options, bool disk_cache) {
  std::vector<Measured> all;
  for (const auto& [group, file] : files) {
    Result<Scene> loaded = load_scene_file(file.string(), load_options);
    if (!loaded) return loaded.errors();
    Measured m;
    m.scene = std::move(loaded).value();
    m.scene.render.width = width;
    m.scene.render.height = height;
    m.scene.render.adaptive_threshold = 0;  // a sample is the same work in every pixel
    m.row.group = group;
    m.row.scene = file.stem().string();
    m.row.primitives = primitive_count(m.scene);
    const Clock::time_point start = Clock::now();
    Result<CompiledScene> compiled = compile_scene(m.scene);
    if (!compiled) return compiled.errors();
    m.row.generator_ms = ms_since(start);
    m.compiled = std::move(compiled).value();
    m.row.block_bytes = m.compiled.params.size();
    vk::RendererOptions options;
    options.disk_cache = disk_cache;
    auto renderer = vk::Renderer::create(context, m.compiled, std::uint32_t(width), std::uint32_t(height), options);
    if (!renderer) return renderer.errors();
    m.renderer = std::move(renderer).value();
    if (Status s = m.renderer->render(1); !s) return s.errors();
    m.row.first_sample_ms = ms_since(start);
    const vk::RenderStats stats = m.renderer->stats();
    m.row.glslang_ms = stats.glslang_ms;
    m.row.pipeline_ms = stats.pipeline_ms;
    m.row.first_dispatch_ms = stats.first_dispatch_ms;
    // One primitive moved: the generator again (its grids pruned again) and the block written.
    if (const Node* moved = first_translation(m.scene)) {
      Scene edited = m.scene;
      const Clock::time_point edit = Clock::now();
      if (Status s = set_parameter(edited, moved->name, "offset", moved->params[0].v + glm::dvec3(0.01, 0, 0)); !s)
        return s.errors();
      Result<ParamBlock> block = pack_parameters(edited, m.compiled);
      if (!block) return block.errors();
      if (Status s = m.renderer->update_params(*block); !s) return s.errors();
      m.row.reprune_ms = ms_since(edit);
      if (Status s = m.renderer->update_params(m.compiled.params); !s) return s.errors();
    }
    all.push_back(std::move(m));
  }
  // Side by side: each scene renders in turn, and keeps its fastest round.
  std::vector<double> best(all.size(), INFINITY);
  for (int round = 0; round < rounds; ++round)
    for (std::size_t i = 0; i < all.size(); ++i) {
      vk::Renderer& r = *all[i].renderer;
      r.reset_accumulation();
      if (Status s = r.render(samples); !s) return s.errors();
      const vk::RenderStats stats = r.stats();
      best[i] = std::min(best[i], stats.gpu_ms);
      const double pixel_samples = double(samples) * width * height;
      all[i].row.evaluations_per_sample = double(stats.counters[si::kCounterEvaluations]) / pixel_samples;
      const double rays = double(stats.counters[si::kCounterRays]);
      all[i].row.steps_per_ray = rays > 0 ? double(stats.counters[si::kCounterSteps]) / rays : 0;
    }
  std::vector<ScalingRow> rows;
  for (std::size_t i = 0; i < all.size(); ++i) {
    all[i].row.ms_per_sample = best[i] / samples;
    rows.push_back(all[i].row);
  }
  return rows;
}

void print_scaling(const std::vector<ScalingRow>& rows, int width, int height, std::uint32_t samples, int rounds) {
  std::printf("scaling with the primitive count, side by side at %dx%d (the fastest of %d alternating rounds of %u "
              "samples, adaptive sampling off; x: against the group's first scene):\n",
              width, height, rounds, samples);
  std::printf("  %-16s %10s %9s %9s %8s %8s %10s %9s %7s %9s %9s %9s %8s\n", "scene", "primitives", "gen_ms",
              "glslang", "pipe_ms", "first_ms", "1st_smp_ms", "ms/sample", "x", "reprune", "evals/smp", "steps/ray",
              "block_MB");
  const ScalingRow* base = nullptr;
  for (const ScalingRow& r : rows) {
    if (!base || base->group != r.group) base = &r;
    std::printf("  %-16s %10zu %9.1f %9.1f %8.1f %8.1f %10.1f %9.2f %6.2fx %9.1f %9.1f %9.1f %8.2f\n", r.scene.c_str(),
                r.primitives, r.generator_ms, r.glslang_ms, r.pipeline_ms, r.first_dispatch_ms, r.first_sample_ms,
                r.ms_per_sample, base->ms_per_sample > 0 ? r.ms_per_sample / base->ms_per_sample : 0, r.reprune_ms,
                r.evaluations_per_sample, r.steps_per_ray, double(r.block_bytes) / (1 << 20));
  }
}

std::string scaling_csv(const std::vector<ScalingRow>& rows, const std::string& device) {
  std::string out =
      "group,scene,primitives,generator_ms,glslang_ms,pipeline_ms,first_dispatch_ms,first_sample_ms,ms_per_sample,"
      "reprune_ms,evaluations_per_sample,steps_per_ray,block_bytes,device\n";
  char line[512];
  for (const ScalingRow& r : rows) {
    std::snprintf(line, sizeof line, "%s,%s,%zu,%.3f,%.3f,%.3f,%.3f,%.3f,%.4f,%.3f,%.2f,%.2f,%zu,\"%s\"\n",
                  r.group.c_str(), r.scene.c_str(), r.primitives, r.generator_ms, r.glslang_ms, r.pipeline_ms,
                  r.first_dispatch_ms, r.first_sample_ms, r.ms_per_sample, r.reprune_ms, r.evaluations_per_sample,
                  r.steps_per_ray, r.block_bytes, device.c_str());
    out += line;
  }
  return out;
}

}  // namespace procsdf::cli
