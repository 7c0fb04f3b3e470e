// procsdf bench: run time against error. For each scene of a suite, the truth (the converged
// image of the renderer's most accurate settings, cached by scene, size, sample count and the
// generated shader's hash, which changes with the renderer), then renders under each set of speed
// switches whose error against it is measured as samples double, and each set's bias (its own
// converged image against the truth). One CSV row per point, a summary per scene (time to an
// error threshold, bias, Msamples/s, steps per ray, field evaluations per sample, compile times),
// and an SVG plot of error against time.
#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_args.h"
#include "commands.h"
#include "load_flags.h"
#include "procsdf/file_output.h"
#include "procsdf/generator.h"
#include "procsdf/image.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/context.h"
#include "procsdf/vk/renderer.h"
#include "bench_scaling.h"
#include "svg_plot.h"

namespace procsdf::cli {
namespace {

namespace fs = std::filesystem;
namespace si = shader_interface;

struct BenchSettings {
  int width, height;
  std::uint32_t reference_samples;
  std::uint32_t max_samples;
  double threshold_relmse;  // the error whose time-to-reach the summary reports
  // Adaptive sampling where a scene sets none: each pixel asks for half the relative error the
  // image is measured at (a threshold of 0.5 sqrt(threshold_relmse)), tested from the scene's
  // adaptive_min_samples (16 by default) on.
  double adaptive_threshold() const { return 0.5 * std::sqrt(threshold_relmse); }
  // A render stops doubling its samples once its error is under the threshold, or once the next
  // doubling would take its device time past this budget (its time to the threshold is then "not
  // reached", and a gain against it a lower bound).
  double budget_seconds;
  bool disk_cache = true;   // false (--no-cache): every shader through glslang, for cold compile times
};

struct Point {
  std::uint32_t samples;
  double seconds;  // device time of all passes so far
  double rmse, relmse;  // against the truth: noise and bias
};

// The switches of issue 6 that the bench turns on and off, each a render setting: culling
// (bounds, the hierarchy, rays clipped to the scene's sphere), over-relaxed steps, the hit
// threshold that grows with the pixel's footprint, and adaptive sampling.
struct Switches {
  std::string name;
  bool culling;
  bool relaxation;
  bool footprint;
  bool adaptive;
};

// A switch that is off turns its render setting off; one that is on leaves the scene's own
// setting, and adaptive sampling, where the scene sets none, gets the bench's threshold.
void apply_switches(const Switches& config, const BenchSettings& b, Scene& scene) {
  if (!config.culling) scene.render.culling = false;
  if (!config.relaxation) scene.render.relaxation = 1;
  if (!config.footprint) scene.render.footprint_threshold = false;
  if (!config.adaptive) {
    scene.render.adaptive_threshold = 0;
  } else if (scene.render.adaptive_threshold == 0) {
    scene.render.adaptive_threshold = b.adaptive_threshold();
  }
}

struct SceneResult {
  std::string name;
  std::string switches;
  std::vector<Point> points;
  double time_to_threshold = -1;  // seconds; -1 when not reached
  double seconds_spent = 0;       // device time of the last point
  double bias_relmse = 0;         // its converged image's against the truth (bench_scene)
  double msamples_per_second = 0;
  double steps_per_ray = 0, steps_p99 = 0;
  double evaluations_per_sample = 0;
  double glslang_ms = 0, pipeline_ms = 0, first_dispatch_ms = 0;
};

double squared(double x) { return x * x; }

// The converged reference, as the mean of two independent halves (own seeds), and the variance
// of that mean, estimated per pixel and channel as (a - b)^2 / 4: var(a - b) is twice a half's
// variance, and the mean's is half a half's.
struct Reference {
  ImageRGBA32F image;
  std::vector<float> variance;  // per pixel and channel (alpha unused)
};

Reference combine_halves(const ImageRGBA32F& a, const ImageRGBA32F& b) {
  Reference r;
  r.image = a;
  r.variance.assign(a.pixels.size(), 0.0f);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    r.image.pixels[i] = 0.5f * (a.pixels[i] + b.pixels[i]);
    const float d = a.pixels[i] - b.pixels[i];
    r.variance[i] = 0.25f * d * d;
  }
  return r;
}

// RMSE over the colour channels, and relative MSE: (x - ref)^2 / (ref^2 + 0.01), averaged (the
// 0.01 keeps dark pixels from dominating, as is usual for this measure). Both are errors against
// the converged image: the reference's own variance is subtracted from each squared difference,
// as E[(x - ref)^2] = E[(x - truth)^2] + var(ref) for independent x and ref. Without it, a
// reference of 4x the measured render's samples adds a quarter to the error at its last point.
void errors(const ImageRGBA32F& image, const Reference& reference, double& rmse, double& relmse) {
  double se = 0, rel = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = double(image.pixels[i]) - double(reference.image.pixels[i]);
    const double e = d * d - double(reference.variance[i]);
    se += e;
    rel += e / (squared(reference.image.pixels[i]) + 0.01);
    ++n;
  }
  // Summed over the image the estimate is far from 0 until the error nears the reference's own.
  rmse = std::sqrt(std::max(0.0, se / double(n)));
  relmse = std::max(0.0, rel / double(n));
}

// A converged image's bias against the truth, in relMSE: E[(c - t)^2] = bias^2 + var(c) +
// var(t), each image's variance from its halves.
double bias_relmse(const Reference& converged, const Reference& truth) {
  double rel = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < truth.image.pixels.size(); ++i) {
    if (i % 4 == 3) continue;
    const double d = double(converged.image.pixels[i]) - double(truth.image.pixels[i]);
    rel += (d * d - double(converged.variance[i]) - double(truth.variance[i])) / (squared(truth.image.pixels[i]) + 0.01);
    ++n;
  }
  return n > 0 ? rel / double(n) : 0;
}

// A render whose loops the device cut short (lavapipe's loop limit, docs/RENDERING.md) measured
// less than the scene's work: say so beside its figures.
void warn_if_loop_limited(const vk::Renderer& renderer, const std::string& what) {
  if (const std::uint32_t cut = renderer.stats().counters[si::kCounterLoopLimited]; cut > 0)
    std::fprintf(stderr, "bench: warning: %s: the device's loop limit cut %u invocations' work short; its figures are not "
                 "the whole scene's\n", what.c_str(), cut);
}

// The reference as a raw float file next to the suite's cache: width, height, then RGBA floats.
bool read_cached(const fs::path& path, ImageRGBA32F& image) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  in.read(reinterpret_cast<char*>(&image.width), sizeof image.width);
  in.read(reinterpret_cast<char*>(&image.height), sizeof image.height);
  if (!in || image.width <= 0 || image.height <= 0 || image.width > 16384 || image.height > 16384) return false;
  image.pixels.resize(std::size_t(image.width) * image.height * 4);
  in.read(reinterpret_cast<char*>(image.pixels.data()), std::streamsize(image.pixels.size() * sizeof(float)));
  return bool(in);
}

void write_cached(const fs::path& path, const ImageRGBA32F& image) {
  // The cache is ours: its folder is made here. A failed write only costs a later run a render.
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  std::string bytes(sizeof image.width + sizeof image.height + image.pixels.size() * sizeof(float), '\0');
  std::memcpy(bytes.data(), &image.width, sizeof image.width);
  std::memcpy(bytes.data() + sizeof image.width, &image.height, sizeof image.height);
  std::memcpy(bytes.data() + sizeof image.width + sizeof image.height, image.pixels.data(), image.pixels.size() * sizeof(float));
  (void)write_file_atomically(path.string(), bytes, "a cached reference");
}

// Seconds at which relMSE first falls to the threshold, interpolated in log-log between points.
double time_to_reach(const std::vector<Point>& points, double threshold) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].relmse > threshold) continue;
    if (i == 0) return points[0].seconds;
    const Point& a = points[i - 1];
    const Point& b = points[i];
    const double f = (std::log(threshold) - std::log(a.relmse)) / (std::log(b.relmse) - std::log(a.relmse));
    return std::exp(std::log(a.seconds) + f * (std::log(b.seconds) - std::log(a.seconds)));
  }
  return -1;
}

// A scene of the suite at the bench's image size: what every measurement starts from.
Result<Scene> load_at_bench_size(const fs::path& file, const BenchSettings& b, const LoadOptions& load_options) {
  Result<Scene> loaded = load_scene_file(file.string(), load_options);
  if (!loaded) return loaded.errors();
  loaded->render.width = b.width;
  loaded->render.height = b.height;
  return loaded;
}

// A renderer of `scene`'s own kernel at the bench's size, on the context all the bench's
// renderers share (one context: its creation stays out of every figure).
Result<std::unique_ptr<vk::Renderer>> own_kernel_renderer(vk::VulkanContext& context, const Scene& scene,
                                                          const BenchSettings& b, const vk::RendererOptions& options) {
  Result<CompiledScene> kernel = compile_scene(scene);
  if (!kernel) return kernel.errors();
  return vk::Renderer::create(context, *kernel, b.width, b.height, options);
}

// A converged image of `scene` as its render settings stand: two halves with seeds of their own,
// drawn from `tag` (the settings), so their noise is independent of each other's, of the measured
// renders' and of the other converged images' (two images of one seed take the same paths, and
// their difference would hide their noise). Cached by the scene file, the size, the sample count,
// the tag and the kernel's source hash.
Result<Reference> render_converged(vk::VulkanContext& context, const Scene& scene, const std::string& tag,
                                   const std::string& file_text, const std::string& name, const BenchSettings& b,
                                   const fs::path& cache_dir, const vk::RendererOptions& renderer_options) {
  Result<CompiledScene> kernel = compile_scene(scene);
  if (!kernel) return kernel.errors();
  const std::string key = std::to_string(fnv1a_64(file_text + "|" + std::to_string(b.width) + "x" +
                                                  std::to_string(b.height) + "|" +
                                                  std::to_string(b.reference_samples) + "|halves of seeds drawn from the tag|" + tag + "|" +
                                                  std::to_string(kernel->source_hash)));
  ImageRGBA32F halves[2];
  std::unique_ptr<vk::Renderer> renderer;  // one kernel for both halves: only the seed differs
  for (int h = 0; h < 2; ++h) {
    const fs::path cached = cache_dir / (name + "-" + key + (h == 0 ? "-a" : "-b") + ".ref");
    if (read_cached(cached, halves[h]) && halves[h].width == b.width && halves[h].height == b.height) continue;
    Scene half = scene;
    const std::uint64_t drawn = fnv1a_64(tag + (h == 0 ? "|a" : "|b"));
    half.render.seed = scene.render.seed + 7919u + std::uint32_t(drawn % 1000003u);
    Result<ParamBlock> params = pack_parameters(half, *kernel);
    if (!params) return params.errors();
    if (!renderer) {
      auto created = vk::Renderer::create(context, *kernel, b.width, b.height, renderer_options);
      if (!created) return created.errors();
      renderer = std::move(created).value();
    }
    if (Status s = renderer->update_params(*params); !s) return s.errors();
    renderer->reset_accumulation();
    if (Status s = renderer->render(std::max(1u, b.reference_samples / 2)); !s) return s.errors();
    warn_if_loop_limited(*renderer, name + " converged " + tag);
    auto image = renderer->read_image();
    if (!image) return image.errors();
    halves[h] = std::move(image).value();
    write_cached(cached, halves[h]);
  }
  return combine_halves(halves[0], halves[1]);
}

// The truth: the converged image of the renderer's most accurate settings, a fixed hit threshold,
// plain steps and every pixel every sample. Culling stays as the scene sets it (on by default):
// it changes no pixel beyond noise (tests/test_bounds.cpp checks it on every suite scene), and
// the plain loop over a thousand objects would take hours to converge. It is checked against the
// independent CPU path tracer on every suite scene of built-in types
// (tests/test_reference_tracer.cpp), so the truth is established twice.
Scene truth_settings(Scene scene) {
  scene.render.relaxation = 1;
  scene.render.adaptive_threshold = 0;
  scene.render.footprint_threshold = false;
  return scene;
}

// One scene under each set of switches, each render measured against the same image: the truth
// (truth_settings), so a switch that makes the picture converge to another image shows it as
// error, its bias reported beside its time (bias_of, below), and a render whose bias stays above
// the threshold never reaches it.
Result<std::vector<SceneResult>> bench_scene(vk::VulkanContext& context, const fs::path& file, const BenchSettings& b,
                                             const std::vector<Switches>& configs, const fs::path& cache_dir,
                                             std::FILE* csv, const std::string& settings_text,
                                             const LoadOptions& load_options) {
  Result<Scene> loaded = load_at_bench_size(file, b, load_options);
  if (!loaded) return loaded.errors();
  const Scene scene = std::move(loaded).value();
  vk::RendererOptions renderer_options;
  renderer_options.disk_cache = b.disk_cache;
  const std::string name = file.stem().string();
  std::ifstream text(file, std::ios::binary);
  std::ostringstream file_text;
  file_text << text.rdbuf();

  Result<Reference> truth =
      render_converged(context, truth_settings(scene), "truth", file_text.str(), name, b, cache_dir, renderer_options);
  if (!truth) return truth.errors();
  const Reference& reference = *truth;
  // A configuration's bias is its converged image's error against the truth. Culling and
  // over-relaxation change no pixel beyond noise (each falls back to the exact step), so it is
  // the bias of its hit threshold and adaptive sampling: one converged image for each pair of
  // those that a configuration uses (with culling and relaxation on, which converge fastest), at
  // the truth's samples, two halves of half as many (so adaptive sampling's bias is that of a
  // render of half the truth's samples).
  std::map<std::pair<bool, bool>, double> biases;
  auto bias_of = [&](const Switches& config) -> Result<double> {
    Scene converged = scene;
    apply_switches(Switches{"", true, true, config.footprint, config.adaptive}, b, converged);
    const std::pair<bool, bool> key{converged.render.footprint_threshold, converged.render.adaptive_threshold > 0};
    if (!key.first && !key.second) return 0.0;  // the truth's own settings, culling and relaxation aside
    if (auto known = biases.find(key); known != biases.end()) return known->second;
    const std::string tag = std::string(key.first ? "footprint" : "fixed") + (key.second ? "-adaptive" : "");
    Result<Reference> image = render_converged(context, converged, tag, file_text.str(), name, b, cache_dir, renderer_options);
    if (!image) return image.errors();
    return biases[key] = bias_relmse(*image, reference);
  };

  std::vector<SceneResult> results;
  for (const Switches& config : configs) {
    Scene variant = scene;
    apply_switches(config, b, variant);
    SceneResult result;
    result.name = name;
    result.switches = config.name;
    const std::string row_settings = settings_text + " switches=" + config.name;
    Result<double> bias = bias_of(config);
    if (!bias) return bias.errors();
    result.bias_relmse = *bias;
    auto created = own_kernel_renderer(context, variant, b, renderer_options);
    if (!created) return created.errors();
    vk::Renderer& renderer = **created;
    {
      const vk::RenderStats s = renderer.stats();
      result.glslang_ms = s.glslang_ms;
      result.pipeline_ms = s.pipeline_ms;
      result.first_dispatch_ms = s.first_dispatch_ms;
    }
    // Samples double from 1: each render() adds to the accumulation, so the device time of all
    // passes so far is the time this many samples cost. The statistics are the last point's.
    std::uint32_t done = 0;
    bool more = true;
    for (std::uint32_t target = 1; target <= b.max_samples && more; target *= 2) {
      vk::RenderCallbacks callbacks;
      callbacks.samples_per_pass = target - done;
      if (Status s = renderer.render(target - done, callbacks); !s) return s.errors();
      done = target;
      auto image = renderer.read_image();
      if (!image) return image.errors();
      const vk::RenderStats s = renderer.stats();
      Point p{done, s.gpu_ms / 1000.0, 0, 0};
      errors(*image, reference, p.rmse, p.relmse);
      result.points.push_back(p);
      std::fprintf(csv, "%s,%s,%u,%.6f,%.6g,%.6g,%.6g,\"%s\",\"%s\"\n", result.name.c_str(), config.name.c_str(),
                   p.samples, p.seconds, p.rmse, p.relmse, result.bias_relmse, context.device().name.c_str(),
                   row_settings.c_str());
      more = p.relmse > b.threshold_relmse && 2 * p.seconds <= b.budget_seconds;
      if (!more || target * 2 > b.max_samples) {
        const double rays = s.counters[si::kCounterRays];
        result.steps_per_ray = rays > 0 ? s.counters[si::kCounterSteps] / rays : 0;
        // Samples taken: converged pixels skip theirs (adaptive sampling).
        const double pixel_samples =
            std::max(1.0, double(b.width) * b.height * done - double(s.counters[si::kCounterAdaptiveSkipped]));
        result.evaluations_per_sample = s.counters[si::kCounterEvaluations] / pixel_samples;
        result.msamples_per_second = pixel_samples / 1e6 / std::max(p.seconds, 1e-9);
      }
    }
    std::fflush(csv);
    warn_if_loop_limited(renderer, name + " " + config.name);
    result.time_to_threshold = time_to_reach(result.points, b.threshold_relmse);
    result.seconds_spent = result.points.back().seconds;

    // The 99th percentile of steps per camera ray, from one sample of the steps view (which
    // writes steps / max_steps in red).
    renderer.set_view(3);
    if (Status s = renderer.render(1); !s) return s.errors();
    auto steps = renderer.read_image();
    if (!steps) return steps.errors();
    std::vector<float> per_pixel;
    for (std::size_t i = 0; i < steps->pixels.size(); i += 4)
      per_pixel.push_back(steps->pixels[i] * float(scene.render.max_steps));
    std::sort(per_pixel.begin(), per_pixel.end());
    result.steps_p99 = per_pixel[std::min(per_pixel.size() - 1, std::size_t(0.99 * double(per_pixel.size())))];
    results.push_back(std::move(result));
  }
  return results;
}

// Error against time on log-log axes: a colour per scene, its switches-on run solid and its
// switches-off run dashed, and the threshold the summary's times are to.
Status write_plot(const std::vector<SceneResult>& results, const std::string& path, double threshold) {
  LogLogPlot plot;
  plot.x_label = "device seconds";
  plot.y_label = "relMSE";
  plot.threshold = threshold;
  plot.threshold_label = "threshold " + [&] {
    char text[32];
    std::snprintf(text, sizeof text, "%g", threshold);
    return std::string(text);
  }();
  plot.style_notes = {{"switches on", false}, {"switches off", true}};
  std::vector<std::string> scenes;
  for (const SceneResult& r : results) {
    if (r.switches != "on" && r.switches != "off") continue;
    auto at = std::find(scenes.begin(), scenes.end(), r.name);
    if (at == scenes.end()) at = scenes.insert(scenes.end(), r.name);
    PlotSeries series;
    series.label = r.name;
    series.colour = plot_colour(std::size_t(at - scenes.begin()));
    series.dashed = r.switches == "off";
    for (const Point& p : r.points) series.points.emplace_back(p.seconds, p.relmse);
    plot.series.push_back(std::move(series));
  }
  const std::string svg = render_svg(plot);
  if (svg.empty()) return Ok{};  // nothing to draw
  return write_file_atomically(path, svg, "the plot");
}

const SceneResult* find_result(const std::vector<SceneResult>& results, const std::string& scene,
                               const std::string& switches) {
  for (const SceneResult& r : results)
    if (r.name == scene && r.switches == switches) return &r;
  return nullptr;
}

// One line of ratios, a scene's `other` over its `on` by `ratio` (which gives false where it has
// none, and sets `bound` where the ratio is a lower bound), and their geometric mean.
template <typename Ratio>
void print_ratios(const std::vector<SceneResult>& results, const std::vector<std::string>& scenes,
                  const std::string& config, Ratio ratio) {
  double log_sum = 0;
  int n = 0;
  bool any_bound = false;
  for (const std::string& scene : scenes) {
    const SceneResult* on = find_result(results, scene, "on");
    const SceneResult* other = find_result(results, scene, config);
    double r = 0;
    bool bound = false;
    if (!on || !other || !ratio(*on, *other, r, bound)) continue;
    std::printf(" %s %s%.2fx", scene.c_str(), bound ? ">" : "", r);
    any_bound = any_bound || bound;
    log_sum += std::log(r);
    ++n;
  }
  if (n > 0) std::printf("; geometric mean %s%.2fx", any_bound ? ">" : "", std::exp(log_sum / n));
  std::printf("\n");
}

// Time to the threshold with a switch off over with everything on, per scene and as the
// geometric mean over the scenes where "on" reached it. Where the other did not (it ran out of
// samples or of its time budget), the time it spent gives a lower bound, marked ">", and the mean
// is then a lower bound too. And the 1,000-object scene's cost per sample against the 10-object
// one's.
void print_gains(const std::vector<SceneResult>& results, const std::vector<Switches>& configs) {
  std::vector<std::string> scenes;
  for (const SceneResult& r : results)
    if (std::find(scenes.begin(), scenes.end(), r.name) == scenes.end()) scenes.push_back(r.name);
  for (const Switches& c : configs) {
    if (c.name == "on") continue;
    std::printf("gain of %s (time to threshold, %s / on):", c.name == "off" ? "all switches" : c.name.c_str() + 3,
                c.name.c_str());
    print_ratios(results, scenes, c.name, [](const SceneResult& on, const SceneResult& other, double& r, bool& bound) {
      if (on.time_to_threshold <= 0) return false;
      bound = other.time_to_threshold <= 0;
      r = (bound ? other.seconds_spent : other.time_to_threshold) / on.time_to_threshold;
      return true;
    });
    std::printf("  cost per sample, %s / on:", c.name.c_str());
    print_ratios(results, scenes, c.name, [](const SceneResult& on, const SceneResult& other, double& r, bool&) {
      if (other.msamples_per_second <= 0) return false;
      r = on.msamples_per_second / other.msamples_per_second;
      return true;
    });
  }
  for (const char* switches : {"on", "off"}) {
    const SceneResult* many = find_result(results, "grid_thousand", switches);
    const SceneResult* few = find_result(results, "grid_ten", switches);
    if (many && few && many->msamples_per_second > 0)
      std::printf("cost per sample, grid_thousand / grid_ten, switches %s (in the runs above): %.2fx\n", switches,
                  few->msamples_per_second / many->msamples_per_second);
  }
}

// The fixed cost of a sample: each scene at 512x512 with its camera turned to the sky above it
// (up from where it stands, the ray's sky colour and nothing else to find), every pixel every
// sample, the fastest of three rounds of four samples. What a sample costs before any step: the
// kernel's set-up per invocation (the sampler, the scene's values, the accumulation), the
// dispatches of a sample, and on lavapipe every instruction of the kernel that no loop skips
// (docs/PERFORMANCE.md, "The fixed cost of a sample"). Beside it, in alternate rounds, the same
// view through the minimal kernel (see the floor below), whose code is small but whose rays march
// to max_distance without bounds.
struct SkyCost {
  std::string scene;
  double ms_per_sample = 0;
  double steps_per_ray = 0;
  double minimal_ms_per_sample = 0;  // 0: not measured (a scene of kFloorMaxObjects objects or more)
  double minimal_steps_per_ray = 0;
};

// A scene of kFloorMaxObjects objects or more has no minimal kernel: without culling its field
// is a loop over every object (the generator's, for 64 objects on), and a hand-written tracer of
// that many would need a hierarchy of its own: a floor of it would measure nothing but the loop
// (grid_thousand's took minutes a sample).
constexpr std::size_t kFloorMaxObjects = 64;

// The renderers of the scene's own kernel and, for a scene of fewer than kFloorMaxObjects
// objects, of its minimal kernel (null otherwise).
Result<std::array<std::unique_ptr<vk::Renderer>, 2>> own_and_minimal(vk::VulkanContext& context, const Scene& scene,
                                                                      int side, bool disk_cache) {
  vk::RendererOptions options;
  options.disk_cache = disk_cache;
  std::array<std::unique_ptr<vk::Renderer>, 2> renderers;
  const int kernels = scene.objects.size() < kFloorMaxObjects ? 2 : 1;
  for (int k = 0; k < kernels; ++k) {
    Result<CompiledScene> kernel = compile_scene(scene, GeneratorOptions{k == 0 ? KernelKind::Render : KernelKind::Minimal});
    if (!kernel) return kernel.errors();
    auto created = vk::Renderer::create(context, *kernel, side, side, options);
    if (!created) return created.errors();
    renderers[std::size_t(k)] = std::move(created).value();
  }
  return renderers;
}

// Renders `samples` with each renderer there is, in turn, for `rounds` rounds: each one's fastest
// device milliseconds and its steps per ray.
struct RoundResult {
  double best_ms[2] = {INFINITY, INFINITY};
  double steps_per_ray[2] = {0, 0};
};

Result<RoundResult> alternate_rounds(std::array<std::unique_ptr<vk::Renderer>, 2>& renderers, std::uint32_t samples,
                                     int rounds) {
  RoundResult r;
  for (int round = 0; round < rounds; ++round)
    for (std::size_t k = 0; k < 2; ++k) {
      if (!renderers[k]) continue;
      renderers[k]->reset_accumulation();
      if (Status st = renderers[k]->render(samples); !st) return st.errors();
      const vk::RenderStats stats = renderers[k]->stats();
      r.best_ms[k] = std::min(r.best_ms[k], stats.gpu_ms);
      const double rays = stats.counters[si::kCounterRays];
      r.steps_per_ray[k] = rays > 0 ? stats.counters[si::kCounterSteps] / rays : 0;
    }
  return r;
}

Result<std::vector<SkyCost>> measure_empty_sky(vk::VulkanContext& context, const std::vector<fs::path>& files,
                                               const LoadOptions& load_options, bool disk_cache) {
  std::vector<SkyCost> costs;
  const BenchSettings sky{512, 512, 0, 0, 0, 0};
  const std::uint32_t samples = 4;
  for (const fs::path& file : files) {
    Result<Scene> loaded = load_at_bench_size(file, sky, load_options);
    if (!loaded) return loaded.errors();
    Scene scene = std::move(loaded).value();
    scene.camera.target = scene.camera.position + glm::dvec3(0, 1, 0);
    scene.camera.up = glm::dvec3(0, 0, 1);
    scene.camera.aperture = 0;
    scene.render.adaptive_threshold = 0;
    auto renderers = own_and_minimal(context, scene, sky.width, disk_cache);
    if (!renderers) return renderers.errors();
    Result<RoundResult> r = alternate_rounds(*renderers, samples, 3);
    if (!r) return r.errors();
    const bool minimal = (*renderers)[1] != nullptr;
    costs.push_back({file.stem().string(), r->best_ms[0] / samples, r->steps_per_ray[0],
                     minimal ? r->best_ms[1] / samples : 0, r->steps_per_ray[1]});
  }
  return costs;
}

// The floor: each scene's own field traced by the minimal kernel (kernels/minimal_kernel.glsl:
// a plain sphere tracer, a hash for random numbers, up to 4 diffuse bounces, no culling and
// none of the renderer's sampling and accumulation rules) beside procsdf's own kernel with the
// scene's materials and its switches as set, both with up to 4 bounces and every pixel every
// sample: 512x512, the two alternating, two samples a round, three rounds, each keeping its
// fastest (a quick run: 256x256, two rounds). Paths per second are camera samples per second.
// A scene of kFloorMaxObjects objects or more has no floor.
struct FloorCost {
  std::string scene;
  double procsdf_mpaths = 0, minimal_mpaths = 0;  // minimal_mpaths 0: not measured (too many objects)
  double procsdf_steps_per_ray = 0, minimal_steps_per_ray = 0;
  std::size_t objects = 0;
};

struct FloorSettings {
  int side;  // pixels a side
  std::uint32_t samples;
  int rounds;
};

Result<std::vector<FloorCost>> measure_floor(vk::VulkanContext& context, const std::vector<fs::path>& files,
                                             const FloorSettings& f, const LoadOptions& load_options,
                                             bool disk_cache) {
  std::vector<FloorCost> costs;
  const BenchSettings size{f.side, f.side, 0, 0, 0, 0};
  const std::uint32_t samples = f.samples;
  for (const fs::path& file : files) {
    Result<Scene> loaded = load_at_bench_size(file, size, load_options);
    if (!loaded) return loaded.errors();
    Scene scene = std::move(loaded).value();
    scene.render.max_bounces = std::min(scene.render.max_bounces, 4);
    scene.render.adaptive_threshold = 0;
    auto renderers = own_and_minimal(context, scene, size.width, disk_cache);
    if (!renderers) return renderers.errors();
    Result<RoundResult> r = alternate_rounds(*renderers, samples, f.rounds);
    if (!r) return r.errors();
    const bool minimal = (*renderers)[1] != nullptr;
    const double paths = double(size.width) * size.height * samples;
    auto mpaths = [&](double ms) { return ms > 0 ? paths / (ms * 1e3) : 0; };
    costs.push_back({file.stem().string(), mpaths(r->best_ms[0]), minimal ? mpaths(r->best_ms[1]) : 0,
                     r->steps_per_ray[0], r->steps_per_ray[1], scene.objects.size()});
  }
  return costs;
}

// The 1,000-object scene's cost per sample against the 10-object one's, measured side by side:
// the two render in turn, a few samples each, for several rounds, and each keeps its fastest
// round. Their places in the main run are minutes apart, and the machine's speed drifts by as
// much as the ratio's margin over that time. Every pixel takes every sample (adaptive sampling
// off), so a sample is the same work in both.
struct PairCost {
  double on = 0, off = 0;  // grid_thousand's seconds per sample over grid_ten's; 0: not measured
};

Result<PairCost> interleaved_pair_cost(vk::VulkanContext& context, const fs::path& many_file, const fs::path& few_file,
                                       const BenchSettings& b, const LoadOptions& load_options) {
  PairCost cost;
  for (const bool on : {true, false}) {
    std::array<std::unique_ptr<vk::Renderer>, 2> renderers;
    for (std::size_t k = 0; k < 2; ++k) {
      Result<Scene> loaded = load_at_bench_size(k == 0 ? many_file : few_file, b, load_options);
      if (!loaded) return loaded.errors();
      Scene scene = std::move(loaded).value();
      apply_switches(on ? Switches{"", true, true, true, false} : Switches{"", false, false, false, false}, b, scene);
      vk::RendererOptions options;
      options.disk_cache = b.disk_cache;
      auto created = own_kernel_renderer(context, scene, b, options);
      if (!created) return created.errors();
      renderers[k] = std::move(created).value();
    }
    // The plain loop over a thousand objects takes about a second a sample at the quick size.
    const std::uint32_t samples = on ? 4 : 1;
    const int rounds = on ? 3 : 2;
    Result<RoundResult> r = alternate_rounds(renderers, samples, rounds);
    if (!r) return r.errors();
    (on ? cost.on : cost.off) = r->best_ms[1] > 0 ? r->best_ms[0] / r->best_ms[1] : 0;
  }
  return cost;
}

// The edits of a scene as the viewer makes them, measured in one process: a parameter edit, and
// one structural edit (the scene's first smooth_union made a union) taken three ways: by the
// generic program (kept warm, as the viewer keeps it), by the scene's own kernel with its SPIR-V
// from the disk cache, and by its own kernel through glslang. Each time runs from the edit to the
// end of one sample of the whole image, the least of three rounds, on a renderer that had the
// scene before the edit. The driver's compile (lavapipe: LLVM at the first dispatch) is in the
// own kernels' times; Mesa's shader cache serves it unless --no-cache turned it off.
bool mesa_cache_off() {
  const char* v = std::getenv("MESA_SHADER_CACHE_DISABLE");
  return v && (std::string(v) == "true" || std::string(v) == "1");
}

struct EditTiming {
  std::string edit;
  double ms = INFINITY;     // the edit and one sample
  double switch_ms = 0;     // the edit alone: the program switch, or the parameter write
  double glslang_ms = 0, pipeline_ms = 0, first_dispatch_ms = 0;  // of the least round
  std::size_t pipelines_built = 0;                                // in the least round
};

Result<std::vector<EditTiming>> measure_edits(vk::VulkanContext& context, const fs::path& file, const BenchSettings& b,
                                              const LoadOptions& load_options, const fs::path& cache_dir) {
  Result<Scene> loaded = load_at_bench_size(file, b, load_options);
  if (!loaded) return loaded.errors();
  const Scene before = std::move(loaded).value();
  Scene after = before;
  auto smooth = std::find_if(after.nodes.begin(), after.nodes.end(), [](const Node& n) { return n.type == "smooth_union"; });
  if (smooth == after.nodes.end())
    return make_error("the edit scene has no smooth_union node to make a union", file.string());
  smooth->type = "union";
  smooth->params.clear();
  Scene nudged = before;  // a parameter edit: the first sphere's radius, 1% larger
  auto sphere = std::find_if(nudged.nodes.begin(), nudged.nodes.end(), [](const Node& n) { return n.type == "sphere"; });
  if (sphere == nudged.nodes.end()) return make_error("the edit scene has no sphere to resize", file.string());
  sphere->params[0].v *= 1.01;
  for (const Scene* s : {&after, &nudged})
    if (Diagnostics d = validate_scene(*s); !d.empty()) return d;

  GeneratorOptions generic;
  generic.generic = true;
  Result<CompiledScene> own_before = compile_scene(before), own_after = compile_scene(after);
  Result<CompiledScene> generic_before = compile_scene(before, generic), generic_after = compile_scene(after, generic);
  for (const auto* r : {&own_before, &own_after, &generic_before, &generic_after})
    if (!*r) return r->errors();

  auto renderer_with = [&](const CompiledScene& program, bool disk_cache) -> Result<std::unique_ptr<vk::Renderer>> {
    vk::RendererOptions options;
    options.disk_cache = disk_cache;
    options.cache_dir = cache_dir.string();
    return vk::Renderer::create(context, program, b.width, b.height, options);
  };
  // One round: `edit` on `r`, then a sample of every pixel.
  auto round = [&](vk::Renderer& r, EditTiming& t, const std::function<Status()>& edit) -> Status {
    const std::size_t pipelines = r.pipelines_created();
    const auto start = std::chrono::steady_clock::now();
    if (Status s = edit(); !s) return s;
    const double switch_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    r.reset_accumulation();
    if (Status s = r.render(1); !s) return s;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (ms < t.ms) {
      const vk::RenderStats st = r.stats();
      t.ms = ms;
      t.switch_ms = switch_ms;
      t.glslang_ms = st.glslang_ms;
      t.pipeline_ms = st.pipeline_ms;
      t.first_dispatch_ms = st.first_dispatch_ms;
      t.pipelines_built = r.pipelines_created() - pipelines;
    }
    return Ok{};
  };
  constexpr int kRounds = 3;
  std::vector<EditTiming> out(4);
  out[0].edit = "parameter";
  out[1].edit = "structure, generic program";
  out[2].edit = "structure, own kernel, SPIR-V from the disk cache";
  out[3].edit = "structure, own kernel, glslang";
  {
    Result<std::unique_ptr<vk::Renderer>> r = renderer_with(*own_before, b.disk_cache);
    if (!r) return r.errors();
    for (int k = 0; k < kRounds; ++k) {
      Result<ParamBlock> block = pack_parameters(k % 2 == 0 ? nudged : before, *own_before);
      if (!block) return block.errors();
      if (Status s = round(**r, out[0], [&] { return (*r)->update_params(*block); }); !s) return s.errors();
      out[0].glslang_ms = out[0].pipeline_ms = out[0].first_dispatch_ms = 0;  // of the program, not the edit
    }
  }
  {
    Result<std::unique_ptr<vk::Renderer>> r = renderer_with(*generic_before, b.disk_cache);
    if (!r) return r.errors();
    for (int k = 0; k < kRounds; ++k) {
      if (Status s = round(**r, out[1], [&] { return (*r)->set_program(*generic_after); }); !s) return s.errors();
      if (Status s = (*r)->set_program(*generic_before); !s) return s.errors();
    }
    out[1].glslang_ms = out[1].pipeline_ms = out[1].first_dispatch_ms = 0;
  }
  // The own kernel, each round on a renderer of its own (a renderer keeps the programs it had).
  for (const bool from_disk : {true, false}) {
    EditTiming& t = out[from_disk ? 2 : 3];
    if (from_disk && !b.disk_cache) {
      t.ms = -1;  // --no-cache: not measured
      continue;
    }
    if (from_disk) {  // fills the disk cache with the edited structure's SPIR-V
      Result<std::unique_ptr<vk::Renderer>> filler = renderer_with(*own_after, true);
      if (!filler) return filler.errors();
    }
    for (int k = 0; k < kRounds; ++k) {
      Result<std::unique_ptr<vk::Renderer>> r = renderer_with(*own_before, from_disk);
      if (!r) return r.errors();
      if (Status s = round(**r, t, [&] { return (*r)->set_program(*own_after); }); !s) return s.errors();
    }
  }
  return out;
}

}  // namespace

int bench_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  const auto suite = args.take("--suite");
  const bool quick = args.flag("--quick");
  const bool each_switch = args.flag("--each-switch");  // in a quick run too: each switch off alone
  const auto csv_path = args.take("--csv");
  const auto plot_path = args.take("--plot");
  const auto device = args.take("--device");
  const bool no_cache = args.flag("--no-cache");  // no SPIR-V disk cache, no Mesa cache: cold compiles
  const bool scaling_only = args.flag("--scaling-only");  // the scaling table alone (bench_scaling.h)
  const bool fixed_cost_only = args.flag("--fixed-cost-only");  // the empty-sky costs and the floor alone
  LoadOptions load_options = take_load_flags(args);
  if (!args.error().empty() || !args.rest().empty()) {
    std::fprintf(stderr, "usage: procsdf bench [--suite DIR] [--quick [--each-switch]] [--scaling-only | --fixed-cost-only]\n"
                         "                     [--csv OUT.csv] [--plot OUT.svg] [--device D] [--no-custom-code] [--allow-custom-outside]\n");
    return 2;
  }
  // The outputs, checked before any work (and no folder is made for them).
  const std::string csv_file = csv_path.value_or("bench.csv");
  const std::string plot = plot_path.value_or((fs::path(csv_file).parent_path() / "bench.svg").string());
  {
    Status s = check_output_path(csv_file, {".csv"}, "the CSV");
    if (s) s = check_output_path(plot, {".svg"}, "the plot");
    // The suite's scenes are the inputs (linked under another name, a scene could be an output).
    std::vector<NamedPath> scenes;
    std::error_code list_error;
    for (const auto& entry : fs::recursive_directory_iterator(suite.value_or(std::string(PROCSDF_BENCH_SUITE_DIR)), list_error))
      if (entry.is_regular_file(list_error)) scenes.push_back({entry.path().string(), "a file of the bench suite"});
    if (s) s = check_outputs_apart({{csv_file, "the CSV"}, {plot, "the plot"},
                                    {(fs::path(csv_file).parent_path() / "edits.csv").string(), "the edits' CSV"},
                                    {(fs::path(csv_file).parent_path() / "scaling.csv").string(), "the scaling CSV"}},
                                   scenes);
    if (!s) {
      for (const Diagnostic& d : s.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
      return 2;
    }
  }
  const fs::path dir = suite.value_or(std::string(PROCSDF_BENCH_SUITE_DIR));
  // The built-in suite is ours: its Mandelbulb takes the custom node from samples/custom/.
  if (!suite) load_options.allow_custom_outside = true;
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().extension() == ".json" || entry.path().extension() == ".procsdf") files.push_back(entry.path());
  if (ec || files.empty()) {
    std::fprintf(stderr, "%s: no scenes (.json or .procsdf) in the bench suite\n", dir.string().c_str());
    return 1;
  }
  std::sort(files.begin(), files.end());
  // --quick skips scenes whose name starts with "full_" (the heavy ones) and renders small.
  if (quick)
    files.erase(std::remove_if(files.begin(), files.end(),
                               [](const fs::path& f) { return f.stem().string().rfind("full_", 0) == 0; }),
                files.end());
  BenchSettings b = quick ? BenchSettings{96, 64, 128, 64, 0.002, 30} : BenchSettings{256, 160, 2048, 256, 0.0005, 300};
  b.disk_cache = !no_cache;
  const std::string settings_text = std::string(quick ? "quick" : "full") + " " + std::to_string(b.width) + "x" +
                                    std::to_string(b.height) + " reference " + std::to_string(b.reference_samples);

  // Cold compile times: lavapipe's own shader cache (on by default, keyed by the shader) would
  // otherwise serve a kernel compiled in an earlier run, or for the reference, in milliseconds.
  if (no_cache) setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);
  vk::ContextOptions options;
  options.device = device.value_or("");
  auto context = vk::VulkanContext::create(options);
  if (!context) {
    for (const Diagnostic& d : context.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
    return 1;
  }
  // How the cost grows with the primitives (samples/bench/molecule/ and the grid pair), with a
  // CSV of its own beside the main one.
  auto run_scaling = [&]() -> bool {
    std::vector<std::pair<std::string, fs::path>> files;
    std::vector<std::pair<std::size_t, fs::path>> molecules;
    for (const auto& entry : fs::directory_iterator(dir / "molecule", ec)) {
      const std::string stem = entry.path().stem().string();
      if (entry.path().extension() == ".json" && stem.rfind("molecule_", 0) == 0)
        molecules.emplace_back(std::strtoul(stem.c_str() + 9, nullptr, 10), entry.path());
    }
    std::sort(molecules.begin(), molecules.end());
    for (const auto& [n, path] : molecules) files.emplace_back("molecule", path);
    for (const char* grid : {"grid_ten.json", "grid_thousand.json"})
      if (fs::exists(dir / grid)) files.emplace_back("grid", dir / grid);
    if (files.empty()) return true;
    const std::uint32_t samples = quick ? 2 : 4;
    const int rounds = 3;
    Result<std::vector<ScalingRow>> rows =
        measure_scaling(**context, files, b.width, b.height, samples, rounds, load_options, b.disk_cache);
    if (!rows) {
      for (const Diagnostic& d : rows.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
      return false;
    }
    print_scaling(*rows, b.width, b.height, samples, rounds);
    const std::string text = scaling_csv(*rows, (*context)->device().name);
    Status written = write_file_atomically((fs::path(csv_file).parent_path() / "scaling.csv").string(), text, "the scaling CSV");
    if (!written) {
      for (const Diagnostic& d : written.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
      return false;
    }
    return true;
  };
  // What a sample costs before any step, and against the minimal kernel of the same field.
  auto run_fixed_costs = [&]() -> bool {
    bool ok = true;
    {
      Result<std::vector<SkyCost>> sky = measure_empty_sky(**context, files, load_options, b.disk_cache);
      if (!sky) {
        for (const Diagnostic& d : sky.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
        ok = false;
      } else {
        std::printf("a sample of empty sky, 512x512 (the camera turned up; fastest of 3 rounds of 4 samples), ms:");
        for (const SkyCost& c : *sky) {
          std::printf(" %s %.1f (%.2f steps/ray", c.scene.c_str(), c.ms_per_sample, c.steps_per_ray);
          if (c.minimal_ms_per_sample > 0)
            std::printf("; minimal kernel %.1f, %.1f steps/ray", c.minimal_ms_per_sample, c.minimal_steps_per_ray);
          std::printf(")");
        }
        std::printf("\n");
      }
    }
    {
      const FloorSettings settings = quick ? FloorSettings{256, 2, 2} : FloorSettings{512, 2, 3};
      Result<std::vector<FloorCost>> floor = measure_floor(**context, files, settings, load_options, b.disk_cache);
      if (!floor) {
        for (const Diagnostic& d : floor.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
        ok = false;
      } else {
        std::printf("the floor, %dx%d, up to 4 bounces (the minimal kernel: the scene's field, a plain sphere tracer "
                    "and diffuse bounces; fastest of %d alternating rounds of %u samples):\n",
                    settings.side, settings.side, settings.rounds, settings.samples);
        std::printf("  %-22s %16s %16s %8s %18s %18s\n", "scene", "procsdf Mpaths/s", "minimal Mpaths/s", "ratio",
                    "procsdf steps/ray", "minimal steps/ray");
        for (const FloorCost& c : *floor) {
          if (c.minimal_mpaths > 0)
            std::printf("  %-22s %16.3f %16.3f %7.2fx %18.1f %18.1f\n", c.scene.c_str(), c.procsdf_mpaths,
                        c.minimal_mpaths, c.procsdf_mpaths / c.minimal_mpaths, c.procsdf_steps_per_ray,
                        c.minimal_steps_per_ray);
          else
            std::printf("  %-22s %16.3f %16s %8s %18.1f %18s  (%zu objects: no floor, see docs/PERFORMANCE.md)\n",
                        c.scene.c_str(), c.procsdf_mpaths, "-", "-", c.procsdf_steps_per_ray, "-", c.objects);
        }
      }
    }
    return ok;
  };
  if (scaling_only) return run_scaling() ? 0 : 1;
  if (fixed_cost_only) return run_fixed_costs() ? 0 : 1;
  // The CSV is gathered in memory and written whole at the end, through a temporary file.
  char* csv_bytes = nullptr;
  std::size_t csv_size = 0;
  std::FILE* csv = open_memstream(&csv_bytes, &csv_size);
  if (!csv) {
    std::fprintf(stderr, "procsdf bench: cannot buffer the CSV: %s\n", std::strerror(errno));
    return 1;
  }
  std::fprintf(csv, "scene,switches,samples,seconds,rmse,relmse,bias_relmse,device,settings\n");
  const fs::path cache_dir = fs::path(csv_file).parent_path() / "bench-cache";
  // Every switch on and every switch off in each run; a full run (or --each-switch) also turns
  // each off alone, for each switch's own gain.
  std::vector<Switches> configs = {{"on", true, true, true, true}, {"off", false, false, false, false}};
  if (!quick || each_switch) {
    configs.push_back({"no_culling", false, true, true, true});
    configs.push_back({"no_relaxation", true, false, true, true});
    configs.push_back({"no_footprint", true, true, false, true});
    configs.push_back({"no_adaptive", true, true, true, false});
  }
  std::vector<SceneResult> results;
  int failures = 0;
  for (const fs::path& f : files) {
    const auto start = std::chrono::steady_clock::now();
    Result<std::vector<SceneResult>> r = bench_scene(**context, f, b, configs,
                                                     cache_dir.empty() ? fs::path("bench-cache") : cache_dir, csv,
                                                     settings_text, load_options);
    if (!r) {
      for (const Diagnostic& d : r.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
      ++failures;
      continue;
    }
    std::fprintf(stderr, "bench: %s done in %.1f s\n", f.stem().string().c_str(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    for (SceneResult& one : *r) results.push_back(std::move(one));
  }
  std::fclose(csv);
  {
    Status written = write_file_atomically(csv_file, std::string_view(csv_bytes, csv_size), "the CSV");
    std::free(csv_bytes);
    if (!written) {
      for (const Diagnostic& d : written.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
      return 1;
    }
  }

  std::printf("device: %s; %s; threshold relMSE %g\n", (*context)->device().name.c_str(), settings_text.c_str(),
              b.threshold_relmse);
  std::printf("%-22s %-14s %12s %10s %10s %10s %9s %12s %10s %10s %10s\n", "scene", "switches", "t_thresh_s",
              "bias", "Msamples/s", "steps/ray", "p99_steps", "evals/sample", "glslang_ms", "pipe_ms", "first_ms");
  for (const SceneResult& r : results) {
    char t[32];
    if (r.time_to_threshold >= 0) std::snprintf(t, sizeof t, "%.3f", r.time_to_threshold);
    else std::snprintf(t, sizeof t, ">%.3f", r.seconds_spent);  // not reached in this time
    std::printf("%-22s %-14s %12s %10.2g %10.3f %10.1f %9.0f %12.1f %10.1f %10.1f %10.1f\n", r.name.c_str(),
                r.switches.c_str(), t, r.bias_relmse, r.msamples_per_second, r.steps_per_ray, r.steps_p99,
                r.evaluations_per_sample, r.glslang_ms, r.pipeline_ms, r.first_dispatch_ms);
  }
  std::printf("(t_thresh_s: to relMSE %g against the truth, the converged image of a fixed threshold, plain steps and "
              "every pixel every sample; \">T\": not reached in the T seconds it ran; it stops at %u samples or before "
              "passing %g s. bias: the relMSE of its converged image against the truth, noise taken out)\n",
              b.threshold_relmse, b.max_samples, b.budget_seconds);
  print_gains(results, configs);
  {
    const fs::path many = dir / "grid_thousand.json", few = dir / "grid_ten.json";
    if (fs::exists(many) && fs::exists(few)) {
      Result<PairCost> pair = interleaved_pair_cost(**context, many, few, b, load_options);
      if (!pair) {
        for (const Diagnostic& d : pair.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
        ++failures;
      } else {
        std::printf("cost per sample, grid_thousand / grid_ten, side by side (fastest of alternating rounds, "
                    "adaptive sampling off): switches on %.2fx, off %.2fx\n",
                    pair->on, pair->off);
      }
    }
  }
  if (!run_scaling()) ++failures;
  if (!run_fixed_costs()) ++failures;
  {
    // The edits of the 20-node graph (edit/ of the suite), with a CSV of their own beside the main one.
    const fs::path edit_file = dir / "edit" / "twenty_nodes.json";
    if (fs::exists(edit_file)) {
      Result<std::vector<EditTiming>> edits =
          measure_edits(**context, edit_file, b, load_options, cache_dir.empty() ? fs::path("bench-cache") : cache_dir);
      if (!edits) {
        for (const Diagnostic& d : edits.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
        ++failures;
      } else {
        const fs::path edits_csv = fs::path(csv_file).parent_path() / "edits.csv";
        char* edits_bytes = nullptr;
        std::size_t edits_size = 0;
        std::FILE* f = open_memstream(&edits_bytes, &edits_size);
        if (f) std::fprintf(f, "scene,edit,ms,switch_ms,glslang_ms,pipeline_ms,first_dispatch_ms,pipelines_built,device\n");
        std::printf("edits of %s, from the edit to the end of one sample of %dx%d (least of 3 rounds%s):\n",
                    edit_file.stem().string().c_str(), b.width, b.height,
                    no_cache ? "; no SPIR-V disk cache, no Mesa cache"
                    : mesa_cache_off() ? "; Mesa's shader cache off (MESA_SHADER_CACHE_DISABLE)"
                                       : "; Mesa's shader cache on");
        for (const EditTiming& t : *edits) {
          if (t.ms < 0) {
            std::printf("  %-50s not measured (--no-cache)\n", t.edit.c_str());
            continue;
          }
          std::printf("  %-50s %8.1f ms, the switch %.1f of it (glslang %.1f, pipeline %.1f, first dispatch %.1f; "
                      "%zu pipelines built)\n",
                      t.edit.c_str(), t.ms, t.switch_ms, t.glslang_ms, t.pipeline_ms, t.first_dispatch_ms, t.pipelines_built);
          if (f)
            std::fprintf(f, "%s,\"%s\",%.3f,%.3f,%.3f,%.3f,%.3f,%zu,\"%s\"\n", edit_file.stem().string().c_str(),
                         t.edit.c_str(), t.ms, t.switch_ms, t.glslang_ms, t.pipeline_ms, t.first_dispatch_ms,
                         t.pipelines_built, (*context)->device().name.c_str());
        }
        if (f) {
          std::fclose(f);
          Status written = write_file_atomically(edits_csv.string(), std::string_view(edits_bytes, edits_size), "the edits' CSV");
          std::free(edits_bytes);
          if (!written) {
            for (const Diagnostic& d : written.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
            ++failures;
          }
        }
      }
    }
  }
  if (Status written = write_plot(results, plot.empty() ? "bench.svg" : plot, b.threshold_relmse); !written) {
    for (const Diagnostic& d : written.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
    ++failures;
  }
  std::printf("CSV: %s; plot: %s\n", csv_file.c_str(), plot.c_str());
  return failures == 0 ? 0 : 1;
}

}  // namespace procsdf::cli
