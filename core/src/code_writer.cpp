// See code_writer.h.
#include "code_writer.h"

namespace procsdf {

std::string line_directive_name(const std::string& file) {
  std::string out;
  for (char c : file) out += (c == '"' || c == '\\' || c == '\n' || c == '\r') ? '_' : c;
  return out.empty() ? "scene" : out;
}

std::string comment_text(const std::string& text) {
  std::string out = text;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return out;
}

void CodeWriter::raw(const std::string& text, LineOrigin origin) {
  source_ += text;
  source_ += '\n';
  origins_.push_back(std::move(origin));
}

void CodeWriter::resume_generated() {
  // The directive names the line that follows it, so generated lines keep their true numbers.
  const int next = current_line() + 1;
  raw("#line " + std::to_string(next) + " \"" + generated_ + "\"", {generated_, current_line(), {}});
}

void CodeWriter::line(const std::string& text, const std::string& node) {
  raw(text, {generated_, current_line(), node});
}

void CodeWriter::node_line(const std::string& text, const std::string& file, int file_line,
                           const std::string& node) {
  if (file_line <= 0) {
    line(text, node);
    return;
  }
  const std::string name = line_directive_name(file);
  raw("#line " + std::to_string(file_line) + " \"" + name + "\"", {generated_, current_line(), node});
  raw(text, {name, file_line, node});
  resume_generated();
}

void CodeWriter::template_text(const std::string& name, const std::string& text, const std::string& node) {
  const std::string directive_name = line_directive_name(name);
  raw("#line 1 \"" + directive_name + "\"", {generated_, current_line(), {}});
  int n = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    raw(text.substr(start, end - start), {directive_name, ++n, node});
    start = end + 1;
  }
  resume_generated();
}

}  // namespace procsdf
