// procsdf schema: the scene file's JSON Schema, generated from the node table and the scene
// fields, so `procsdf schema > docs/scene.schema.json` regenerates the copy editors point at.
#include <cstdio>
#include <string>

#include "cli_args.h"
#include "commands.h"
#include "procsdf/scene_schema.h"

namespace procsdf::cli {

int schema_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  if (!args.rest().empty()) {
    std::fprintf(stderr, "procsdf schema: unexpected argument '%s'\nusage: procsdf schema > scene.schema.json\n",
                 args.rest()[0].c_str());
    return 2;
  }
  const std::string schema = scene_schema_json();
  std::fwrite(schema.data(), 1, schema.size(), stdout);
  return std::fflush(stdout) == 0 ? 0 : 1;
}

}  // namespace procsdf::cli
