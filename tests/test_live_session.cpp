// The live session (procsdf/procsdf.h, LiveSession) without a window, on lavapipe: what the
// viewer does with an edited scene file, driven here by set_scene and poll as an embedding
// program would. Each case counts the compiles (vk::RenderStats::spirv_cache, pipelines_created)
// and compares images with fresh renders of the edited scene.
//
// Tolerance of the image comparisons: the session's image and the fresh render take the same
// samples (same seed, same sample indices) of the same program, so they differ at most in float
// summation order. The allowance is a twentieth of the noise: the mean absolute difference
// between two fresh renders of the same scene with different seeds. A stale program, a wrong
// parameter block or the scene before the edit differs from the fresh render by far more; every
// case also checks that the edit moved the image by more than the allowance, so the comparison
// can tell the two apart. The means propagate NaN, and every comparison is `err <= tol`, which
// NaN fails.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "procsdf/procsdf.h"
#include "test_support.h"

namespace procsdf {
namespace {

using Kind = LiveEvent::Kind;

constexpr int kWidth = 40, kHeight = 30;
constexpr std::uint32_t kSamples = 8;

RendererOptions test_options() {
  RendererOptions o;
  const char* v = std::getenv("PROCSDF_TEST_VALIDATION");
  o.validation = v && std::string(v) == "1";
  o.disk_cache = false;  // every new structure goes through glslang, so the compile counts are exact
  return o;
}

LiveSessionOptions session_options() {
  LiveSessionOptions o;
  o.own_kernel_delay = std::chrono::milliseconds(0);  // no edit made in steps here
  return o;
}

// A ball on a floor; `second_ball` adds a node and an object (a structural edit of built-in
// types); `blob_glsl` replaces the ball with a custom primitive of that source.
Scene scene_of(double radius, bool second_ball = false, const std::string& blob_glsl = "") {
  SceneBuilder b;
  if (blob_glsl.empty()) {
    b.sphere("ball", radius);
  } else {
    b.custom("blob.glsl", blob_glsl).node("ball", "blob").param("size", radius);
  }
  b.translate("lifted", "ball", {0, 0.6, 0})
      .plane("floor", {0, 1, 0}, 0)
      .diffuse("clay", {0.8, 0.3, 0.2})
      .diffuse("ground", {0.6, 0.6, 0.6})
      .object("ball_obj", "lifted", "clay")
      .object("floor_obj", "floor", "ground");
  if (second_ball) {
    b.sphere("ball2", 0.35).translate("lifted2", "ball2", {0.9, 0.35, 0}).object("ball2_obj", "lifted2", "clay");
  }
  b.camera({0, 1.2, 4.5}, {0, 0.6, 0}).image(kWidth, kHeight, int(kSamples));
  Result<Scene> scene = b.build();
  INFO(scene.error_text());
  REQUIRE(scene.ok());
  return std::move(scene).value();
}

// A custom primitive of one parameter; line 5 is its body, where a compile error is reported.
std::string blob_source(const std::string& body) {
  return "// type primitive\n// name blob\n// float_params size\n// default size 0.5\n"
         "float blob(vec3 p, float size) { " + body + " }\n";
}

LiveSession make_session(const Scene& scene) {
  Result<LiveSession> s = LiveSession::create(scene, test_options(), session_options());
  INFO(s.error_text());
  REQUIRE(s.ok());
  return std::move(s).value();
}

// The image after `samples` more samples of whatever `renderer` shows now, from a fresh start.
ImageRGBA32F render_fresh_samples(Renderer& renderer, std::uint32_t samples = kSamples) {
  renderer.backend().reset_accumulation();
  Status s = renderer.render(samples);
  INFO(s.error_text());
  REQUIRE(s.ok());
  Result<ImageRGBA32F> image = renderer.read_linear();
  REQUIRE(image.ok());
  return std::move(image).value();
}

// A render of `scene` by a renderer of its own.
ImageRGBA32F render_alone(const Scene& scene, bool generic = false) {
  RendererOptions options = test_options();
  options.generic = generic;
  Result<Renderer> r = Renderer::create(scene, options);
  INFO(r.error_text());
  REQUIRE(r.ok());
  return render_fresh_samples(*r);
}

// Mean absolute difference over the colour channels; NaN when a value is NaN or the sizes differ.
double mean_abs_diff(const ImageRGBA32F& a, const ImageRGBA32F& b) {
  if (a.width != b.width || a.height != b.height) return std::nan("");
  double sum = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    if (i % 4 != 3) sum += std::abs(double(a.pixels[i]) - double(b.pixels[i]));
  return sum / double(a.pixels.size() / 4 * 3);
}

// A twentieth of the difference that noise alone makes between two renders of `scene`.
double tolerance_for(const Scene& scene) {
  Scene reseeded = scene;
  reseeded.render.seed += 1;
  const double noise = mean_abs_diff(render_alone(scene), render_alone(reseeded));
  INFO("noise between two seeds: " << noise);
  REQUIRE(noise > 0);  // two seeds that gave the same image would make the allowance 0
  return noise / 20;
}

// Every event of the session so far, kept by the test.
struct EventLog {
  std::vector<LiveEvent> all;
  void take(LiveSession& s) {
    for (LiveEvent& e : s.take_events()) all.push_back(std::move(e));
  }
  bool has(Kind kind) const {
    for (const LiveEvent& e : all)
      if (e.kind == kind) return true;
    return false;
  }
  const LiveEvent* first(Kind kind) const {
    for (const LiveEvent& e : all)
      if (e.kind == kind) return &e;
    return nullptr;
  }
  std::string text() const {
    std::string out;
    for (const LiveEvent& e : all) out += e.describe() + "\n";
    return out;
  }
};

// Polls as a frame loop would until `kind` is among the events; fails after a bound on the polls
// (24,000 of them, 10 ms apart: far beyond any build here, so only a hang reaches it).
void poll_until(LiveSession& s, EventLog& log, Kind kind) {
  constexpr int kMaxPolls = 24000;
  for (int polls = 0; polls < kMaxPolls && !log.has(kind); ++polls) {
    s.poll();
    log.take(s);
    if (!log.has(kind)) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  INFO(log.text());
  REQUIRE(log.has(kind));
}

// Programs built so far: glslang runs and pipelines.
struct CompileCount {
  std::uint32_t glslang = 0;
  std::size_t pipelines = 0;
};
CompileCount compiles(LiveSession& s) {
  return {s.renderer().backend().stats().spirv_cache.compiled, s.renderer().backend().pipelines_created()};
}

}  // namespace

TEST_CASE("live session: a values-only edit compiles nothing and changes the image") {
  const Scene scene = scene_of(0.6);
  LiveSession live = make_session(scene);
  EventLog log;
  const ImageRGBA32F before = render_fresh_samples(live.renderer());
  const CompileCount start = compiles(live);

  const Scene edited = scene_of(0.35);
  CHECK(live.set_scene(edited) == LiveEdit::Values);
  log.take(live);
  INFO(log.text());
  CHECK(log.has(Kind::ParametersUpdated));
  CHECK_FALSE(live.compiling());
  CHECK(compiles(live).glslang == start.glslang);
  CHECK(compiles(live).pipelines == start.pipelines);
  CHECK(live.scene() == edited);

  const ImageRGBA32F after = render_fresh_samples(live.renderer());
  const double tol = tolerance_for(edited);
  const double err = mean_abs_diff(after, render_alone(edited));
  const double moved = mean_abs_diff(after, before);
  INFO("against a fresh render of the edit: " << err << ", moved by the edit: " << moved << ", allowed " << tol);
  CHECK(err <= tol);
  CHECK(moved > tol);
  // The same values again: nothing to write.
  CHECK(live.set_scene(edited) == LiveEdit::Unchanged);
  test::check_validation_clean(live.renderer().context());
}

TEST_CASE("live session: a structural edit of built-in types shows the generic program at once - then its own kernel") {
  const Scene scene = scene_of(0.6);
  LiveSession live = make_session(scene);
  EventLog log;
  const ImageRGBA32F before = render_fresh_samples(live.renderer(), 1);  // the generic build waits for a sample
  poll_until(live, log, Kind::GenericReady);
  CHECK_FALSE(live.building());
  const CompileCount warm = compiles(live);

  const Scene edited = scene_of(0.6, true);
  CHECK(live.set_scene(edited) == LiveEdit::ShowingGeneric);
  log.take(live);
  CHECK(log.has(Kind::ShowingGeneric));
  CHECK(live.shows_generic());
  CHECK(live.compiling());
  CHECK(live.scene() == edited);
  // Shown at once: nothing compiled, no pipeline built (the generic program was warm).
  CHECK(compiles(live).glslang == warm.glslang);
  CHECK(compiles(live).pipelines == warm.pipelines);
  // What shows is the edited scene in the generic program: as a generic renderer of it renders.
  const double tol = tolerance_for(edited);
  const double generic_err = mean_abs_diff(render_fresh_samples(live.renderer()), render_alone(edited, true));
  INFO("the generic program's image against a generic render of the edit: " << generic_err << ", allowed " << tol);
  CHECK(generic_err <= tol);

  poll_until(live, log, Kind::Swapped);
  INFO(log.text());
  CHECK_FALSE(live.shows_generic());
  CHECK_FALSE(live.compiling());
  CHECK(compiles(live).glslang == warm.glslang + 1);  // its own kernel, once
  CHECK(compiles(live).pipelines == warm.pipelines + 1);
  CHECK(live.scene() == edited);

  const ImageRGBA32F swapped = render_fresh_samples(live.renderer());
  const ImageRGBA32F fresh = render_alone(edited);
  const double err = mean_abs_diff(swapped, fresh);
  const double moved = mean_abs_diff(fresh, render_alone(scene));
  INFO("after the swap against a fresh render of the edit: " << err << "; the edit moved the image by " << moved
       << ", allowed " << tol);
  CHECK(err <= tol);
  CHECK(moved > tol);
  CHECK(before.width == kWidth);
  test::check_validation_clean(live.renderer().context());
}

TEST_CASE("live session: a scene that does not load keeps the old one and says where - a fix recovers") {
  const std::string good =
      save_scene_to_string(scene_of(0.6));  // one key a line: the broken copy's error has a line of its own
  Result<Scene> first = load_scene_from_string(good, "live.json");
  INFO(first.error_text());
  REQUIRE(first.ok());
  LiveSession live = make_session(*first);
  EventLog log;
  const ImageRGBA32F before = render_fresh_samples(live.renderer());

  // The first comma that ends a line removed: a JSON syntax error, which the parser finds at the
  // next line's first token.
  std::string broken = good;
  const std::size_t comma = broken.find(",\n");
  REQUIRE(comma != std::string::npos);
  broken.erase(comma, 1);
  const int line = 2 + int(std::count(good.begin(), good.begin() + std::ptrdiff_t(comma), '\n'));
  CHECK(live.set_scene(load_scene_from_string(broken, "live.json")) == LiveEdit::Refused);
  log.take(live);
  INFO(log.text());
  CHECK(live.in_error());
  const LiveEvent* error = log.first(Kind::Error);
  REQUIRE(error != nullptr);
  REQUIRE_FALSE(error->errors.empty());
  const std::string where = "live.json:" + std::to_string(line) + ":";
  CHECK(error->errors.front().format().find(where) != std::string::npos);
  CHECK(live.scene() == *first);
  // The old scene still renders, as before the error.
  const double tol = tolerance_for(*first);
  const double kept = mean_abs_diff(render_fresh_samples(live.renderer()), before);
  INFO("after the error against before it: " << kept << ", allowed " << tol);
  CHECK(kept <= tol);

  // The fix (with a new radius): recovered, and a values edit.
  Result<Scene> fixed = load_scene_from_string(save_scene_to_string(scene_of(0.35)), "live.json");
  REQUIRE(fixed.ok());
  CHECK(live.set_scene(fixed) == LiveEdit::Values);
  log.take(live);
  CHECK_FALSE(live.in_error());
  CHECK(log.has(Kind::Recovered));
  CHECK(live.scene() == *fixed);
  const double err = mean_abs_diff(render_fresh_samples(live.renderer()), render_alone(*fixed));
  INFO("after the fix against a fresh render of it: " << err << ", allowed " << tol);
  CHECK(err <= tol);
  test::check_validation_clean(live.renderer().context());
}

TEST_CASE("live session: a custom-type edit compiles on the worker - a custom GLSL error is reported at its line") {
  const Scene scene = scene_of(0.6, false, blob_source("return length(p) - size;"));
  LiveSession live = make_session(scene);
  EventLog log;
  render_fresh_samples(live.renderer(), 1);
  // A custom type: no generic program for this scene, so structural edits compile.
  poll_until(live, log, Kind::NoGenericForScene);
  const CompileCount start = compiles(live);

  const Scene edited = scene_of(0.6, false, blob_source("return length(p * vec3(1.0, 1.6, 1.0)) - size;"));
  CHECK(live.set_scene(edited) == LiveEdit::Compiling);
  log.take(live);
  CHECK(log.has(Kind::CompilingInBackground));
  CHECK_FALSE(live.shows_generic());
  CHECK(live.scene() == scene);  // the old scene shows until the kernel is built
  poll_until(live, log, Kind::Swapped);
  CHECK(compiles(live).glslang == start.glslang + 1);
  CHECK(compiles(live).pipelines == start.pipelines + 1);
  CHECK(live.scene() == edited);
  const double tol = tolerance_for(edited);
  const ImageRGBA32F fresh = render_alone(edited);
  const double err = mean_abs_diff(render_fresh_samples(live.renderer()), fresh);
  const double moved = mean_abs_diff(fresh, render_alone(scene));
  INFO("after the swap against a fresh render of the edit: " << err << "; the edit moved the image by " << moved
       << ", allowed " << tol);
  CHECK(err <= tol);
  CHECK(moved > tol);

  // GLSL that glslang refuses (a missing ';'): reported at blob.glsl's line 5; the scene stays.
  log = {};
  const Scene broken = scene_of(0.6, false, blob_source("return length(p) - size"));
  CHECK(live.set_scene(broken) == LiveEdit::Compiling);
  poll_until(live, log, Kind::Error);
  INFO(log.text());
  const LiveEvent* error = log.first(Kind::Error);
  REQUIRE(error != nullptr);
  REQUIRE_FALSE(error->errors.empty());
  CHECK(error->errors.front().format().find("blob.glsl:5:") != std::string::npos);
  CHECK_FALSE(live.compiling());
  CHECK(live.scene() == edited);
  // Its fix compiles and swaps in.
  const Scene fixed = scene_of(0.5, false, blob_source("return length(p) - 0.9 * size;"));
  CHECK(live.set_scene(fixed) == LiveEdit::Compiling);
  poll_until(live, log, Kind::Swapped);
  CHECK(live.scene() == fixed);
  test::check_validation_clean(live.renderer().context());
}

}  // namespace procsdf
