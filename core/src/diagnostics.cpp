// Formatting of located diagnostics: "file:line: node 'name': message".
#include "procsdf/diagnostics.h"

namespace procsdf {

std::string Diagnostic::format() const {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) out += ":" + std::to_string(line);
    out += ": ";
  } else if (line > 0) {
    out += "line " + std::to_string(line) + ": ";
  }
  if (severity == Severity::Warning) out += "warning: ";
  if (!node.empty()) out += subject + " '" + node + "': ";
  out += message;
  return out;
}

std::string format_diagnostics(const Diagnostics& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) {
    if (!out.empty()) out += '\n';
    out += d.format();
  }
  return out;
}

}  // namespace procsdf
