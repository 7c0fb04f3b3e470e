// procsdf render / devices / nodes: load a scene, generate its shader, render it progressively on
// a Vulkan device and write the image, with a progress line on a terminal. Ctrl-C (or SIGTERM)
// stops the render after the current submission and still writes the image so far, exiting 130
// (143); a second Ctrl-C a second later ends it at once (interrupt.h).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "cli_args.h"
#include "commands.h"
#include "interrupt.h"
#include "load_flags.h"
#include "procsdf/file_output.h"
#include "procsdf/generator.h"
#include "procsdf/image.h"
#include "procsdf/node_table.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/context.h"
#include "procsdf/vk/renderer.h"
#include "render_split.h"

namespace procsdf::cli {
namespace {

// The debug views of --view, in the kernel's order (Renderer::set_view).
constexpr const char* kViews[] = {"beauty", "normals", "depth", "steps", "albedo"};

void print_errors(const Diagnostics& errors) {
  for (const Diagnostic& d : errors) std::fprintf(stderr, "%s\n", d.format().c_str());
}

[[noreturn]] void interrupted_before_first_sample() {
  std::fprintf(stderr, "interrupted before the first sample; nothing written\n");
  std::fflush(stderr);
  die_of_interrupt();
}

// `work`'s result, computed on a thread of its own (run_until_interrupted), or, when Ctrl-C comes
// first, the end of the command: nothing has been written yet, so nothing is.
template <class Work>
auto unless_interrupted(Work work) {
  std::optional<decltype(work())> out;
  if (!run_until_interrupted([&] { out.emplace(work()); })) interrupted_before_first_sample();
  return std::move(*out);
}

std::string format_seconds(double s) {
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.1f s", s);
  else std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
  return buf;
}

bool unknown_arguments(const Args& args, std::size_t positionals) {
  if (!args.error().empty()) {
    std::fprintf(stderr, "procsdf: %s\n", args.error().c_str());
    return true;
  }
  if (args.rest().size() > positionals) {
    std::fprintf(stderr, "procsdf: unexpected argument '%s'\n", args.rest()[positionals].c_str());
    return true;
  }
  return false;
}

}  // namespace

int render_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  const auto out_path = args.take("--output", "-o");
  const auto width = args.take_int<int>("--width", 1, 16384);
  const auto height = args.take_int<int>("--height", 1, 16384);
  const auto samples = args.take_int<int>("--samples", 1, 1 << 24);
  const auto seed = args.take_int<std::uint32_t>("--seed", 0, 0xffffffffu);
  const auto device = args.take("--device");
  const auto dump = args.take("--dump-shader");
  const bool validation = args.flag("--validation");
  const bool quiet = args.flag("--quiet");
  const bool timings = args.flag("--timings");
  const bool no_cache = args.flag("--no-cache");           // no SPIR-V disk cache
  const bool generic = args.flag("--generic");             // the generic program (generator.h)
  const bool no_sky_pass = args.flag("--no-sky-pass");     // the path tracer takes every pixel
  const bool progress_lines = args.flag("--progress");     // progress even when not on a terminal
  const bool accept_loop_limit = args.flag("--accept-loop-limit");  // exit 0 though loops were cut short
  const auto view_name = args.take("--view");
  const auto exposure = args.take("--exposure");
  const auto tonemap = args.take("--tonemap");
  const LoadOptions load_options = take_load_flags(args);  // --no-custom-code, --allow-custom-outside
  Result<SplitFlags> split = take_split_flags(args);  // --crop, --tile, --frames, --animate
  if (!split) {
    std::fprintf(stderr, "procsdf render: %s\n", split.errors().front().message.c_str());
    return 2;
  }
  if (unknown_arguments(args, 1)) return 2;
  if (args.rest().empty()) {
    std::fprintf(stderr, "procsdf render: missing the scene file\nusage: procsdf render SCENE -o OUT.png [options]\n");
    return 2;
  }
  if (!out_path && !dump) {
    std::fprintf(stderr, "procsdf render: missing -o OUT.png (or --dump-shader PATH)\n");
    return 2;
  }

  std::uint32_t view = 0;
  if (view_name) {
    auto found = std::find(std::begin(kViews), std::end(kViews), *view_name);
    if (found == std::end(kViews)) {
      std::fprintf(stderr, "procsdf render: unknown view '%s'; expected beauty, normals, depth, steps or albedo\n",
                   view_name->c_str());
      return 2;
    }
    view = std::uint32_t(found - std::begin(kViews));
  }
  if (tonemap && *tonemap != "clamp" && *tonemap != "filmic") {
    std::fprintf(stderr, "procsdf render: --tonemap expects clamp or filmic, got '%s'\n", tonemap->c_str());
    return 2;
  }
  double exposure_stops = 0;
  if (exposure) {
    char* end = nullptr;
    exposure_stops = std::strtod(exposure->c_str(), &end);
    if (end == exposure->c_str() || *end != '\0' || !std::isfinite(exposure_stops) || std::abs(exposure_stops) > 64) {
      std::fprintf(stderr, "procsdf render: --exposure expects stops in [-64, 64], got '%s'\n", exposure->c_str());
      return 2;
    }
  }

  // The outputs, checked before any work: a known image format, folders that exist and take
  // files; then, once the scene is read, that none of them is one of its files.
  std::vector<NamedPath> outputs;
  if (out_path) {
    for (int frame = split->render_first; frame <= split->render_last; ++frame) {
      const std::string image = split->frames ? frame_path(*out_path, frame) : *out_path;
      outputs.push_back({image, split->frames ? "frame " + std::to_string(frame) + "'s image" : "the image"});
      if (split->is_part()) outputs.push_back({part_sidecar_path(image), "the part's sidecar"});
    }
    if (Status s = check_output_path(outputs.front().path, image_extensions(), "the image"); !s) {
      print_errors(s.errors());
      return 2;
    }
  }
  if (dump) {
    outputs.push_back({*dump, "the shader (--dump-shader)"});
    if (Status s = check_output_path(*dump, {}, "the shader (--dump-shader)"); !s) {
      print_errors(s.errors());
      return 2;
    }
  }

  // From here on, Ctrl-C means "stop and write what there is". Loading, generating and compiling
  // run on a thread of their own, so an interrupt ends the command within a moment even inside
  // a pipeline compile that takes a minute; it writes nothing then, as there is nothing yet.
  install_interrupt_handlers();
  Result<Scene> loaded = unless_interrupted([&] { return load_scene_file(args.rest()[0], load_options); });
  if (!loaded) {
    print_errors(loaded.errors());
    return 1;
  }
  Scene scene = std::move(loaded).value();
  print_errors(scene.warnings);  // what an import had to change (a clamped IOR, ...)
  if (Status apart = check_outputs_apart(outputs, scene_input_files(scene)); !apart) {
    print_errors(apart.errors());
    return 2;
  }
  if (width) scene.render.width = *width;
  if (height) scene.render.height = *height;
  if (samples) scene.render.samples = *samples;
  if (seed) scene.render.seed = *seed;
  if (exposure) scene.render.exposure = exposure_stops;
  if (tonemap) scene.render.tonemap = *tonemap;

  const auto generate_start = std::chrono::steady_clock::now();
  GeneratorOptions generator_options;
  generator_options.generic = generic;
  Result<CompiledScene> compiled = unless_interrupted([&] { return compile_scene(scene, generator_options); });
  const double generator_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - generate_start).count();
  if (!compiled) {
    print_errors(compiled.errors());
    return 1;
  }
  if (dump) {
    WritingFiles writing;
    if (Status s = write_file_atomically(*dump, compiled->source, "the shader"); !s) {
      print_errors(s.errors());
      return 1;
    }
    if (!out_path) return 0;
  }

  // The embedding API's renderer (procsdf/procsdf.h): the same path a program embedding procsdf takes.
  Result<PixelRect> part = part_rect(*split, scene.render.width, scene.render.height);
  if (!part) {
    print_errors(part.errors());
    return 2;
  }
  RendererOptions options;
  options.device = device.value_or("");
  options.validation = validation;
  if (split->tile_size) options.tile_size = *split->tile_size;
  options.crop = *part;
  options.disk_cache = !no_cache;
  options.sky_pass = !no_sky_pass;
  options.generic = generic;
  options.view = view;
  Result<Renderer> api =
      unless_interrupted([&] { return Renderer::create(scene, std::move(compiled).value(), options); });
  if (!api) {
    print_errors(api.errors());
    return 1;
  }
  vk::Renderer* renderer = &api->backend();
  vk::VulkanContext* context = &api->context();
  auto print_warnings = [&] {
    for (const std::string& w : renderer->take_warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
  };
  print_warnings();
  if (interrupt_signal() != 0) interrupted_before_first_sample();

  const bool on_terminal = isatty(fileno(stderr));
  const bool show_progress = !quiet && (on_terminal || progress_lines);
  std::chrono::steady_clock::time_point start;
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  vk::RenderCallbacks callbacks;
  callbacks.progress = [&](std::uint32_t done, std::uint32_t total) {
    if (!show_progress) return;
    const double t = elapsed();
    const double left = done > 0 ? t * (double(total) - done) / done : 0;
    // On a terminal one line rewritten in place; elsewhere (a log, a pipe) one line a pass.
    std::fprintf(stderr, "%s%u/%u samples, %s elapsed, %s left%s", on_terminal ? "\r" : "", done, total,
                 format_seconds(t).c_str(), format_seconds(left).c_str(), on_terminal ? "   " : "\n");
    std::fflush(stderr);
  };
  callbacks.cancelled = [] { return interrupt_signal() != 0; };
  // One frame, or each of --frames A:B with its --animate values; the output path of a frame
  // gets its number (frame_path). A part also gets its placement sidecar for `procsdf merge`.
  std::string written;
  double seconds = 0;
  for (int frame = split->render_first; frame <= split->render_last; ++frame) {
    if (Status s = apply_tracks(*api, split->tracks, frame, split->first_frame, split->last_frame); !s) {
      print_errors(s.errors());
      return 1;
    }
    start = std::chrono::steady_clock::now();
    Status rendered = api->render(std::uint32_t(scene.render.samples), callbacks);
    if (show_progress && on_terminal) std::fprintf(stderr, "\n");
    if (!rendered) {
      print_errors(rendered.errors());
      return 1;
    }
    seconds = elapsed();
    written = split->frames ? frame_path(*out_path, frame) : *out_path;
    // samples_done counts whole passes; the tiles a cut pass finished hold one pass more.
    const std::uint32_t done = renderer->samples_done();
    const std::uint32_t total = std::uint32_t(scene.render.samples);
    const bool interrupted = interrupt_signal() != 0;
    if (interrupted && done == 0) interrupted_before_first_sample();
    std::vector<PngText> text;
    if (interrupted)
      text.push_back({"procsdf samples", std::to_string(done) + " of " + std::to_string(total) + " (interrupted)"});
    {
      WritingFiles writing;  // a later signal waits until the image and its sidecar are whole
      Status saved = api->save(written, text);
      if (saved && split->is_part()) {
        PartPlacement placement;
        placement.image_width = scene.render.width;
        placement.image_height = scene.render.height;
        placement.rect = *part;
        placement.scene_hash = scene_hash(api->scene());  // with this frame's --animate values
        placement.seed = std::uint32_t(scene.render.seed);
        placement.samples = total;
        placement.samples_done = done;
        placement.frame = split->frames ? frame : -1;
        placement.exposure = api->scene().render.exposure;
        placement.tonemap = api->scene().render.tonemap;
        placement.view = kViews[view];
        placement.device = context->device().name;
        placement.tile_index = split->tile_index;
        placement.tile_count = split->tile_count;
        saved = write_part_sidecar(written, placement);
      }
      if (!saved) {
        print_errors(saved.errors());
        return 1;
      }
    }
    if (interrupted) {
      std::fprintf(stderr, "interrupted after %u of %u samples, wrote %s\n", done, total, written.c_str());
      print_warnings();
      return interrupted_exit_status();
    }
    if (split->frames && frame != split->render_last && !quiet)
      std::fprintf(stderr, "%s: %u samples in %.2f s\n", written.c_str(), renderer->samples_done(), seconds);
  }
  const vk::RenderStats stats = renderer->stats();
  const double msamples = double(renderer->width()) * renderer->height() * stats.samples_done / 1e6;
  if (!quiet)  // --quiet: only warnings and errors
    std::fprintf(stderr, "%s: %dx%d, %u samples in %.2f s (%.2f Msamples/s) on %s\n",
                 written.c_str(), renderer->width(), renderer->height(), stats.samples_done,
                 seconds, msamples / seconds, context->device().name.c_str());
  print_warnings();
  if (timings) {
    std::fprintf(stderr,
                 "timings: generator %.1f ms, glslang %.1f ms (SPIR-V from %s), pipeline %.1f ms, "
                 "first dispatch %.1f ms, device %.1f ms (%u samples, %llu dispatches of at most %llu "
                 "pixel-samples, longest %.1f ms), %u rays, %.1f steps per ray, %u out of steps, %u cut "
                 "by max_bounces, %u pixel-samples skipped as converged\n",
                 generator_ms, stats.glslang_ms, vk::spirv_origin_name(stats.spirv_origin), stats.pipeline_ms,
                 stats.first_dispatch_ms, stats.gpu_ms, stats.samples_done,
                 static_cast<unsigned long long>(stats.dispatches),
                 static_cast<unsigned long long>(stats.max_dispatch_samples), stats.max_dispatch_ms,
                 stats.counters[shader_interface::kCounterRays],
                 stats.counters[shader_interface::kCounterRays]
                     ? double(stats.counters[shader_interface::kCounterSteps]) /
                           stats.counters[shader_interface::kCounterRays]
                     : 0.0,
                 stats.counters[shader_interface::kCounterStepsExhausted],
                 stats.counters[shader_interface::kCounterBouncesExhausted],
                 stats.counters[shader_interface::kCounterAdaptiveSkipped]);
  }
  // Any invocation cut short computed its pixel's samples wrong (a march stopped early is sky or a
  // hole), so the render failed unless the user accepts that; the image is written either way.
  const auto loop_limited = stats.counters[shader_interface::kCounterLoopLimited];
  if (loop_limited > 0)
    std::fprintf(stderr,
                 "%s: the device's loop limit cut %u invocations' work short: their pixels' samples are wrong "
                 "(holes, sky, missing samples; docs/RENDERING.md, \"lavapipe's loop limit\")%s\n",
                 accept_loop_limit ? "warning" : "error", loop_limited,
                 accept_loop_limit ? "" : "; the image is written, but the render failed (--accept-loop-limit accepts it)");
  if (const auto nan = stats.counters[shader_interface::kCounterNanDropped]; nan > 0)
    std::fprintf(stderr, "warning: %u samples were NaN or infinite and were dropped\n", nan);
  if (context->validation_error_count() > 0) {
    for (const std::string& e : context->validation_errors()) std::fprintf(stderr, "validation: %s\n", e.c_str());
    return 1;
  }
  return loop_limited > 0 && !accept_loop_limit ? 1 : 0;
}

int devices_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  if (unknown_arguments(args, 0)) return 2;
  auto devices = vk::list_vulkan_devices();
  if (!devices) {
    print_errors(devices.errors());
    return 1;
  }
  for (const vk::DeviceInfo& d : *devices)
    std::printf("%u: %s (%s, %s)\n", d.index, d.name.c_str(), d.type.c_str(), d.driver.c_str());
  auto context = vk::VulkanContext::create({});
  if (context) std::printf("default: %u (%s)\n", (*context)->device().index, (*context)->device().name.c_str());
  return 0;
}

int nodes_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  if (unknown_arguments(args, 0)) return 2;
  auto param_text = [](const ParamSpec& p) {
    char buf[160];
    switch (p.kind) {
      case ParamKind::Float: std::snprintf(buf, sizeof buf, "%s = %g", p.name.c_str(), p.default_value.x); break;
      case ParamKind::Vec3:
        std::snprintf(buf, sizeof buf, "%s = [%g, %g, %g]", p.name.c_str(), p.default_value.x,
                      p.default_value.y, p.default_value.z);
        break;
      case ParamKind::Name: std::snprintf(buf, sizeof buf, "%s (a name)", p.name.c_str()); break;
    }
    return std::string(buf);
  };
  // The whole of docs/NODES.md, so `procsdf nodes > docs/NODES.md` regenerates it exactly.
  std::printf(
      "# Built-in node types and materials\n\n"
      "Generated from the node table by `procsdf nodes > docs/NODES.md`; a test fails when it is out of date.\n"
      "The scene file format is described in [SCENE_FORMAT.md](SCENE_FORMAT.md) (the project contract); angles are "
      "in degrees, colours linear RGB.\n\n");
  std::printf("| node type | category | inputs | parameters (default) | description |\n|---|---|---|---|---|\n");
  for (const NodeType& t : node_types()) {
    std::string params;
    for (const ParamSpec& p : t.params) params += (params.empty() ? "" : "; ") + param_text(p) + " (" + p.doc + ")";
    const std::string inputs = t.max_inputs == 0 ? "-"
                               : t.max_inputs < 0 ? std::to_string(t.min_inputs) + "+"
                                                  : std::to_string(t.max_inputs);
    std::printf("| %s | %s | %s | %s | %s |\n", t.name.c_str(), category_name(t.category), inputs.c_str(),
                params.empty() ? "-" : params.c_str(), t.doc.c_str());
  }
  std::printf("\n| material | parameters (default) | description |\n|---|---|---|\n");
  for (const MaterialType& m : material_types()) {
    std::string params;
    for (const ParamSpec& p : m.params) params += (params.empty() ? "" : "; ") + param_text(p) + " (" + p.doc + ")";
    std::printf("| %s | %s | %s |\n", m.name.c_str(), params.c_str(), m.doc.c_str());
  }
  return 0;
}

}  // namespace procsdf::cli
