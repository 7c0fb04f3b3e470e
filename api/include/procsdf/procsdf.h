// procsdf's embedding API: load a scene (file or string) or build one in code, render it on a
// Vulkan device, change parameters between renders without recompiling, and read or save the
// image. This is the one header a program needs (CMake: find_package(procsdf CONFIG), link
// procsdf::procsdf); docs/EMBEDDING.md walks through it and samples/ holds complete programs.
//
// Every fallible call returns a Result or Status holding the value or located diagnostics
// (procsdf/diagnostics.h); nothing here prints, exits or throws. Vulkan, glslang and SPIRV-Cross
// stay behind this interface; procsdf/vk/*.h, reached through Renderer::backend(), is the
// advanced layer for programs that want statistics, debug views or the device itself.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "procsdf/compiled_scene.h"
#include "procsdf/diagnostics.h"
#include "procsdf/image.h"
#include "procsdf/image_parts.h"
#include "procsdf/scene.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/renderer.h"

namespace procsdf {

// Scene loading is core's: load_scene_file(path), load_scene_from_string(text, name) and
// save_scene_file(scene, path) (procsdf/scene_io.h) return Result<Scene> / Status. For a scene
// from elsewhere, load_scene_file(path, options) with LoadOptions::allow_custom_code = false
// takes it as data only (its custom GLSL is refused), and custom files outside the scene's folder
// are refused unless LoadOptions::allow_custom_outside (procsdf/load_options.h,
// docs/ROBUSTNESS.md "Untrusted scenes"). Scenes past procsdf/limits.h are errors.

// Builds a scene in code, with the loader's checks. Calls chain; a mistake (an unknown node type,
// a parameter out of range) is remembered and reported by build(), with every other one.
//   SceneBuilder b;
//   b.sphere("ball", 0.6).diffuse("clay", {0.8, 0.3, 0.2}).object("ball_obj", "ball", "clay");
//   Result<Scene> scene = b.build();
class SceneBuilder {
 public:
  // Starts from the scene-file defaults (camera, sky, render settings), with no nodes.
  SceneBuilder();

  // Registers a custom node type or material from annotated GLSL (docs/SCENE_FORMAT.md, "Custom nodes
  // and materials"), for this scene only; `file` names it in diagnostics and #line directives.
  // Call it before the nodes that use the type.
  SceneBuilder& custom(std::string file, std::string glsl);
  // Adds a node of a built-in or custom type, with the type's default parameters.
  SceneBuilder& node(std::string name, std::string type, std::vector<std::string> inputs = {});
  // Adds a material of a built-in type (diffuse, metal, dielectric, emissive) or a custom one.
  SceneBuilder& material(std::string name, std::string type);
  // Sets a parameter of the node or material added last (a Float takes value.x).
  SceneBuilder& param(std::string_view name, double value);
  SceneBuilder& param(std::string_view name, const glm::dvec3& value);

  // Shorthands for the common types.
  SceneBuilder& sphere(std::string name, double radius);
  SceneBuilder& box(std::string name, const glm::dvec3& size);
  SceneBuilder& plane(std::string name, const glm::dvec3& normal, double offset);
  SceneBuilder& translate(std::string name, std::string input, const glm::dvec3& offset);
  SceneBuilder& diffuse(std::string name, const glm::dvec3& color);
  // An object node (a shape given a material), also listed in the scene's objects.
  SceneBuilder& object(std::string name, std::string shape, std::string material);

  SceneBuilder& camera(const glm::dvec3& position, const glm::dvec3& target, double fov_y = 40);
  // Image size and samples per pixel (the scene's render block).
  SceneBuilder& image(int width, int height, int samples);
  // Direct access to everything else (world, render settings); build() still validates it.
  Scene& scene() { return scene_; }

  // The scene, validated: every mistake of the calls above, then validate_scene's.
  Result<Scene> build() const;

 private:
  Scene scene_;
  Diagnostics errors_;
  std::vector<CustomSource> custom_sources_;
  Diagnostics custom_errors_;  // of the registry made from all of custom_sources_
  std::string last_;  // the node or material param() applies to
};

struct RendererOptions {
  // "" = automatic (a GPU, else the CPU; or PROCSDF_DEVICE); else an index or part of a name.
  std::string device;
  bool validation = false;  // VK_LAYER_KHRONOS_validation when installed
  int tile_size = 256;      // pixels per side of one dispatch
  // Render only these pixels of the scene's image (empty: all). Each equals the same pixel of the
  // full render with the same seed, so parts rendered apart merge into the full image exactly.
  PixelRect crop;
  // The SPIR-V disk cache: a structure compiled by an earlier run skips glslang. It lives in
  // cache_dir, or else $PROCSDF_CACHE_DIR, $XDG_CACHE_HOME/procsdf or ~/.cache/procsdf; false
  // keeps compiled shaders in memory only. A folder that cannot be written is skipped
  // (backend().take_warnings() says so once).
  bool disk_cache = true;
  std::string cache_dir;
  // The sky pass (vk::RendererOptions::sky_pass): the same image either way; false is for
  // measuring what it gains.
  bool sky_pass = true;
  // The generic program (GeneratorOptions::generic): one kernel for every scene of built-in types,
  // so set_scene with another structure compiles nothing. Slower per sample than the scene's own
  // kernel; a scene it cannot take (custom types) fails with the reason. A LiveSession refuses
  // it: the session shows the generic program itself, only while a scene's own kernel compiles.
  bool generic = false;
  // For a program that shows the image in a window of its own (vk::Presenter, as `procsdf view`
  // does): the instance extensions its window system needs (GLFW: glfwGetRequiredInstanceExtensions)
  // and the swapchain on the device, which then must have one. Headless use leaves both empty.
  std::vector<std::string> instance_extensions;
  bool presentation = false;
  // The debug view to start in (0 beauty, 1 normals, 2 depth, 3 steps, 4 albedo; backend().
  // set_view changes it): its pipeline is the one compiled ahead of the first pass.
  std::uint32_t view = 0;
};

// progress(done, total) after each pass; cancelled() asked after each pass (true stops early,
// which is not an error). See vk::RenderCallbacks.
using RenderCallbacks = vk::RenderCallbacks;

// 8-bit sRGB, after the scene's exposure and tone map: what a PNG holds.
struct ImageSRGB8 {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> pixels;  // RGBA, row 0 at the top; alpha 255
};

// One scene on one device. Move-only; owns its Vulkan context (several renderers on one device:
// the advanced layer, procsdf/vk/renderer.h, over one vk::VulkanContext).
class Renderer {
 public:
  // Compiles `scene` and prepares it on a device. Fails with the scene's diagnostics, or "no
  // Vulkan driver" / the devices there are when none fits options.device.
  static Result<Renderer> create(const Scene& scene, const RendererOptions& options = {});
  // The same with the program already generated: compile_scene(scene) (GeneratorOptions::generic
  // as options.generic), for a caller that generated it first (to time it, or to dump its source).
  static Result<Renderer> create(const Scene& scene, CompiledScene program, const RendererOptions& options);
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  ~Renderer();

  // Sets one parameter of a node or material ("ball", "radius"): a buffer write, no recompile;
  // the samples so far are dropped. On error nothing changes and the renderer stays usable.
  Status set_parameter(std::string_view node, std::string_view param, double value);
  Status set_parameter(std::string_view node, std::string_view param, const glm::dvec3& value);
  // Replaces the scene: a buffer write when only values differ, otherwise a compile (cached by
  // source). The image size and crop stay those of create(). On error the old scene stays.
  Status set_scene(const Scene& scene);

  // Adds `samples` samples per pixel (0: the scene's render.samples).
  Status render(std::uint32_t samples = 0, const RenderCallbacks& callbacks = {});
  // The image so far: linear RGB, alpha 1 (the crop's pixels when there is a crop).
  Result<ImageRGBA32F> read_linear();
  // The image so far as 8-bit sRGB, as a PNG would hold it.
  Result<ImageSRGB8> read_srgb8();
  // Writes the image so far: .png (sRGB, the scene's exposure and tone map, and `png_text`), .hdr
  // or .pfm (linear; PFM exact), through a temporary file and a rename; a failed write says why.
  Status save(const std::string& path, const std::vector<PngText>& png_text = {});

  const Scene& scene() const;
  std::uint32_t samples_done() const;
  std::string device_name() const;
  // The output settings save() and read_srgb8() apply: the scene's exposure and tone map.
  OutputSettings output_settings() const;

  // The advanced layer (procsdf/vk/*.h): statistics, debug views, validation messages.
  vk::Renderer& backend();
  vk::VulkanContext& context();

  struct State;

 private:
  friend class LiveSession;  // it edits the scene and program shown
  explicit Renderer(std::unique_ptr<State> state);
  // create() of a scene already validated (compile_scene validates what it generates from).
  static Result<Renderer> create_validated(const Scene& scene, CompiledScene program, const RendererOptions& options);
  std::unique_ptr<State> state_;
};

// ---- Live editing ---------------------------------------------------------------------------
//
// A LiveSession is a Renderer whose scene is edited while it renders, as `procsdf view` edits the
// scene file: each new scene is shown as soon as it can be without stopping the owner's loop.
//   values only (a parameter, the camera): a parameter-buffer write, nothing compiled;
//   another structure of built-in types: shown at once by the generic program (a kernel for every
//     such scene, built on a worker thread once the first sample is up and kept warm), while the
//     scene's own, faster kernel compiles on the worker and is swapped in when built;
//   another structure with custom types: compiled on the worker while the old scene shows;
//   a scene that does not load or generate, or whose kernel does not compile: the old scene stays,
//     the error is reported with its file and line, and the next good scene recovers.
// The session has no window and never blocks its owner's loop: the owner calls set_scene when it
// has a new scene and poll() once a frame (or whenever it likes), renders when !building(), and
// takes the events to show what happened.
//   Result<LiveSession> live = LiveSession::create(scene);
//   live->set_scene(load_scene_file("scene.json"));  // after the file changed
//   live->poll();
//   for (const LiveEvent& e : live->take_events()) std::puts(e.describe().c_str());
//   if (!live->building()) live->renderer().render(1);

// What LiveSession::set_scene made of a new scene.
enum class LiveEdit {
  Refused,         // it did not load or generate: the scene shown stays, and the session is in
                   // error until a good one comes (an Error event says why, where)
  Failed,          // it generated, but the device would not show it (an Error event says why)
  Unchanged,       // the same structure and values as the scene shown (or on its way)
  Values,          // values only: a parameter-buffer write, nothing compiled
  ShowingGeneric,  // another structure, shown now by the generic program; its own kernel compiles next
  Compiling,       // another structure the generic program cannot show (custom types, or the
                   // generic program not built yet): the old scene shows until its kernel is built
};

// One thing a LiveSession did, in order; what `procsdf view` logs as one "view: ..." line.
struct LiveEvent {
  enum class Kind {
    ParametersUpdated,      // a values-only edit was written
    ShowingGeneric,         // ms: from the edit until the generic program showed it
    CompilingInBackground,  // a structure the generic program cannot show went to the worker
    Swapped,                // the edited scene's own kernel is current; ms: from the edit,
                            // swap_ms: the swap on the owner's thread, and the build's times
    GenericReady,           // the generic program is built and warm; ms: its build
    GenericUnavailable,     // the device cannot build the generic program (reason): never again
    NoGenericForScene,      // the scene shown has types the generic program cannot take (reason)
    Error,                  // errors: a scene refused, a kernel that did not compile, a failed write
    Recovered,              // the first good scene after a refused one
  };
  Kind kind = Kind::Error;
  double ms = 0;
  double swap_ms = 0;
  double glslang_ms = 0, pipeline_ms = 0, first_dispatch_ms = 0;  // Swapped (vk::RenderStats)
  Diagnostics errors;  // Error
  std::string reason;  // GenericUnavailable, NoGenericForScene: the first diagnostic, formatted
  // What happened, as `procsdf view` logs it (an Error: one "error: FILE:LINE: ..." line for
  // each diagnostic).
  std::string describe() const;
};

struct LiveSessionOptions {
  // Build the generic program (once the first sample is up) to show structural edits of built-in
  // types at once. False: every structural edit waits for its own kernel.
  bool generic_stand_in = true;
  // While the generic program shows a structural edit, the scene's own kernel starts compiling
  // this long after the edit: the compile holds the device queue for its warm-up, and an edit made
  // in quick steps compiles once, at its end.
  std::chrono::milliseconds own_kernel_delay{300};
  // Runs on the worker thread when a build finishes; a viewer wakes its event wait here so that
  // poll() comes at once. Must be thread-safe and quick.
  std::function<void()> on_build_done;
};

class LiveSession {
 public:
  // A renderer of `scene` (Renderer::create) taken over by a session.
  static Result<LiveSession> create(const Scene& scene, const RendererOptions& options = {},
                                    LiveSessionOptions live = {});
  // Takes over `renderer` (one made without RendererOptions::generic; such a one is refused).
  static Result<LiveSession> create(Renderer renderer, LiveSessionOptions live = {});
  LiveSession(LiveSession&&) noexcept;
  LiveSession& operator=(LiveSession&&) noexcept;
  // Waits for a build that is running (a large structure on lavapipe: up to a minute); a program
  // that must not wait checks building() and ends its process instead.
  ~LiveSession();

  // Shows `scene` as soon as it can be (see LiveEdit); validated first. The overload with a load's
  // result takes its errors as a refused scene, so a file that stops loading is reported and its
  // fix recovers.
  LiveEdit set_scene(const Scene& scene);
  LiveEdit set_scene(const Result<Scene>& loaded);
  // Moves the camera of the scene shown, and of one on its way: a parameter-buffer write.
  Status set_camera(const Camera& camera);
  // Collects a finished build and swaps it in, and starts the next build wanted (the scene's own
  // kernel once its delay has passed; the generic program once a sample of the image is done).
  void poll();
  // The events since the last call, oldest first.
  std::vector<LiveEvent> take_events();

  // The worker is building a program. Its warm-up dispatch holds the device queue, so the owner's
  // own submissions would wait: a frame loop renders and presents only when this is false.
  bool building() const;
  // A structural edit is on its way (its kernel being built, or waiting to be).
  bool compiling() const;
  // A structural edit waits for its build to start: poll() again soon rather than sleeping long.
  bool build_waiting() const;
  // The generic program shows a structure whose own kernel is still to come.
  bool shows_generic() const;
  // The last scene given was refused; the next good one recovers.
  bool in_error() const;

  // The scene shown (while the generic program shows an edit, the edited scene).
  const Scene& scene() const;
  // The renderer: render, read and save through it, and backend() for statistics and the rest.
  // Change its scene through the session only: the renderer's own set_scene and set_parameter do
  // not know of a build on its way.
  Renderer& renderer();

  struct State;

 private:
  explicit LiveSession(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// A parameter that moves linearly over a frame range: the time value of `render --frames A:B`.
// Frame A gets `from`, frame B gets `to` (a Float uses .x).
struct ParameterTrack {
  std::string node;
  std::string param;
  glm::dvec3 from{0.0};
  glm::dvec3 to{0.0};
};

// "ball.radius=0.5:1" or "lifted.offset=0,0,0:0,1,0" -> a track.
Result<ParameterTrack> parse_parameter_track(const std::string& text);
// Sets each track's value for `frame` of [first, last] (t = (frame - first) / (last - first)).
Status apply_tracks(Renderer& renderer, const std::vector<ParameterTrack>& tracks, int frame,
                    int first, int last);
// The path of one frame: a run of '#' in `pattern` becomes the zero-padded frame number
// ("out/f-####.png" -> "out/f-0007.png"); without one, "-NNNN" goes before the extension.
std::string frame_path(const std::string& pattern, int frame);

}  // namespace procsdf
