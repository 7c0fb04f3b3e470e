// The smallest embedding: build a scene in code, render it with a progress line, save a PNG.
//   minimal OUT.png [WIDTH HEIGHT]
#include <cstdio>
#include <cstdlib>

#include <procsdf/procsdf.h>

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: minimal OUT.png [WIDTH HEIGHT]\n"), 2;
  procsdf::SceneBuilder b;
  b.sphere("ball", 0.6).translate("lifted", "ball", {0, 0.6, 0}).plane("floor", {0, 1, 0}, 0);
  b.diffuse("clay", {0.8, 0.3, 0.2}).diffuse("ground", {0.6, 0.6, 0.6});
  b.object("ball_obj", "lifted", "clay").object("floor_obj", "floor", "ground");
  b.camera({0, 1.2, 4.5}, {0, 0.6, 0}).image(argc > 3 ? std::atoi(argv[2]) : 320, argc > 3 ? std::atoi(argv[3]) : 240, 16);

  procsdf::Result<procsdf::Scene> scene = b.build();  // or procsdf::load_scene_file("scene.json")
  if (!scene) return std::fprintf(stderr, "%s\n", scene.error_text().c_str()), 1;
  procsdf::Result<procsdf::Renderer> renderer = procsdf::Renderer::create(*scene);
  if (!renderer) return std::fprintf(stderr, "%s\n", renderer.error_text().c_str()), 1;

  procsdf::RenderCallbacks callbacks;
  callbacks.progress = [](unsigned done, unsigned total) { std::fprintf(stderr, "\r%u/%u samples", done, total); };
  procsdf::Status status = renderer->render(0, callbacks);  // 0: the scene's samples
  if (status) status = renderer->save(argv[1]);
  if (!status) return std::fprintf(stderr, "\n%s\n", status.error_text().c_str()), 1;
  std::fprintf(stderr, "\n%s on %s\n", argv[1], renderer->device_name().c_str());
}
