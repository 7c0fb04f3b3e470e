// Live editing from code: a LiveSession shows each new scene as soon as it can, as `procsdf view`
// does for an edited file. Here a second ball joins the scene while the image converges: the
// generic program shows it at once, and the scene's own kernel, built on the session's worker
// thread, takes over when ready. The program's loop renders, polls and prints what happened.
//   live_edit OUT.png [WIDTH HEIGHT]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include <procsdf/procsdf.h>

namespace {

procsdf::Result<procsdf::Scene> scene_with(bool second_ball, int width, int height) {
  procsdf::SceneBuilder b;
  b.sphere("ball", 0.5).translate("lifted", "ball", {0, 0.5, 0}).plane("floor", {0, 1, 0}, 0);
  b.diffuse("clay", {0.2, 0.4, 0.8}).diffuse("ground", {0.6, 0.6, 0.6});
  b.object("ball_obj", "lifted", "clay").object("floor_obj", "floor", "ground");
  if (second_ball) b.sphere("ball2", 0.3).translate("lifted2", "ball2", {0.9, 0.3, 0}).object("ball2_obj", "lifted2", "clay");
  b.camera({0, 1.2, 4.5}, {0, 0.6, 0}).image(width, height, 8);
  return b.build();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: live_edit OUT.png [WIDTH HEIGHT]\n"), 2;
  const int width = argc > 3 ? std::atoi(argv[2]) : 320, height = argc > 3 ? std::atoi(argv[3]) : 240;
  procsdf::Result<procsdf::Scene> first = scene_with(false, width, height);
  if (!first) return std::fprintf(stderr, "%s\n", first.error_text().c_str()), 1;
  procsdf::Result<procsdf::LiveSession> live = procsdf::LiveSession::create(*first);
  if (!live) return std::fprintf(stderr, "%s\n", live.error_text().c_str()), 1;

  // One turn of a program's frame loop: a sample while the worker leaves the device queue free,
  // then the session's news. Returns false when the device failed.
  bool generic_settled = false;  // the generic program is ready, or cannot be had here
  auto frame = [&] {
    if (!live->building()) {
      if (procsdf::Status s = live->renderer().render(1); !s)
        return std::fprintf(stderr, "%s\n", s.error_text().c_str()), false;
    }
    live->poll();
    for (const procsdf::LiveEvent& e : live->take_events()) {
      std::fprintf(stderr, "%s\n", e.describe().c_str());
      using Kind = procsdf::LiveEvent::Kind;
      if (e.kind == Kind::GenericReady || e.kind == Kind::GenericUnavailable || e.kind == Kind::NoGenericForScene)
        generic_settled = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return true;
  };
  while (!generic_settled)
    if (!frame()) return 1;

  procsdf::Result<procsdf::Scene> second = scene_with(true, width, height);
  if (!second) return std::fprintf(stderr, "%s\n", second.error_text().c_str()), 1;
  live->set_scene(*second);  // shown at once by the generic program where it is ready
  while (live->compiling())  // until the own kernel is swapped in
    if (!frame()) return 1;
  for (const procsdf::LiveEvent& e : live->take_events()) std::fprintf(stderr, "%s\n", e.describe().c_str());
  if (live->in_error()) return 1;

  procsdf::Status status = live->renderer().render();  // the scene's render.samples more
  if (status) status = live->renderer().save(argv[1]);
  if (!status) return std::fprintf(stderr, "%s\n", status.error_text().c_str()), 1;
  std::fprintf(stderr, "%s: %u samples\n", argv[1], live->renderer().samples_done());
}
