// Parts of an image rendered apart (on other machines, by other tasks) and merged back: the pixel
// rectangles of `render --crop` and `render --tile I/N`, the sidecar that says where a part
// belongs, and the merge. A part's pixels equal the same pixels of the full render (the sampler is
// per pixel and samples are accumulated in order), so a merged image is bit-identical to a full
// render of the same scene and seed.
#pragma once

#include <cstdint>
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

// Where a part belongs and what it is a part of: written beside the part's image as
// "<image>.json". Parts merge only when everything but the rectangle agrees, so parts of another
// scene, frame, seed, sample count, output setting or device are refused by name.
struct PartPlacement {
  int image_width = 0;   // the full image
  int image_height = 0;
  PixelRect rect;        // the part's pixels in it
  std::string scene_hash;          // scene_hash() of the scene as rendered (structure and values)
  std::uint32_t seed = 0;
  std::uint32_t samples = 0;       // samples per pixel asked for
  std::uint32_t samples_done = 0;  // fewer when the part's render was interrupted
  int frame = -1;                  // the frame of --frames, -1 for a single image
  double exposure = 0;             // stops, and the tone map: what 8-bit parts were encoded with
  std::string tonemap = "clamp";
  std::string view = "beauty";
  std::string device;              // the Vulkan device's name: devices may differ in the last bits
  // The part's place among --tile I/N's bands (tile_rect(I, N, ...) is its rect), or -1 and 0
  // for a --crop: with it, a merge short of parts names the tiles that are missing.
  int tile_index = -1;
  int tile_count = 0;
};

std::string part_sidecar_path(const std::string& image_path);
Status write_part_sidecar(const std::string& image_path, const PartPlacement& placement);
// Reads and checks a sidecar: its size and every number are bounded before anything is allocated
// for them (sides within limits::kMaxImageSide, the crop inside the image).
Result<PartPlacement> read_part_sidecar(const std::string& image_path);

struct MergeOptions {
  bool allow_mixed_devices = false;  // parts from different devices (a farm of unlike GPUs)
};

// Assembles parts, each with its sidecar, into one image at `output_path`, byte for byte: 8-bit
// PNG parts into a .png, linear .hdr parts into a .hdr (the format the output names; parts of
// the other format are refused, since converting would not give the full render's bytes). Every
// part must belong to the same render (PartPlacement) and have all its samples, and the parts
// must cover every pixel exactly once; the errors name the part and what disagrees, overlaps or
// is missing. The output may be none of the parts or their sidecars.
Status merge_parts(const std::vector<std::string>& part_paths, const std::string& output_path,
                   const MergeOptions& options = {});

}  // namespace procsdf
