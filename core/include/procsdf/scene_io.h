// Loading and saving scene files (format of docs/SCENE_FORMAT.md). Every error names the file, the line,
// the node and what was expected; unknown keys are errors that list the valid names.
#pragma once

#include <string>

#include "procsdf/custom_types.h"
#include "procsdf/file_output.h"
#include "procsdf/load_options.h"
#include "procsdf/scene.h"

namespace procsdf {

// Parses `text` as a scene; `file_name` is used in diagnostics and to resolve the paths of the
// scene's "custom" list (relative to its directory).
Result<Scene> load_scene_from_string(const std::string& text, const std::string& file_name = "<string>");
// The same with custom node types and materials given as text, in addition to the scene's own
// "custom" files (for programs that generate their GLSL, and for tests).
Result<Scene> load_scene_from_string(const std::string& text, const std::string& file_name,
                                     const std::vector<CustomSource>& custom_sources);
// The same under `options` (load_options.h): whether the scene may bring custom code, and from
// where. The two overloads above use the default options.
Result<Scene> load_scene_from_string(const std::string& text, const std::string& file_name,
                                     const std::vector<CustomSource>& custom_sources,
                                     const LoadOptions& options);
// Loads a scene file: our JSON format, or a ProcSDF project (by its .procsdf extension or its
// content), which is converted by import_procsdf (procsdf_import.h). A file larger than
// limits::kMaxSceneFileBytes (procsdf/limits.h) is refused before it is read.
Result<Scene> load_scene_file(const std::string& path, const LoadOptions& options = {});

// Writes every field (defaults made explicit) in a stable order; load(save(s)) == s.
std::string save_scene_to_string(const Scene& scene);
// Written through a temporary file and a rename (procsdf/file_output.h).
Status save_scene_file(const Scene& scene, const std::string& path);

// A hash of everything that decides a scene's pixels: its saved JSON (structure, values, camera,
// render block) and the code of its custom types, as 16 hex digits. Parts of one render carry it
// in their sidecars, so merge can refuse parts of another scene.
std::string scene_hash(const Scene& scene);

// The files a loaded scene was read from: its own file and its custom files (none for a scene
// built in code), for commands that must not write over them (check_outputs_apart).
std::vector<NamedPath> scene_input_files(const Scene& scene);

// Saves a scene together with the GLSL of its custom types (an imported .procsdf embeds it): each
// custom type's text goes to <stem>_custom/<type>.glsl beside `path`, and the saved "custom" list
// names those files, so the JSON loads back with the same types. Nothing is written when one of
// those files, or `path`, is a file the scene was read from. Returns the files written.
Result<std::vector<std::string>> save_scene_with_custom_code(const Scene& scene, const std::string& path);

// The camera as the scene file's block, on one line: `"camera": {"position": [...], ...}`, ready
// to paste into a scene (the viewer prints it for the camera a user has orbited to).
std::string camera_to_json(const Camera& camera);

}  // namespace procsdf
