// An animation: one renderer, one compile; each frame moves the ball (a parameter edit, i.e. a
// buffer write) and writes the next PNG of a sequence.
//   animation OUT-####.png [FRAMES [WIDTH HEIGHT]]
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <procsdf/procsdf.h>

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: animation OUT-####.png [FRAMES [WIDTH HEIGHT]]\n"), 2;
  const int frames = argc > 2 ? std::atoi(argv[2]) : 24;
  const int width = argc > 4 ? std::atoi(argv[3]) : 320, height = argc > 4 ? std::atoi(argv[4]) : 240;

  procsdf::SceneBuilder b;
  b.sphere("ball", 0.5).translate("lifted", "ball", {0, 0.5, 0}).plane("floor", {0, 1, 0}, 0);
  b.diffuse("clay", {0.2, 0.4, 0.8}).diffuse("ground", {0.6, 0.6, 0.6});
  b.object("ball_obj", "lifted", "clay").object("floor_obj", "floor", "ground");
  b.camera({0, 1.2, 4.5}, {0, 0.8, 0}).image(width, height, 8);
  procsdf::Result<procsdf::Scene> scene = b.build();
  if (!scene) return std::fprintf(stderr, "%s\n", scene.error_text().c_str()), 1;
  procsdf::Result<procsdf::Renderer> renderer = procsdf::Renderer::create(*scene);
  if (!renderer) return std::fprintf(stderr, "%s\n", renderer.error_text().c_str()), 1;

  for (int frame = 0; frame < frames; ++frame) {
    const double t = frames > 1 ? double(frame) / (frames - 1) : 0.0;  // 0..1 over the sequence
    const double height_now = 0.5 + 0.8 * std::abs(std::sin(3.14159265358979 * t));  // one bounce
    procsdf::Status status = renderer->set_parameter("lifted", "offset", {0, height_now, 0});
    if (status) status = renderer->render();
    const std::string path = procsdf::frame_path(argv[1], frame);
    if (status) status = renderer->save(path);
    if (!status) return std::fprintf(stderr, "frame %d: %s\n", frame, status.error_text().c_str()), 1;
    std::fprintf(stderr, "%s\n", path.c_str());
  }
}
