// LiveSession: the live-edit state machine of procsdf/procsdf.h. It owns an API Renderer and a
// worker thread that builds programs. The scene shown lives in the Renderer's state (so
// renderer().scene() is it); an edit whose program is still to be built waits in `pending`.
// Everything but the build itself runs on the owner's thread, inside set_scene and poll.
#include <cstdio>
#include <optional>
#include <utility>

#include "procsdf/generator.h"
#include "procsdf/procsdf.h"
#include "program_worker.h"
#include "renderer_state.h"

namespace procsdf {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

GeneratorOptions generic_options() {
  GeneratorOptions options;
  options.generic = true;
  return options;
}

LiveEvent event(LiveEvent::Kind kind, double ms = 0) {
  LiveEvent e;
  e.kind = kind;
  e.ms = ms;
  return e;
}

}  // namespace

struct LiveSession::State {
  Renderer renderer;  // its State holds the scene shown and the program current
  LiveSessionOptions options;
  // After the renderer: destroyed (joined) before it, as the build uses it.
  std::unique_ptr<ProgramWorker> worker;
  std::vector<LiveEvent> events;
  bool in_error = false;  // the last scene was refused; the next good one is "recovered"

  // A structural edit whose own kernel is being (or is to be) built.
  struct Pending {
    Scene scene;
    CompiledScene compiled;          // its own kernel
    Clock::time_point since;         // the edit
    bool started = false;            // given to the worker
    Clock::time_point start_after;   // while the generic program shows it: a moment after the edit
  };
  std::optional<Pending> pending;
  // The generic program (GeneratorOptions::generic), kept warm in the renderer once built; while
  // `shows_generic` it is the renderer's current program, showing pending->scene.
  bool shows_generic = false;
  bool generic_wanted = true;     // build (or rebuild) it when the worker is free
  bool generic_broken = false;    // its build failed on this device: never again
  std::uint64_t generic_job = 0;  // the source hash of the worker's generic build, or 0
  std::string generic_refusal;    // why the scene shown has no generic program, as last reported

  explicit State(Renderer r) : renderer(std::move(r)) {}

  vk::Renderer& backend() { return renderer.backend(); }
  Scene& shown_scene() { return renderer.state_->scene; }
  CompiledScene& shown_program() { return renderer.state_->compiled; }

  void report(const Diagnostics& errors) {
    LiveEvent e = event(LiveEvent::Kind::Error);
    e.errors = errors;
    events.push_back(std::move(e));
  }
  LiveEdit refuse(const Diagnostics& errors) {
    report(errors);
    in_error = true;
    return LiveEdit::Refused;
  }

  LiveEdit edit(Scene next);
  LiveEdit edit_values_of_pending(Scene next, CompiledScene own);
  LiveEdit edit_values(Scene next, CompiledScene own, EditKind kind);
  bool show_with_generic(Scene& next, CompiledScene& own, Clock::time_point start);
  void collect_build();
  void swap_in(ProgramWorker::Finished done);
  void start_builds();
};

LiveSession::LiveSession(std::unique_ptr<State> state) : state_(std::move(state)) {}
LiveSession::LiveSession(LiveSession&&) noexcept = default;
LiveSession& LiveSession::operator=(LiveSession&&) noexcept = default;
LiveSession::~LiveSession() = default;

Result<LiveSession> LiveSession::create(const Scene& scene, const RendererOptions& options,
                                        LiveSessionOptions live) {
  Result<Renderer> renderer = Renderer::create(scene, options);
  if (!renderer) return renderer.errors();
  return create(std::move(renderer).value(), std::move(live));
}

Result<LiveSession> LiveSession::create(Renderer renderer, LiveSessionOptions live) {
  if (renderer.state_->generator.generic)
    return make_error("LiveSession: the renderer renders with the generic program (RendererOptions::generic); "
                      "a session shows it itself, only while a scene's own kernel compiles");
  auto state = std::make_unique<State>(std::move(renderer));
  state->generic_wanted = live.generic_stand_in;
  state->worker = std::make_unique<ProgramWorker>(state->backend(), live.on_build_done);
  state->options = std::move(live);
  return LiveSession(std::move(state));
}

LiveEdit LiveSession::set_scene(const Scene& scene) { return state_->edit(scene); }

LiveEdit LiveSession::set_scene(const Result<Scene>& loaded) {
  if (!loaded) return state_->refuse(loaded.errors());
  return state_->edit(*loaded);
}

LiveEdit LiveSession::State::edit(Scene next) {
  const auto start = Clock::now();
  Result<CompiledScene> own = compile_scene(next);  // validates the scene first
  if (!own) return refuse(own.errors());
  if (in_error) {
    events.push_back(event(LiveEvent::Kind::Recovered));
    in_error = false;
  }
  // While the generic program shows a structure whose own kernel is still to come, the edit is
  // measured against that kernel: the same, it is a values edit of the generic program too.
  if (shows_generic && pending && classify_edit(pending->compiled, *own) != EditKind::Structure)
    return edit_values_of_pending(std::move(next), std::move(own).value());
  if (const EditKind kind = classify_edit(shown_program(), *own); kind != EditKind::Structure)
    return edit_values(std::move(next), std::move(own).value(), kind);
  if (show_with_generic(next, *own, start)) return LiveEdit::ShowingGeneric;
  pending = Pending{std::move(next), std::move(own).value(), start, false, start};
  events.push_back(event(LiveEvent::Kind::CompilingInBackground));
  return LiveEdit::Compiling;
}

LiveEdit LiveSession::State::edit_values_of_pending(Scene next, CompiledScene own) {
  Result<CompiledScene> generic = compile_scene(next, generic_options());
  if (!generic) return LiveEdit::Unchanged;  // it took the structure a moment ago; nothing else changed
  const bool values_changed = classify_edit(pending->compiled, own) == EditKind::Values;
  pending->scene = next;
  pending->compiled = std::move(own);
  shown_scene() = std::move(next);
  shown_program() = std::move(generic).value();
  if (!values_changed) return LiveEdit::Unchanged;
  if (Status s = backend().set_program(shown_program()); !s) {
    report(s.errors());
    return LiveEdit::Failed;
  }
  events.push_back(event(LiveEvent::Kind::ParametersUpdated));
  return LiveEdit::Values;
}

LiveEdit LiveSession::State::edit_values(Scene next, CompiledScene own, EditKind kind) {
  pending.reset();  // an edit back to the structure shown cancels one on its way
  shown_scene() = std::move(next);
  shown_program() = std::move(own);
  if (kind == EditKind::Unchanged) return LiveEdit::Unchanged;
  if (Status s = backend().update_params(shown_program().params); !s) {
    report(s.errors());
    return LiveEdit::Failed;
  }
  events.push_back(event(LiveEvent::Kind::ParametersUpdated));
  return LiveEdit::Values;
}

// The generic program, when warm, shows the new structure now: a new parameter block and nothing
// compiled. The scene's own kernel follows a moment later (options.own_kernel_delay).
bool LiveSession::State::show_with_generic(Scene& next, CompiledScene& own, Clock::time_point start) {
  Result<CompiledScene> generic = compile_scene(next, generic_options());
  if (!generic || !backend().is_warm(*generic)) return false;
  if (Status s = backend().set_program(*generic); !s) {
    report(s.errors());
    return false;
  }
  pending = Pending{next, std::move(own), start, false, Clock::now() + options.own_kernel_delay};
  shown_scene() = std::move(next);
  shown_program() = std::move(generic).value();
  shows_generic = true;
  events.push_back(event(LiveEvent::Kind::ShowingGeneric, ms_since(start)));
  return true;
}

Status LiveSession::set_camera(const Camera& camera) {
  State& s = *state_;
  Scene& shown = s.shown_scene();
  const Camera before = shown.camera;
  shown.camera = camera;
  Result<ParamBlock> block = pack_parameters(shown, s.shown_program());
  Status written = block ? s.backend().update_params(*block) : Status(block.errors());
  if (!written) {
    shown.camera = before;  // as it was: the renderer still shows that camera
    return written;
  }
  s.shown_program().params = std::move(block.value());
  if (s.pending) {
    s.pending->scene.camera = camera;
    if (Result<ParamBlock> p = pack_parameters(s.pending->scene, s.pending->compiled))
      s.pending->compiled.params = std::move(p.value());
  }
  return Ok{};
}

void LiveSession::poll() {
  state_->collect_build();
  state_->start_builds();
}

void LiveSession::State::collect_build() {
  std::optional<ProgramWorker::Finished> done = worker->take();
  if (!done) return;
  if (done->source_hash == generic_job) {
    generic_job = 0;
    if (!done->program) {
      // The device cannot build it (it needs subgroup votes): edits compile, as without it.
      generic_broken = true;
      LiveEvent e = event(LiveEvent::Kind::GenericUnavailable);
      e.reason = done->program.errors().front().format();
      events.push_back(std::move(e));
    } else {
      backend().keep_warm(std::move(done->program.value()));
      events.push_back(event(LiveEvent::Kind::GenericReady, done->ms));
    }
    return;
  }
  // A job for an edit superseded since is dropped here, its program with it.
  if (pending && pending->started && done->source_hash == pending->compiled.source_hash)
    swap_in(std::move(*done));
}

void LiveSession::State::swap_in(ProgramWorker::Finished done) {
  Pending built = std::move(*pending);
  pending.reset();
  const auto swap_start = Clock::now();
  if (!done.program) {
    report(done.program.errors());  // bad custom GLSL and the like
    return;
  }
  if (Status s = backend().set_program(std::move(done.program.value())); !s) {
    report(s.errors());
    return;
  }
  shown_scene() = std::move(built.scene);
  shown_program() = std::move(built.compiled);
  shows_generic = false;
  generic_wanted = options.generic_stand_in;  // still warm, unless four other programs pushed it out
  // Values edited (or the camera moved) while the program was building are the newest.
  if (Status p = backend().update_params(shown_program().params); !p) report(p.errors());
  // The swap includes the warm-up dispatch, where lavapipe compiles the shader (LLVM).
  const vk::RenderStats stats = backend().stats();
  LiveEvent e = event(LiveEvent::Kind::Swapped, ms_since(built.since));
  e.swap_ms = ms_since(swap_start);
  e.glslang_ms = stats.glslang_ms;
  e.pipeline_ms = stats.pipeline_ms;
  e.first_dispatch_ms = stats.first_dispatch_ms;
  events.push_back(std::move(e));
}

void LiveSession::State::start_builds() {
  if (pending && !pending->started && !worker->busy() && Clock::now() >= pending->start_after) {
    pending->started = true;
    worker->start(pending->compiled);
  }
  // The generic program, once the first sample of the image is up (its build holds the queue).
  if (!generic_wanted || generic_broken || pending || worker->busy() || backend().samples_done() == 0) return;
  generic_wanted = false;
  Result<CompiledScene> generic = compile_scene(shown_scene(), generic_options());
  if (!generic) {
    const std::string why = generic.errors().front().format();
    if (why != generic_refusal) {
      LiveEvent e = event(LiveEvent::Kind::NoGenericForScene);
      e.reason = why;
      events.push_back(std::move(e));
    }
    generic_refusal = why;
  } else if (!backend().is_warm(*generic)) {
    generic_refusal.clear();
    generic_job = generic->source_hash;
    worker->start(std::move(generic).value());
  }
}

std::vector<LiveEvent> LiveSession::take_events() { return std::exchange(state_->events, {}); }

bool LiveSession::building() const { return state_->worker->busy(); }
bool LiveSession::compiling() const { return state_->pending.has_value(); }
bool LiveSession::build_waiting() const { return state_->pending && !state_->pending->started; }
bool LiveSession::shows_generic() const { return state_->shows_generic; }
bool LiveSession::in_error() const { return state_->in_error; }
const Scene& LiveSession::scene() const { return state_->renderer.scene(); }
Renderer& LiveSession::renderer() { return state_->renderer; }

std::string LiveEvent::describe() const {
  char text[160];
  switch (kind) {
    case Kind::ParametersUpdated: return "parameters updated";
    case Kind::ShowingGeneric:
      std::snprintf(text, sizeof text,
                    "structure changed; showing it with the generic program in %.1f ms, its own kernel compiles next", ms);
      return text;
    case Kind::CompilingInBackground: return "structure changed; compiling in the background";
    case Kind::Swapped:
      std::snprintf(text, sizeof text,
                    "recompiled in %.0f ms (off the render loop: glslang %.1f, pipeline %.1f, first dispatch %.1f; "
                    "swap %.1f)",
                    ms, glslang_ms, pipeline_ms, first_dispatch_ms, swap_ms);
      return text;
    case Kind::GenericReady:
      std::snprintf(text, sizeof text,
                    "generic program ready in %.0f ms: structural edits of built-in types show at once", ms);
      return text;
    case Kind::GenericUnavailable: return "the generic program does not build here (" + reason + "); structural edits compile";
    case Kind::NoGenericForScene: return "no generic program for this scene (" + reason + "); structural edits compile";
    case Kind::Error: {
      std::string out;
      for (const Diagnostic& d : errors) out += (out.empty() ? "error: " : "\nerror: ") + d.format();
      return out.empty() ? "error" : out;
    }
    case Kind::Recovered: return "recovered: the scene loads again";
  }
  return "";
}

}  // namespace procsdf
