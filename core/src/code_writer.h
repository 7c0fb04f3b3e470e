// A small writer for generated GLSL that knows which line it is on, records where each line came
// from, and emits the #line directives that make glslang report errors against the scene file,
// a template, or the generated text itself.
#pragma once

#include <string>
#include <vector>

#include "procsdf/compiled_scene.h"

namespace procsdf {

class CodeWriter {
 public:
  explicit CodeWriter(std::string generated_name) : generated_(std::move(generated_name)) {}

  // One line of generated code (no newline inside).
  void line(const std::string& text, const std::string& node = {});
  // A line that belongs to a node of the scene file: glslang reports it at file:line.
  void node_line(const std::string& text, const std::string& file, int file_line,
                 const std::string& node);
  // A whole template or custom file, reported against its own name and lines; `node` names the
  // nodes or materials that use it (custom files), so an error there says whose code it is.
  void template_text(const std::string& name, const std::string& text, const std::string& node = {});

  int current_line() const { return int(origins_.size()) + 1; }
  std::string take_source() { return std::move(source_); }
  std::vector<LineOrigin> take_origins() { return std::move(origins_); }

 private:
  void raw(const std::string& text, LineOrigin origin);
  void resume_generated();

  std::string generated_;
  std::string source_;
  std::vector<LineOrigin> origins_;
};

// A file name as a #line directive may quote it.
std::string line_directive_name(const std::string& file);
// A user's text (a node name) as it may stand in a // comment: control characters, which would end
// the comment (a newline) and let the rest of the name become code, are replaced by '?'.
std::string comment_text(const std::string& text);

}  // namespace procsdf
