// What a scene file may bring in with it. Custom nodes and materials are GLSL that is compiled and
// run on the device, so a scene from someone else is code from someone else: these options let a
// program (and `procsdf --no-custom-code`) load such a scene as data only. docs/ROBUSTNESS.md,
// "Untrusted scenes", says what each protects against and what it does not.
#pragma once

namespace procsdf {

struct LoadOptions {
  // false: a scene that lists custom files ("custom") or a .procsdf project that embeds custom
  // code is refused, each entry named at its file and line; nothing of it is read or parsed.
  // Custom sources a program passes in code (load_scene_from_string's custom_sources, the
  // SceneBuilder) are the program's own and are not affected.
  bool allow_custom_code = true;
  // false: every "custom" entry must resolve (symbolic links followed) to a file inside the scene
  // file's folder or below it; an absolute path or a "../" that leads out is refused.
  bool allow_custom_outside = false;
};

}  // namespace procsdf
