// Parts of an image rendered apart (on other machines, by other tasks) and merged back: the pixel
// rectangles of `render --crop` and `render --tile I/N`, the sidecar that says where a part
// belongs, and the merge. A part's pixels equal the same pixels of the full render (the sampler is
// per pixel and samples are accumulated in order), so a merged image is bit-identical to a full
// render of the same scene and seed.
#pragma once

#include <string>
#include <vector>

#include "procsdf/diagnostics.h"

namespace procsdf {

// The pixels [x0, x1) x [y0, y1) of an image, row 0 at the top.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  bool operator==(const PixelRect&) const = default;
};

// Checks that `rect` is non-empty and lies inside a width x height image; the error says how not.
Status check_crop(const PixelRect& rect, int width, int height);

// Part `index` (0-based, as SLURM_ARRAY_TASK_ID and JOB_COMPLETION_INDEX count) of `count` parts
// of a width x height image: horizontal bands of rows, as equal as whole rows allow. Fails when
// index is out of range or there are more parts than rows.
Result<PixelRect> tile_rect(int index, int count, int width, int height);

// "x0,y0,x1,y1" -> PixelRect (not yet checked against an image size).
Result<PixelRect> parse_crop(const std::string& text);

// Where a part belongs: written beside the part's image as "<image>.json".
struct PartPlacement {
  int image_width = 0;   // the full image
  int image_height = 0;
  PixelRect rect;        // the part's pixels in it
};

std::string part_sidecar_path(const std::string& image_path);
Status write_part_sidecar(const std::string& image_path, const PartPlacement& placement);
Result<PartPlacement> read_part_sidecar(const std::string& image_path);

// Assembles parts (8-bit PNGs, each with its sidecar) into one PNG at `output_path`, byte for byte.
// Every part must come from the same full image size, and the parts must cover every pixel
// exactly once; the errors name the part and the pixels that overlap or are missing.
Status merge_parts(const std::vector<std::string>& part_paths, const std::string& output_path);

}  // namespace procsdf
