// Loading and saving scene files (format of SCENE_FORMAT.md). Every error names the file, the line,
// the node and what was expected; unknown keys are errors that list the valid names.
#pragma once

#include <string>

#include "procsdf/scene.h"

namespace procsdf {

// Parses `text` as a scene; `file_name` is only used in diagnostics and to resolve custom paths.
Result<Scene> load_scene_from_string(const std::string& text, const std::string& file_name = "<string>");
Result<Scene> load_scene_file(const std::string& path);

// Writes every field (defaults made explicit) in a stable order; load(save(s)) == s.
std::string save_scene_to_string(const Scene& scene);
Status save_scene_file(const Scene& scene, const std::string& path);

// The camera as the scene file's block, on one line: `"camera": {"position": [...], ...}`, ready
// to paste into a scene (the viewer prints it for the camera a user has orbited to).
std::string camera_to_json(const Camera& camera);

}  // namespace procsdf
