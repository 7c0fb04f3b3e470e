// The GLSL templates of glsl_templates/, embedded into the binary at build time.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace procsdf {

struct EmbeddedTemplate {
  const char* name;  // path relative to glsl_templates/, e.g. "nodes/sphere.glsl"
  const char* text;
};

const std::vector<EmbeddedTemplate>& embedded_glsl_templates();

// The text of a template by name, or nullptr when there is none.
const char* find_glsl_template(std::string_view name);

}  // namespace procsdf
