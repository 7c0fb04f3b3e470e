// A custom node from a string: a GLSL function with the annotations of docs/SCENE_FORMAT.md ("Custom
// nodes and materials") becomes a node type of this scene only, used like a built-in one.
//   custom_node OUT.png [WIDTH HEIGHT]

#include <cstdio>
#include <cstdlib>

#include <procsdf/procsdf.h>

static const char* kGyroid = R"(// type primitive
// name gyroid_shell
// float_params scale thickness
// default scale 6
// default thickness 0.05
// lipschitz 2
// bounding_sphere 1
float gyroid_shell(vec3 p, float scale, float thickness) {
    vec3 q = p * scale;
    float g = dot(sin(q), cos(q.yzx)) / scale;
    return max(abs(g) - thickness, length(p) - 1.0);
}
)";

int main(int argc, char** argv) {
  if (argc < 2) return std::fprintf(stderr, "usage: custom_node OUT.png [WIDTH HEIGHT]\n"), 2;
  procsdf::SceneBuilder b;
  b.custom("gyroid.glsl", kGyroid);  // registers the type "gyroid_shell" for this scene
  b.node("shell", "gyroid_shell").param("scale", 6.0).param("thickness", 0.03);
  b.diffuse("clay", {0.8, 0.5, 0.2}).object("shell_obj", "shell", "clay");
  b.camera({0, 1.5, 3.5}, {0, 0, 0}).image(argc > 3 ? std::atoi(argv[2]) : 320, argc > 3 ? std::atoi(argv[3]) : 240, 16);
  procsdf::Result<procsdf::Scene> scene = b.build();  // a GLSL error is reported at gyroid.glsl:N
  if (!scene) return std::fprintf(stderr, "%s\n", scene.error_text().c_str()), 1;
  procsdf::Result<procsdf::Renderer> renderer = procsdf::Renderer::create(*scene);
  if (!renderer) return std::fprintf(stderr, "%s\n", renderer.error_text().c_str()), 1;
  procsdf::Status status = renderer->render();
  if (status) status = renderer->save(argv[1]);
  if (!status) return std::fprintf(stderr, "%s\n", status.error_text().c_str()), 1;
}
