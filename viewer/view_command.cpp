// procsdf view: a window that converges while the scene file is edited. It adds a swapchain
// (vk::Presenter), input and file watching to the API's LiveSession (procsdf/procsdf.h), which
// holds the live edit: camera moves and parameter edits are parameter-buffer writes; structural
// edits show at once in the generic program, or keep the old image, while the scene's own kernel
// compiles on a worker thread. Each frame renders as many samples (or tiles of a pass) as fit a
// frame budget, then presents. Every event is logged on stderr ("view: ...") so tests can follow.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include "cli_args.h"
#include "commands.h"
#include "load_flags.h"
#include "orbit_camera.h"
#include "procsdf/generator.h"
#include "procsdf/image.h"
#include "procsdf/procsdf.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/context.h"
#include "procsdf/vk/presenter.h"
#include "procsdf/vk/renderer.h"
#include "scene_watcher.h"

namespace procsdf::cli {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kFrameBudgetMs = 50;     // render + present per frame: keeps the window responsive
constexpr double kPollIntervalMs = 100;   // scene file mtime polling
constexpr double kTitleIntervalMs = 250;  // title updates (X round trips) at most this often
constexpr std::uint32_t kViewCount = 5;   // debug views 0 (beauty) .. 4
// Their names, in the kernel's order (Renderer::set_view), as the title shows them.
constexpr const char* kViewNames[kViewCount] = {"beauty", "normals", "depth", "steps", "albedo"};
constexpr double kExposureStep = 0.5;     // stops per key press

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

void log_line(const std::string& text) {
  std::fprintf(stderr, "view: %s\n", text.c_str());
  std::fflush(stderr);
}

// What the window system asked for since the last frame; filled by GLFW's callbacks.
struct InputState {
  bool left_down = false, pan_down = false;
  double last_x = 0, last_y = 0;
  double orbit_dx = 0, orbit_dy = 0, pan_dx = 0, pan_dy = 0, zoom = 0;  // pixels / wheel steps
  bool resized = false;
  int width = 0, height = 0;
  bool refresh = false;
  // Keys, as counts since the last frame.
  int save = 0, reset = 0, cycle_view = 0, exposure_steps = 0, pause = 0, print_camera = 0;
  bool quit = false;
};

void on_key(GLFWwindow* window, int key, int /*scancode*/, int action, int mods) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  auto* in = static_cast<InputState*>(glfwGetWindowUserPointer(window));
  switch (key) {
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: in->quit = true; break;
    case GLFW_KEY_S: ++in->save; break;
    case GLFW_KEY_R: ++in->reset; break;
    case GLFW_KEY_V: ++in->cycle_view; break;
    case GLFW_KEY_SPACE:
    case GLFW_KEY_P: ++in->pause; break;
    case GLFW_KEY_C: ++in->print_camera; break;
    case GLFW_KEY_KP_ADD:
    case GLFW_KEY_EQUAL: ++in->exposure_steps; break;  // '+' is shift+'=' on most layouts
    case GLFW_KEY_KP_SUBTRACT:
    case GLFW_KEY_MINUS: --in->exposure_steps; break;
    default: break;
  }
  (void)mods;
}

void on_mouse_button(GLFWwindow* window, int button, int action, int /*mods*/) {
  auto* in = static_cast<InputState*>(glfwGetWindowUserPointer(window));
  const bool down = action == GLFW_PRESS;
  if (button == GLFW_MOUSE_BUTTON_LEFT) in->left_down = down;
  if (button == GLFW_MOUSE_BUTTON_RIGHT || button == GLFW_MOUSE_BUTTON_MIDDLE) in->pan_down = down;
  glfwGetCursorPos(window, &in->last_x, &in->last_y);
}

void on_cursor(GLFWwindow* window, double x, double y) {
  auto* in = static_cast<InputState*>(glfwGetWindowUserPointer(window));
  const double dx = x - in->last_x, dy = y - in->last_y;
  in->last_x = x;
  in->last_y = y;
  if (in->left_down) {
    in->orbit_dx += dx;
    in->orbit_dy += dy;
  } else if (in->pan_down) {
    in->pan_dx += dx;
    in->pan_dy += dy;
  }
}

void on_scroll(GLFWwindow* window, double /*x*/, double y) {
  static_cast<InputState*>(glfwGetWindowUserPointer(window))->zoom += y;
}

void on_framebuffer_size(GLFWwindow* window, int width, int height) {
  auto* in = static_cast<InputState*>(glfwGetWindowUserPointer(window));
  in->resized = true;
  in->width = width;
  in->height = height;
}

void on_refresh(GLFWwindow* window) {
  static_cast<InputState*>(glfwGetWindowUserPointer(window))->refresh = true;
}

// SIGINT/SIGTERM end the loop like Q does, so the Vulkan objects are destroyed in order and the
// validation summary still runs (tests stop the viewer this way).
volatile std::sig_atomic_t stop_requested = 0;
void on_stop_signal(int) { stop_requested = 1; }

void on_glfw_error(int code, const char* text) {
  std::fprintf(stderr, "procsdf view: GLFW error 0x%x: %s\n", code, text);
}

// glfwInit/glfwTerminate and the window, so every exit path tears them down after the Vulkan
// objects (declared later, destroyed first) that use the window's surface.
struct GlfwSession {
  bool initialised = false;
  GLFWwindow* window = nullptr;
  ~GlfwSession() {
    if (window != nullptr) glfwDestroyWindow(window);
    if (initialised) glfwTerminate();
  }
};

OutputSettings output_settings(const Scene& scene, double exposure_offset) {
  OutputSettings out;
  out.exposure = scene.render.exposure + exposure_offset;
  out.tonemap = scene.render.tonemap == "filmic" ? ToneMap::Filmic : ToneMap::Clamp;
  return out;
}

void report(const Diagnostics& errors, std::string& title_error) {
  for (const Diagnostic& d : errors) log_line("error: " + d.format());
  title_error = errors.empty() ? "error" : errors.front().format();
}

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

// Each frame's share of work, adapted to the frame budget: samples per pixel, and tiles of the pass.
struct FrameShare {
  std::uint32_t samples = 1;
  std::uint32_t tiles = 4;

  // Another program costs another time per sample: the share starts small again.
  void restart() {
    samples = 1;
    tiles = 1;
  }

  // Work in tile-samples: when a whole pass fits the budget, the frame takes several samples of
  // every tile; when not (lavapipe at 640x480), one sample of as many tiles as fit. Measured on
  // this frame and, to damp noise on a shared machine, grown at most 2x.
  void adapt(const vk::TileProgress& step, std::uint32_t tile_count, double present_ms) {
    const double units = double(step.tiles) * step.samples;
    const double total = tile_count;
    const double budget = std::max(kFrameBudgetMs - present_ms, kFrameBudgetMs / 5);
    const double capacity = step.ms > 0 ? budget * units / step.ms : 2 * units;
    if (capacity >= total) {
      tiles = tile_count;
      samples = static_cast<std::uint32_t>(std::clamp(std::floor(capacity / total), 1.0, 2.0 * samples));
    } else {
      samples = 1;
      tiles = static_cast<std::uint32_t>(std::clamp(std::floor(capacity), 1.0, 2.0 * std::max(tiles, 1u)));
    }
  }
};

// A scene file loaded and generated (its own kernel), or the errors that stopped it.
struct LoadedScene {
  Scene scene;
  CompiledScene compiled;
  Diagnostics errors;
  bool ok() const { return errors.empty(); }
};

LoadedScene load_and_generate(const std::string& path, const LoadOptions& options) {
  LoadedScene out;
  Result<Scene> loaded = load_scene_file(path, options);
  if (!loaded) {
    out.errors = loaded.errors();
    return out;
  }
  Result<CompiledScene> compiled = compile_scene(*loaded);
  if (!compiled) {
    out.errors = compiled.errors();
    return out;
  }
  out.scene = std::move(loaded).value();
  out.compiled = std::move(compiled).value();
  return out;
}

// The window of a scene that does not load yet, and how often it is tried again: the file by its
// modification time, and on a timer too, since a custom file the broken scene names is unknown.
constexpr int kWaitingWidth = 640, kWaitingHeight = 480;
constexpr double kRetryMs = 500;

// Waits with the window open until the scene loads and generates, logging each new error as the
// viewer logs errors after an edit (and the first in the title); nothing when the window is closed,
// Q or Esc is pressed, or a signal asks to stop.
std::optional<LoadedScene> wait_for_a_good_scene(GLFWwindow* window, const std::string& scene_path,
                                                 const LoadOptions& options, LoadedScene broken) {
  const std::string base_title = "procsdf view - " + std::filesystem::path(scene_path).filename().string();
  std::string title_error;
  auto show = [&](const Diagnostics& errors) {
    report(errors, title_error);
    const std::string title = base_title + " - ERROR " + first_line(title_error) + " - waiting for the fix";
    glfwSetWindowTitle(window, title.c_str());
  };
  show(broken.errors);
  log_line("waiting for " + scene_path + " to load");
  SceneWatcher watcher(scene_path);
  auto last_try = Clock::now();
  std::string last_errors = format_diagnostics(broken.errors);
  const auto* input = static_cast<const InputState*>(glfwGetWindowUserPointer(window));
  while (!glfwWindowShouldClose(window) && !stop_requested && !(input && input->quit)) {
    glfwWaitEventsTimeout(kPollIntervalMs / 1000.0);
    if (!watcher.poll() && ms_between(last_try, Clock::now()) < kRetryMs) continue;
    last_try = Clock::now();
    LoadedScene next = load_and_generate(scene_path, options);
    if (next.ok()) {
      log_line("recovered: " + scene_path + " loads again");
      glfwSetWindowTitle(window, base_title.c_str());
      return next;
    }
    if (const std::string errors = format_diagnostics(next.errors); errors != last_errors) {
      last_errors = errors;
      show(next.errors);
    }
  }
  return std::nullopt;
}

// SCENE-view-NNN.png in the working folder, the first NNN after `saved_count` not taken.
std::string next_save_path(const std::string& scene_path, int& saved_count) {
  const std::string stem = std::filesystem::path(scene_path).stem().string();
  std::string path;
  do {
    char name[32];
    std::snprintf(name, sizeof name, "-view-%03d.png", ++saved_count);
    path = stem + name;
  } while (std::filesystem::exists(path));
  return path;
}

}  // namespace

int view_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  const auto width_arg = args.take_int<int>("--width", 1, 16384);
  const auto height_arg = args.take_int<int>("--height", 1, 16384);
  const auto max_samples_arg = args.take_int<int>("--max-samples", 1, 1 << 24);
  const auto device = args.take("--device");
  const bool validation = args.flag("--validation");
  const LoadOptions load_options = take_load_flags(args);
  if (!args.error().empty()) {
    std::fprintf(stderr, "procsdf view: %s\n", args.error().c_str());
    return 2;
  }
  if (args.rest().size() != 1) {
    std::fprintf(stderr, "usage: procsdf view SCENE [--width W --height H --max-samples N --device D]\n"
                         "                          [--no-custom-code] [--allow-custom-outside]\n");
    return 2;
  }
  const std::string scene_path = args.rest()[0];

  // GLFW (an X11 build) fails inside glfwInit without a display; say what to do instead.
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || display[0] == '\0') {
    std::fprintf(stderr,
                 "procsdf view: no display: DISPLAY is not set, and the viewer needs an X11 display "
                 "for its window.\nRun it in a desktop session or under Xvfb (xvfb-run procsdf view "
                 "...), or render without a window: procsdf render %s -o out.png\n",
                 scene_path.c_str());
    return 1;
  }

  // A path that names no file is a mistake to say at once; a file that does not load or generate
  // opens the window anyway, with the error in its title, and waits for the fix (see below).
  std::error_code exists_error;
  if (!std::filesystem::is_regular_file(scene_path, exists_error)) {
    std::fprintf(stderr, "procsdf view: '%s' is not a file\n", scene_path.c_str());
    return 1;
  }
  const auto compile_start = Clock::now();
  std::optional<LoadedScene> first = load_and_generate(scene_path, load_options);
  double generator_ms = ms_between(compile_start, Clock::now());
  const int initial_width = width_arg.value_or(first->ok() ? first->scene.render.width : kWaitingWidth);
  const int initial_height = height_arg.value_or(first->ok() ? first->scene.render.height : kWaitingHeight);

  GlfwSession glfw;
  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) {
    std::fprintf(stderr, "procsdf view: cannot open the display '%s' (glfwInit failed)\n", display);
    return 1;
  }
  glfw.initialised = true;
  if (!glfwVulkanSupported()) {
    std::fprintf(stderr, "procsdf view: GLFW finds no Vulkan loader with window support\n");
    return 1;
  }
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);  // Vulkan draws, not OpenGL
  const std::string base_title = "procsdf view - " + std::filesystem::path(scene_path).filename().string();
  glfw.window = glfwCreateWindow(initial_width, initial_height, base_title.c_str(), nullptr, nullptr);
  if (glfw.window == nullptr) {
    std::fprintf(stderr, "procsdf view: cannot create a %dx%d window\n", initial_width, initial_height);
    return 1;
  }
  InputState input;
  glfwSetWindowUserPointer(glfw.window, &input);
  glfwSetKeyCallback(glfw.window, on_key);
  glfwSetMouseButtonCallback(glfw.window, on_mouse_button);
  glfwSetCursorPosCallback(glfw.window, on_cursor);
  glfwSetScrollCallback(glfw.window, on_scroll);
  glfwSetFramebufferSizeCallback(glfw.window, on_framebuffer_size);
  glfwSetWindowRefreshCallback(glfw.window, on_refresh);
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  // A broken scene: the window waits, showing the error in its title, until the file (or a
  // custom file it names) loads and generates; then the viewer starts as if it had from the first.
  if (!first->ok()) {
    first = wait_for_a_good_scene(glfw.window, scene_path, load_options, std::move(*first));
    if (!first) return 0;  // closed, or stopped by a signal, while waiting
    generator_ms = 0;
    if (!width_arg && !height_arg) glfwSetWindowSize(glfw.window, first->scene.render.width, first->scene.render.height);
  }
  Scene scene = std::move(first->scene);
  CompiledScene compiled = std::move(first->compiled);
  first.reset();
  // The camera as the file last said, to tell a file edit from a drag.
  Camera file_camera = scene.camera;
  const std::uint32_t max_samples =
      static_cast<std::uint32_t>(max_samples_arg.value_or(scene.render.samples));

  int fb_width = 0, fb_height = 0;
  glfwGetFramebufferSize(glfw.window, &fb_width, &fb_height);
  if (fb_width <= 0 || fb_height <= 0) {
    fb_width = initial_width;
    fb_height = initial_height;
  }

  RendererOptions options;
  options.device = device.value_or("");
  options.validation = validation;
  options.presentation = true;
  std::uint32_t extension_count = 0;
  const char** extensions = glfwGetRequiredInstanceExtensions(&extension_count);
  for (std::uint32_t i = 0; i < extension_count; ++i) options.instance_extensions.emplace_back(extensions[i]);
  // Small tiles, so a frame can stop after a part of the image where one pass is too slow for
  // the frame budget; on lavapipe tiles of any size cost the same per pixel.
  options.tile_size = 64;
  Result<LiveSession> session = [&]() -> Result<LiveSession> {
    Scene sized = scene;  // the image is the window's framebuffer
    sized.render.width = fb_width;
    sized.render.height = fb_height;
    Result<Renderer> renderer = Renderer::create(sized, std::move(compiled), options);
    if (!renderer) return renderer.errors();
    // glfwPostEmptyEvent may be called from any thread; it ends the main loop's event wait so a
    // finished program is swapped in at once.
    LiveSessionOptions live_options;
    live_options.on_build_done = [] { glfwPostEmptyEvent(); };
    return LiveSession::create(std::move(renderer).value(), std::move(live_options));
  }();
  if (!session) {
    for (const Diagnostic& d : session.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
    return 1;
  }
  LiveSession& live = *session;
  vk::VulkanContext& context = live.renderer().context();
  vk::Renderer& r = live.renderer().backend();
  // After the session: destroyed before it (and its context).
  auto presenter = vk::Presenter::create(
      context,
      [&](VkInstance instance, VkSurfaceKHR* surface) {
        return glfwCreateWindowSurface(instance, glfw.window, nullptr, surface);
      },
      fb_width, fb_height);
  if (!presenter) {
    for (const Diagnostic& d : presenter.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
    return 1;
  }
  vk::Presenter& screen = **presenter;
  SceneWatcher watcher(scene_path);
  watcher.set_custom_files(scene.custom);

  int window_x = 0, window_y = 0;
  glfwGetWindowPos(glfw.window, &window_x, &window_y);
  log_line(std::to_string(fb_width) + "x" + std::to_string(fb_height) + " on " +
           context.device().name + " (" + screen.describe() + "), window at " +
           std::to_string(window_x) + "," + std::to_string(window_y) + ", max " +
           std::to_string(max_samples) + " samples");
  {
    const vk::RenderStats st = r.stats();
    char text[160];
    std::snprintf(text, sizeof text,
                  "compiled in %.0f ms (generator %.1f, glslang %.1f, pipeline %.1f, first dispatch %.1f)",
                  generator_ms + st.glslang_ms + st.pipeline_ms + st.first_dispatch_ms, generator_ms,
                  st.glslang_ms, st.pipeline_ms, st.first_dispatch_ms);
    log_line(text);
  }
  log_line("keys: drag = orbit, right/middle drag = pan, wheel = zoom, S = save PNG, R = reset camera and samples, "
           "V = debug view, +/- = exposure, space = pause, C = print camera, Q/Esc = quit");

  double exposure_offset = 0;
  std::uint32_t view = 0;
  bool paused = false;
  bool reached_logged = false;
  bool dirty = true;  // the window needs a present
  std::string title_error;
  int saved_count = 0;
  FrameShare share;
  double frame_ms = 0, render_ms = 0, present_ms = 0, msamples_per_s = 0;
  auto last_poll = Clock::now();
  auto last_title = Clock::now() - std::chrono::seconds(1);
  std::string last_title_text;
  bool run = true;

  // What the session did, logged, and shown in the title when it is an error.
  auto log_events = [&] {
    for (const LiveEvent& e : live.take_events()) {
      switch (e.kind) {
        case LiveEvent::Kind::Error: report(e.errors, title_error); break;
        case LiveEvent::Kind::Recovered: log_line("recovered: " + scene_path + " loads again"); break;
        case LiveEvent::Kind::ShowingGeneric:
        case LiveEvent::Kind::Swapped:
          share.restart();
          log_line(e.describe());
          break;
        default: log_line(e.describe()); break;
      }
      dirty = true;
    }
  };

  // The scene file (or a custom file it names) changed.
  auto reload = [&] {
    Result<Scene> next = load_scene_file(scene_path, load_options);
    if (next) {
      watcher.set_custom_files(next->custom);
      // A camera the file did not change stays where the user dragged it.
      if (next->camera == file_camera) {
        next->camera = live.scene().camera;
      } else {
        file_camera = next->camera;
      }
    }
    if (live.set_scene(next) != LiveEdit::Refused) title_error.clear();
    dirty = true;
    log_events();
  };

  while (run && !glfwWindowShouldClose(glfw.window) && !stop_requested) {
    const auto frame_start = Clock::now();
    // While the worker builds a program it holds the queue for the warm-up dispatch (on lavapipe
    // the LLVM compile, up to a second): the loop then only takes input and polls files, and the
    // window keeps the last image, so nothing here waits for the queue.
    const bool building = live.building();
    const bool refining = !paused && r.samples_done() < max_samples && !building;
    // Idle (converged, paused or building): sleep in the event wait instead of spinning, waking
    // for input, for the worker's end (glfwPostEmptyEvent) and for the next file poll.
    if (refining || (dirty && !building) || live.build_waiting()) {
      glfwPollEvents();
    } else {
      glfwWaitEventsTimeout(kPollIntervalMs / 1000.0);
    }
    if (input.quit) break;

    // ---- input ----
    if (input.resized && !building) {
      input.resized = false;
      if (input.width > 0 && input.height > 0) {
        if (Status s = r.resize(input.width, input.height); !s) report(s.errors(), title_error);
        log_line("resized to " + std::to_string(input.width) + "x" + std::to_string(input.height));
        reached_logged = false;
      }
      if (Status s = screen.resize(input.width, input.height); !s) report(s.errors(), title_error);
      dirty = true;
    }
    if (input.refresh) {
      input.refresh = false;
      dirty = true;
    }
    bool camera_moved = false;
    Camera camera = live.scene().camera;
    if (input.orbit_dx != 0 || input.orbit_dy != 0) {
      // A drag across the window's width turns the camera half way round.
      const double scale = M_PI / std::max(1, r.width());
      orbit_camera(camera, input.orbit_dx * scale, input.orbit_dy * scale);
      camera_moved = true;
    }
    if (input.pan_dx != 0 || input.pan_dy != 0) {
      const double scale = 1.0 / std::max(1, r.height());
      pan_camera(camera, input.pan_dx * scale, input.pan_dy * scale);
      camera_moved = true;
    }
    if (input.zoom != 0) {
      zoom_camera(camera, input.zoom);
      camera_moved = true;
    }
    input.orbit_dx = input.orbit_dy = input.pan_dx = input.pan_dy = input.zoom = 0;
    if (camera_moved) {
      // A parameter-buffer write; the camera of a structure on its way moves with it.
      if (Status s = live.set_camera(camera); s) dirty = true;
      else report(s.errors(), title_error);
    }
    for (; input.print_camera > 0; --input.print_camera) {
      std::printf("%s\n", camera_to_json(live.scene().camera).c_str());
      std::fflush(stdout);
    }
    if (input.reset > 0) {
      // The camera as the scene file has it, and the samples from none.
      input.reset = 0;
      if (!(live.scene().camera == file_camera))
        if (Status s = live.set_camera(file_camera); !s) report(s.errors(), title_error);
      r.reset_accumulation();
      log_line("camera and samples reset to the scene's");
      dirty = true;
    }
    if (input.cycle_view > 0) {
      view = (view + static_cast<std::uint32_t>(input.cycle_view)) % kViewCount;
      input.cycle_view = 0;
      r.set_view(view);
      log_line("debug view " + std::to_string(view) + " (" + kViewNames[view] + ")");
      dirty = true;
    }
    if (input.exposure_steps != 0) {
      exposure_offset += kExposureStep * input.exposure_steps;
      input.exposure_steps = 0;
      char text[64];
      std::snprintf(text, sizeof text, "exposure %+.1f stops", live.scene().render.exposure + exposure_offset);
      log_line(text);
      dirty = true;  // a display change only: the samples stay
    }
    if (input.pause % 2 == 1) {
      paused = !paused;
      log_line(paused ? "paused" : "resumed");
      dirty = true;
    }
    input.pause = 0;
    if (input.save > 0) {
      input.save = 0;
      const std::string path = next_save_path(scene_path, saved_count);
      Result<ImageRGBA32F> image = r.read_image();
      Status saved = image ? save_image(*image, path, output_settings(live.scene(), exposure_offset))
                           : Status(image.errors());
      if (saved) log_line("saved " + path + " (" + std::to_string(r.samples_done()) + " samples)");
      else report(saved.errors(), title_error);
    }

    // ---- files ----
    if (ms_between(last_poll, Clock::now()) >= kPollIntervalMs) {
      last_poll = Clock::now();
      if (watcher.poll()) reload();
    }
    live.poll();
    log_events();

    // ---- render ----
    const std::uint32_t done_before = r.samples_done();
    if (done_before < max_samples && !paused && !live.building()) {
      reached_logged = false;
      const std::uint32_t samples = std::min(share.samples, max_samples - done_before);
      Result<vk::TileProgress> step = r.render_tiles(samples, share.tiles);
      if (!step) {
        report(step.errors(), title_error);
        paused = true;  // a failing device would fail every frame; wait for the user
      } else {
        const double units = double(step->tiles) * step->samples;
        render_ms = step->ms;
        msamples_per_s =
            render_ms > 0 ? double(r.width()) * r.height() * units / r.tile_count() / (render_ms * 1e3) : 0;
        share.adapt(*step, r.tile_count(), present_ms);
      }
      dirty = true;
    }

    // ---- present ----
    if (dirty && !live.building()) {
      const auto present_start = Clock::now();
      if (Status s = screen.present(r, output_settings(live.scene(), exposure_offset)); !s) {
        report(s.errors(), title_error);
        run = false;  // a lost surface or device cannot come back
      }
      present_ms = ms_between(present_start, Clock::now());
      dirty = false;
      frame_ms = ms_between(frame_start, Clock::now());
    }
    // Logged once the converged image is on screen, so a test may take its screenshot at once.
    if (r.samples_done() >= max_samples && !reached_logged && !dirty) {
      reached_logged = true;
      log_line("reached " + std::to_string(r.samples_done()) + " samples (pipelines " +
               std::to_string(r.pipelines_created()) + ")");
    }

    if (ms_between(last_title, Clock::now()) >= kTitleIntervalMs) {
      last_title = Clock::now();
      char stats[160];
      std::snprintf(stats, sizeof stats, " - %u/%u spp - %.1f ms/frame - %.2f Msamples/s",
                    r.samples_done(), max_samples, frame_ms, msamples_per_s);
      char exposure[48];
      std::snprintf(exposure, sizeof exposure, " - exposure %+.1f", live.scene().render.exposure + exposure_offset);
      std::string title = base_title + stats + " - " + kViewNames[view] + exposure;
      if (paused) title += " - paused";
      if (live.compiling()) title += live.shows_generic() ? " - generic program, compiling" : " - compiling";
      if (!title_error.empty()) title += " - ERROR " + first_line(title_error);
      if (title != last_title_text) {
        glfwSetWindowTitle(glfw.window, title.c_str());
        last_title_text = title;
      }
    }
  }

  int status = 0;
  if (context.validation_error_count() > 0) {
    for (const std::string& e : context.validation_errors()) std::fprintf(stderr, "validation: %s\n", e.c_str());
    status = 1;
  }
  if (live.building()) {
    // A pipeline compile cannot be cut short and the worker holds the renderer, so destroying it
    // would wait for the compile (a minute for a large structure on lavapipe). Quit without it:
    // the window, the device's memory and the thread go with the process.
    log_line("quit while a program compiles; not waiting for it");
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(status);
  }
  return status;
}

}  // namespace procsdf::cli
