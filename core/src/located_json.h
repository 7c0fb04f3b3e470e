// JSON parsing that remembers where each value came from. nlohmann-json's DOM keeps no source
// positions, so a SAX handler builds the document and records, for every JSON pointer, the line of
// the key that named it and the line where the value itself starts (they differ when a value sits
// on the line after its key). It also rejects duplicate keys, which the DOM would silently merge
// (a duplicate node name must be an error, not a lost node).
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "procsdf/diagnostics.h"

namespace procsdf {

using Json = nlohmann::ordered_json;

struct LocatedJson {
  Json root;
  // JSON pointer ("/nodes/ball/radius") -> 1-based line of its key (of the value itself for array
  // elements and the root): where to point for an unknown key or a problem with a whole object.
  std::map<std::string, int> lines;
  // JSON pointer -> 1-based line where the value starts: where to point for a wrong value.
  std::map<std::string, int> value_lines;

  int line_of(const std::string& pointer) const {
    auto it = lines.find(pointer);
    return it == lines.end() ? 0 : it->second;
  }
  int value_line_of(const std::string& pointer) const {
    auto it = value_lines.find(pointer);
    return it == value_lines.end() ? line_of(pointer) : it->second;
  }
};

// Where a failed parse stopped, so a caller can word the error in its own terms (a duplicate key
// in "nodes" is a duplicate node name) and name the node it happened in.
struct JsonFailure {
  std::vector<std::string> path;  // keys and indices, unescaped, of the value being read
  std::string duplicate_key;      // set when the failure is a key repeated in the object at `path`
  int first_line = 0;             // the line of that key's first appearance
};

// On failure the diagnostic names the file and line; `failure`, when given, says where.
Result<LocatedJson> parse_located_json(const std::string& text, const std::string& file_name,
                                       JsonFailure* failure = nullptr);

// Escapes a key for use inside a JSON pointer (RFC 6901: "~" -> "~0", "/" -> "~1").
std::string json_pointer_token(const std::string& key);

}  // namespace procsdf
