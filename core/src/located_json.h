// JSON parsing that remembers where each value came from. nlohmann-json's DOM keeps no source
// positions, so a SAX handler builds the document and records, for every JSON pointer, the line of
// the key or value that made it. It also rejects duplicate keys, which the DOM would silently merge
// (a duplicate node name must be an error, not a lost node).
#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "procsdf/diagnostics.h"

namespace procsdf {

using Json = nlohmann::ordered_json;

struct LocatedJson {
  Json root;
  std::map<std::string, int> lines;  // JSON pointer ("/nodes/ball/radius") -> 1-based line

  int line_of(const std::string& pointer) const {
    auto it = lines.find(pointer);
    return it == lines.end() ? 0 : it->second;
  }
};

Result<LocatedJson> parse_located_json(const std::string& text, const std::string& file_name);

// Escapes a key for use inside a JSON pointer (RFC 6901: "~" -> "~0", "/" -> "~1").
std::string json_pointer_token(const std::string& key);

}  // namespace procsdf
