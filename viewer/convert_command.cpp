// procsdf convert IN -o OUT.json: a scene (a ProcSDF project, or one of ours) written in our JSON
// format, with the GLSL of its custom types in files beside it.
#include <cstdio>
#include <string>

#include "cli_args.h"
#include "commands.h"
#include "load_flags.h"
#include "procsdf/file_output.h"
#include "procsdf/scene_io.h"

namespace procsdf::cli {

int convert_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  const auto out = args.take("--output", "-o");
  const LoadOptions load_options = take_load_flags(args);
  if (!args.error().empty()) {
    std::fprintf(stderr, "procsdf convert: %s\n", args.error().c_str());
    return 2;
  }
  if (args.rest().size() != 1 || !out) {
    std::fprintf(stderr, "usage: procsdf convert IN.procsdf -o OUT.json [--no-custom-code] [--allow-custom-outside]\n");
    return 2;
  }
  if (Status s = check_output_path(*out, {".json"}, "the converted scene"); !s) {
    std::fprintf(stderr, "%s\n", s.error_text().c_str());
    return 2;
  }
  // An output over the input is refused here by name, before the project is even read (the
  // library refuses it again, with the custom files, before writing anything).
  if (Status s = check_outputs_apart({{*out, "the converted scene"}}, {{args.rest()[0], "the input"}}); !s) {
    std::fprintf(stderr, "%s\n", s.error_text().c_str());
    return 2;
  }
  Result<Scene> scene = load_scene_file(args.rest()[0], load_options);
  if (!scene) {
    std::fprintf(stderr, "%s\n", scene.error_text().c_str());
    return 1;
  }
  if (!scene->warnings.empty()) std::fprintf(stderr, "%s\n", format_diagnostics(scene->warnings).c_str());
  Result<std::vector<std::string>> written = save_scene_with_custom_code(*scene, *out);
  if (!written) {
    std::fprintf(stderr, "%s\n", written.error_text().c_str());
    return 1;
  }
  for (const std::string& f : *written) std::fprintf(stderr, "wrote %s\n", f.c_str());
  return 0;
}

}  // namespace procsdf::cli
