// The flags of `procsdf render` that split a render across tasks or machines: --crop x0,y0,x1,y1
// and --tile I/N (a part of the image, written with a placement sidecar for `procsdf merge`),
// --frames A:B with --animate NODE.PARAM=FROM:TO (a sequence; --frame F renders frame F of it
// alone, for one task per frame), and --tile-size N. See
// docs/DISTRIBUTED.md.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cli_args.h"
#include "procsdf/procsdf.h"

namespace procsdf::cli {

struct SplitFlags {
  std::optional<PixelRect> crop;  // --crop, not yet checked against the image size
  int tile_index = -1;            // --tile I/N
  int tile_count = 0;
  std::optional<int> tile_size;   // --tile-size N (or the older --tile N)
  bool frames = false;            // --frames A:B
  int first_frame = 0;
  int last_frame = 0;
  int render_first = 0;           // the frames this task renders: all of A..B, or --frame F alone
  int render_last = 0;
  std::vector<ParameterTrack> tracks;  // --animate, repeatable

  bool is_part() const { return crop || tile_count > 0; }
};

// Takes the flags above from `args`; on a malformed value, returns the message instead.
Result<SplitFlags> take_split_flags(Args& args);

// The pixels this task renders of a width x height image (an empty rect: all of them).
Result<PixelRect> part_rect(const SplitFlags& flags, int width, int height);

}  // namespace procsdf::cli
