// Text metadata in a PNG file that is already written: a tEXt chunk (keyword, Latin-1 text)
// inserted after the header chunk, which any PNG reader shows (`identify -verbose`, exiftool) or
// skips. procsdf render uses it to say how many samples an interrupted render holds.
#pragma once

#include <string>

#include "procsdf/diagnostics.h"

namespace procsdf::cli {

// Adds keyword = text to the PNG at `path` (rewritten through a temporary file and a rename).
// The keyword is 1-79 printable characters without leading, trailing or double spaces.
Status add_png_text(const std::string& path, const std::string& keyword, const std::string& text);

}  // namespace procsdf::cli
