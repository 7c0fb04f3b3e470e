// Lookup of embedded GLSL templates by name.
#include "procsdf/glsl_templates.h"

namespace procsdf {

const char* find_glsl_template(std::string_view name) {
  for (const EmbeddedTemplate& t : embedded_glsl_templates())
    if (name == t.name) return t.text;
  return nullptr;
}

}  // namespace procsdf
