// procsdf merge: assembles the parts written by `render --crop` / `render --tile I/N` (PNG, HDR or PFM
// images with sidecars) into the full image, byte for byte, refusing parts that do not belong
// together.
#include <cstdio>
#include <string>
#include <vector>

#include "cli_args.h"
#include "commands.h"
#include "procsdf/file_output.h"
#include "procsdf/image.h"
#include "procsdf/image_parts.h"

namespace procsdf::cli {

int merge_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  const auto out_path = args.take("--output", "-o");
  MergeOptions options;
  options.allow_mixed_devices = args.flag("--mixed-devices");
  if (!args.error().empty()) {
    std::fprintf(stderr, "procsdf merge: %s\n", args.error().c_str());
    return 2;
  }
  std::vector<std::string> parts;
  for (const std::string& a : args.rest()) {
    if (a.size() > 1 && a[0] == '-') {
      std::fprintf(stderr, "procsdf merge: unknown option '%s'\n", a.c_str());
      return 2;
    }
    parts.push_back(a);
  }
  if (!out_path || parts.empty()) {
    std::fprintf(stderr, "usage: procsdf merge -o FULL.png PART.png... (or .hdr, .pfm parts into the same) [--mixed-devices]\n");
    return 2;
  }
  if (Status s = check_output_path(*out_path, image_extensions(), "the merged image"); !s) {
    for (const Diagnostic& d : s.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
    return 2;
  }
  Status merged = merge_parts(parts, *out_path, options);
  if (!merged) {
    for (const Diagnostic& d : merged.errors()) std::fprintf(stderr, "%s\n", d.format().c_str());
    return 1;
  }
  std::fprintf(stderr, "%s: merged %zu parts\n", out_path->c_str(), parts.size());
  return 0;
}

}  // namespace procsdf::cli
