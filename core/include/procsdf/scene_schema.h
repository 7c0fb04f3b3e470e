// The JSON Schema of the scene file (docs/SCENE_FORMAT.md), generated from the tables the loader
// reads: the node and material rows and the camera, world and render fields. Editors complete and
// check scene files with it; docs/scene.schema.json is its text, `procsdf schema` prints it.
#pragma once

#include <string>

namespace procsdf {

// The schema (JSON Schema draft-07) as indented JSON text ending in a newline. Built-in node and
// material types get their exact parameters; any other type name is taken as a custom type and
// checked loosely (its parameters live in a GLSL file no schema can see).
std::string scene_schema_json();

}  // namespace procsdf
