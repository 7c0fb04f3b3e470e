// The importer of ProcSDF's own project files (.procsdf, described in docs/PROCSDF_V1_FORMAT.md): a
// project becomes a Scene of our model that renders as ProcSDF meant it to look. The mappings and
// every clamp are documented in docs/PROCSDF_IMPORT.md; values that cannot mean what they say
// become Severity::Warning diagnostics in Scene::warnings.
#pragma once

#include <string>

#include "procsdf/load_options.h"
#include "procsdf/scene.h"

namespace procsdf {

// Whether a file is a ProcSDF project: by its .procsdf extension, or by content (ProcSDF's
// "nodeGraphSettings" section where our format has "nodes").
bool is_procsdf_project(const std::string& path, const std::string& text);

// Converts a project. Errors name the file, the line and the ProcSDF node ("node 21
// (Mandelbulb)"); embedded custom code is parsed as custom types whose diagnostics name
// "<project>[<embedded file>]". load_scene_file calls this for .procsdf files.
// With options.allow_custom_code false, a project that embeds custom code is refused, each
// embedded file named at its line.
Result<Scene> import_procsdf(const std::string& text, const std::string& file_name,
                             const LoadOptions& options = {});

}  // namespace procsdf
