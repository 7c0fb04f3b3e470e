// Writing a user's files without ever losing one. Every file procsdf writes (images, parts and
// their sidecars, converted scenes and their custom code, shaders, CSV, SVG, caches) goes through
// write_file_atomically: the bytes go to a temporary file in the target's own folder, which is
// renamed over the target only once it is complete and flushed, so a failed, interrupted or
// concurrent write leaves either the old file or the new one, never a damaged mix. Failures carry
// the system's reason (no space left on device, permission denied, is a directory).
//
// Commands check their outputs before any work: the extension, the folder, and that no output is
// one of the command's inputs (check_output_path, check_outputs_apart), so a mistyped argument
// costs nothing and can destroy nothing.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "procsdf/diagnostics.h"

namespace procsdf {

// Writes `bytes` to `path` through a temporary file beside it and a rename. `what` names the file
// in messages ("the image", "the shader"). A path that leads (through symbolic links) to a regular
// file replaces that file and keeps the links; one that leads to a device or a pipe (/dev/null,
// /dev/stdout, /dev/full) is written in place, since a device cannot be renamed over; a folder is
// refused. The error gives the system's reason and leaves no temporary file behind.
Status write_file_atomically(const std::string& path, std::string_view bytes, std::string_view what);

// Checks, before any work, that `path` can take an output: that it ends in one of `extensions`
// (lower-case, with the dot: {".png", ".hdr"}; empty for any name), is not a folder, and that its
// folder exists and takes a new file (probed by creating and removing one, so a read-only file
// system or a folder without write permission is caught even for root). The error names the path,
// what it is for (`what`) and the reason.
Status check_output_path(const std::string& path, const std::vector<std::string>& extensions,
                         std::string_view what);

// One file a command reads or writes, and what it is in messages ("the scene", "part 3").
struct NamedPath {
  std::string path;
  std::string what;
};

// Refuses an output that is one of the inputs (the same file: through links, hard links, or
// another spelling of the path), or two outputs that are the same file. The error names both
// files and what each is. Inputs that do not exist are skipped.
Status check_outputs_apart(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs);

// The lower-case extension of a path with its dot (".png"), or "" when it has none.
std::string lower_extension(const std::string& path);

}  // namespace procsdf
