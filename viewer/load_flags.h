// The flags of every command that loads a scene (render, view, convert, bench, check), read in one
// place into core's LoadOptions so each command means the same by them (docs/ROBUSTNESS.md,
// "Untrusted scenes").
#pragma once

#include "cli_args.h"
#include "procsdf/load_options.h"

namespace procsdf::cli {

// Removes --no-custom-code and --allow-custom-outside from `args`.
inline LoadOptions take_load_flags(Args& args) {
  LoadOptions options;
  options.allow_custom_code = !args.flag("--no-custom-code");
  options.allow_custom_outside = args.flag("--allow-custom-outside");
  return options;
}

// The usage lines for those flags, indented as main.cpp's.
inline constexpr const char* kLoadFlagsUsage =
    "      --no-custom-code      refuse a scene with custom nodes or materials (GLSL that runs on the device)\n"
    "      --allow-custom-outside  let a scene's \"custom\" files lie outside its folder\n";

}  // namespace procsdf::cli
