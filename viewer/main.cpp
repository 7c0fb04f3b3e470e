// procsdf: the command line. Dispatches to the subcommands; each returns the process exit code
// and prints its own diagnostics (the library itself never prints).
#include <cstdio>
#include <string>

#include "commands.h"
#include "load_flags.h"

namespace {

void usage(std::FILE* out) {
  std::fputs(
      "usage: procsdf <command> [options]\n"
      "\n"
      "commands:\n"
      "  render SCENE -o OUT.png   render a scene (.json) to a PNG (or .hdr, linear)\n"
      "      --width W --height H  image size (default: the scene's render block)\n"
      "      --samples N --seed S  samples per pixel and sampler seed (default: the scene's)\n"
      "      --device D            Vulkan device: index or part of its name (see `devices`)\n"
      "      --tile-size N         tile size in pixels (default 256)\n"
      "      --crop X0,Y0,X1,Y1    render only these pixels (a part, for merge; docs/DISTRIBUTED.md)\n"
      "      --tile I/N            render part I (from 0) of N bands of rows (a part, for merge)\n"
      "      --frames A:B          render frames A..B; '#'s in OUT become the frame number\n"
      "      --animate N.P=V0:V1   move parameter P of node N from V0 (frame A) to V1 (frame B)\n"
      "      --frame F             render only frame F of --frames A:B (one task per frame)\n"
      "      --dump-shader PATH    also write the generated GLSL compute shader\n"
      "      --validation          enable the Vulkan validation layer when installed\n"
      "      --quiet               no progress line\n"
      "      --progress            a progress line per pass even when stderr is not a terminal\n"
      "      --timings             print compile, first-dispatch and device times\n"
      "      --accept-loop-limit   exit 0 even when the device's loop limit cut work short (else 1)\n"
      "      --no-cache            compile with glslang even if the SPIR-V disk cache has the shader\n"
      "      --generic             render with the generic program: the one kernel for every scene of\n"
      "                            built-in types, which takes the graph as data (a preview's kernel)\n"
      "      --view V              beauty (default), normals, depth, steps or albedo\n"
      "      --exposure STOPS      override the scene's exposure (8-bit outputs)\n"
      "      --tonemap clamp|filmic  override the scene's tone map (8-bit outputs)\n"
      "      Ctrl-C stops and writes the samples so far (exit 130); a second Ctrl-C exits at once\n"
      "  view SCENE                open a window that refines the image and follows edits to SCENE\n"
      "      --width W --height H  window size (default: the scene's render block)\n"
      "      --max-samples N       stop refining at N samples per pixel (default: the scene's)\n"
      "      --device D            Vulkan device, as for render\n"
      "      --validation          enable the Vulkan validation layer when installed\n"
      "  merge -o OUT.png PARTS... assemble the parts of render --crop / --tile into one image\n"
      "  devices                   list the Vulkan devices and which one is chosen by default\n"
      "  nodes                     print the built-in node types and materials (Markdown)\n"
      "  convert IN -o OUT.json    a ProcSDF project (.procsdf) or scene as our JSON, custom GLSL beside it\n"
      "  check FILE.glsl           sample a custom primitive on the device: NaN, Lipschitz, exactness, bounds\n"
      "      --region R --points N --param NAME=V  (see procsdf check --help)\n"
      "  bench [--suite DIR] [--quick [--each-switch]] [--csv OUT.csv] [--plot OUT.svg] [--no-cache]\n"
      "                            time against error over a suite of scenes (samples/bench)\n"
      "\n"
      "render, view, convert, bench and check also take (docs/ROBUSTNESS.md, \"Untrusted scenes\"):\n",
      out);
  std::fputs(procsdf::cli::kLoadFlagsUsage, out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string command = argv[1];
  if (command == "render") return procsdf::cli::render_command(argc, argv);
  if (command == "view") return procsdf::cli::view_command(argc, argv);
  if (command == "devices") return procsdf::cli::devices_command(argc, argv);
  if (command == "nodes") return procsdf::cli::nodes_command(argc, argv);
  if (command == "bench") return procsdf::cli::bench_command(argc, argv);
  if (command == "merge") return procsdf::cli::merge_command(argc, argv);
  if (command == "convert") return procsdf::cli::convert_command(argc, argv);
  if (command == "check") return procsdf::cli::check_command(argc, argv);
  if (command == "-h" || command == "--help" || command == "help") {
    usage(stdout);
    return 0;
  }
  std::fprintf(stderr, "procsdf: unknown command '%s'\n\n", command.c_str());
  usage(stderr);
  return 2;
}
