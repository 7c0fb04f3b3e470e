// procsdf: the command line. Dispatches to the subcommands; each returns the process exit code
// and prints its own diagnostics (the library itself never prints).
#include <cstdio>
#include <string>

#include "commands.h"
#include "load_flags.h"
#include "procsdf/vk/context.h"

namespace {

// Each command's usage, as `procsdf COMMAND --help` prints it and `procsdf --help` lists them all.
struct CommandHelp {
  const char* name;
  const char* text;
  bool loads_scenes;  // takes the flags of load_flags.h
};

const CommandHelp kCommands[] = {
    {"render",
     "  render SCENE -o OUT.png   render a scene (.json or .procsdf) to a PNG (or .hdr, .pfm: linear)\n"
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
     "      --quiet               no progress and no summary line: only warnings and errors\n"
     "      --progress            a progress line per pass even when stderr is not a terminal\n"
     "      --timings             print compile, first-dispatch and device times\n"
     "      --accept-loop-limit   exit 0 even when the device's loop limit cut work short (else 1)\n"
     "      --no-cache            compile with glslang even if the SPIR-V disk cache has the shader\n"
     "      --no-sky-pass         no sky pass: the path tracer takes every pixel (the same image; for\n"
     "                            measuring what the pass gains)\n"
     "      --generic             render with the generic program: the one kernel for every scene of\n"
     "                            built-in types, which takes the graph as data (a preview's kernel)\n"
     "      --view V              beauty (default), normals, depth, steps or albedo\n"
     "      --exposure STOPS      override the scene's exposure (8-bit outputs)\n"
     "      --tonemap clamp|filmic  override the scene's tone map (8-bit outputs)\n"
     "      Outputs are checked before the work and never replace an input. Ctrl-C stops and writes\n"
     "      the samples so far (exit 130); a second Ctrl-C a second later ends it at once, unwritten\n",
     true},
    {"view",
     "  view SCENE                open a window that refines the image and follows edits to SCENE\n"
     "      --width W --height H  window size (default: the scene's render block)\n"
     "      --max-samples N       stop refining at N samples per pixel (default: the scene's)\n"
     "      --device D            Vulkan device, as for render\n"
     "      --validation          enable the Vulkan validation layer when installed\n",
     true},
    {"merge",
     "  merge -o OUT.png PARTS... assemble the parts of render --crop / --tile into one image: PNG\n"
     "                            parts into a .png, HDR into a .hdr, PFM into a .pfm, byte for byte;\n"
     "                            parts of another scene, frame, seed or device are refused\n"
     "      --mixed-devices       take parts rendered on different devices\n",
     false},
    {"devices", "  devices                   list the Vulkan devices and which one is chosen by default\n", false},
    {"nodes", "  nodes                     print the built-in node types and materials (Markdown)\n", false},
    {"schema",
     "  schema                    print the scene file's JSON Schema (docs/scene.schema.json), for editors\n",
     false},
    {"convert",
     "  convert IN -o OUT.json    a ProcSDF project (.procsdf) or scene as our JSON, custom GLSL beside it\n",
     true},
    {"check",
     "  check FILE.glsl           sample a custom primitive on the device: NaN, Lipschitz, exactness, bounds\n"
     "      --region R            sample over [-R, R]^3 (default: its declared bounds grown by 25%, else 2)\n"
     "      --points N            a jittered N^3 grid (default 32)\n"
     "      --param NAME=V        a parameter's value (NAME=X,Y,Z for a vec3), repeatable\n"
     "      --device D            Vulkan device, as for render\n"
     "      exits 1 when a declared property does not hold\n",
     true},
    {"bench",
     "  bench [--suite DIR] [--quick [--each-switch]] [--scaling-only | --fixed-cost-only] [--csv OUT.csv]\n"
     "        [--plot OUT.svg] [--no-cache]\n"
     "                            time against error over a suite of scenes (samples/bench)\n"
     "      --device D            Vulkan device, as for render\n",
     true},
};

void usage(std::FILE* out) {
  std::fputs("usage: procsdf <command> [options]\n       procsdf --version\n\ncommands:\n", out);
  for (const CommandHelp& c : kCommands) std::fputs(c.text, out);
  std::fputs("\nrender, view, convert, bench and check also take (docs/ROBUSTNESS.md, \"Untrusted scenes\"):\n", out);
  std::fputs(procsdf::cli::kLoadFlagsUsage, out);
  std::fputs("\n`procsdf COMMAND --help` shows one command's options.\n", out);
}

// The version, and the Vulkan device a render would use with its driver (or why there is none).
int version() {
  std::printf("procsdf %s\n", PROCSDF_VERSION);
  auto devices = procsdf::vk::list_vulkan_devices();
  if (!devices) {
    std::printf("Vulkan: %s\n", devices.error_text().c_str());
    return 0;
  }
  auto context = procsdf::vk::VulkanContext::create({});
  if (!context) {
    std::printf("Vulkan device: none usable: %s\n", context.error_text().c_str());
    return 0;
  }
  for (const procsdf::vk::DeviceInfo& d : *devices)
    if (d.index == (*context)->device().index)
      std::printf("Vulkan device: %s (%s, driver %s)\n", d.name.c_str(), d.type.c_str(), d.driver.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string command = argv[1];
  if (command == "-h" || command == "--help" || command == "help") {
    usage(stdout);
    return 0;
  }
  if (command == "--version" || command == "-V" || command == "version") return version();
  for (const CommandHelp& c : kCommands) {
    if (command != c.name) continue;
    for (int i = 2; i < argc; ++i)
      if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
        std::printf("usage: procsdf %s", c.text + 2);
        if (c.loads_scenes) std::fputs(procsdf::cli::kLoadFlagsUsage, stdout);
        return 0;
      }
  }
  if (command == "render") return procsdf::cli::render_command(argc, argv);
  if (command == "view") return procsdf::cli::view_command(argc, argv);
  if (command == "devices") return procsdf::cli::devices_command(argc, argv);
  if (command == "nodes") return procsdf::cli::nodes_command(argc, argv);
  if (command == "schema") return procsdf::cli::schema_command(argc, argv);
  if (command == "bench") return procsdf::cli::bench_command(argc, argv);
  if (command == "merge") return procsdf::cli::merge_command(argc, argv);
  if (command == "convert") return procsdf::cli::convert_command(argc, argv);
  if (command == "check") return procsdf::cli::check_command(argc, argv);
  std::fprintf(stderr, "procsdf: unknown command '%s'\n\n", command.c_str());
  usage(stderr);
  return 2;
}
