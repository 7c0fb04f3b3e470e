// Custom node types and materials written as annotated GLSL (the grammar of docs/SCENE_FORMAT.md and
// docs/CUSTOM_NODES.md): one file, one type. Parsing turns a file into a row of the node or
// material table; every problem is reported at the file and line that causes it.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "procsdf/diagnostics.h"
#include "procsdf/type_registry.h"

namespace procsdf {

// The text of one custom file and the name diagnostics and #line directives give it.
struct CustomSource {
  std::string file;
  std::string text;
};

struct ParsedCustomType {
  std::string name;  // the `// name` annotation, when there is one (even if the file has errors)
  std::optional<NodeType> node;          // set for a primitive, operation or transform
  std::optional<MaterialType> material;  // set for a material
  Diagnostics errors;                    // empty when node or material is set
};

// Parses one annotated GLSL file. Errors name the file and line: unknown annotations, a missing
// name or type, a name that matches no function, a signature that does not match the declared
// parameters, bad defaults, ranges and bounds.
ParsedCustomType parse_custom_glsl(const std::string& text, const std::string& file);

// The containment scan of a custom file's code (docs/CUSTOM_NODES.md, "What custom code may use"):
// its directives (an #undef of a name it did not #define, #line, #version, #include, #pragma, an
// #extension off the allowed list, conditionals that do not close), its size (tokens per
// statement, bracket nesting, literal array sizes: procsdf/limits.h) and its macro names, each
// problem at the file's line. parse_custom_glsl runs it; `macros` are the names the file
// #defines, which the generator #undefs after the file so they reach no other code.
struct CustomCodeScan {
  std::vector<std::string> macros;
  Diagnostics errors;
};
CustomCodeScan scan_custom_code(const std::string& text, const std::string& file);

// The #extension names a custom file may enable.
const std::vector<std::string>& allowed_custom_extensions();

// Why `name` may not be a custom function's, parameter's or macro's name (a GLSL keyword, `main`,
// a prefix of GLSL's or of the renderer's own code: gl_, sdf_, scene_, ...), or "" when it may.
std::string custom_name_reservation(const std::string& name);

// A registry of the built-in types plus those of `sources`. Every file is parsed (so one pass
// shows every problem); a type defined twice or shadowing a built-in is an error at both places.
// `broken_types` maps the name of each type whose file had errors to that file, so the loader can
// tell a node of that type what happened to its type.
struct CustomTypes {
  std::shared_ptr<TypeRegistry> registry;
  Diagnostics errors;
  std::map<std::string, std::string> broken_types;
};
CustomTypes make_type_registry(const std::vector<CustomSource>& sources);

}  // namespace procsdf
