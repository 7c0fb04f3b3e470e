// Parsing of render's split flags (render_split.h).
#include "render_split.h"

#include <charconv>

namespace procsdf::cli {
namespace {

// "A/B" or "A:B" -> two integers.
bool parse_pair(const std::string& text, char separator, int& a, int& b) {
  const std::size_t at = text.find(separator);
  if (at == std::string::npos) return false;
  const char* end = text.data() + text.size();
  auto [p, e1] = std::from_chars(text.data(), text.data() + at, a);
  auto [q, e2] = std::from_chars(text.data() + at + 1, end, b);
  return e1 == std::errc() && p == text.data() + at && e2 == std::errc() && q == end;
}

}  // namespace

Result<SplitFlags> take_split_flags(Args& args) {
  SplitFlags flags;
  if (auto crop = args.take("--crop")) {
    Result<PixelRect> rect = parse_crop(*crop);
    if (!rect) return rect.errors();
    flags.crop = *rect;
  }
  if (auto tile = args.take("--tile")) {
    int size = 0;
    auto [p, ec] = std::from_chars(tile->data(), tile->data() + tile->size(), size);
    if (ec == std::errc() && p == tile->data() + tile->size()) {
      flags.tile_size = size;  // the older spelling of --tile-size
    } else if (!parse_pair(*tile, '/', flags.tile_index, flags.tile_count)) {
      return make_error("--tile expects I/N (part I of N, counting from 0), got '" + *tile + "'");
    }
  }
  if (auto size = args.take_int<int>("--tile-size", 8, 16384)) flags.tile_size = size;
  if (flags.tile_size && (*flags.tile_size < 8 || *flags.tile_size > 16384))
    return make_error("--tile-size expects an integer in [8, 16384], got " + std::to_string(*flags.tile_size));
  if (flags.crop && flags.tile_count > 0) return make_error("--crop and --tile I/N exclude each other");
  if (auto frames = args.take("--frames")) {
    if (!parse_pair(*frames, ':', flags.first_frame, flags.last_frame) || flags.first_frame < 0 ||
        flags.last_frame < flags.first_frame)
      return make_error("--frames expects A:B with 0 <= A <= B, got '" + *frames + "'");
    flags.frames = true;
  }
  flags.render_first = flags.first_frame;
  flags.render_last = flags.last_frame;
  if (auto frame = args.take_int<int>("--frame", 0, 1 << 30)) {
    if (!flags.frames || *frame < flags.first_frame || *frame > flags.last_frame)
      return make_error("--frame F renders one frame of --frames A:B and needs A <= F <= B");
    flags.render_first = flags.render_last = *frame;
  }
  if (!args.error().empty()) return make_error(args.error());
  while (auto track = args.take_next("--animate")) {
    Result<ParameterTrack> parsed = parse_parameter_track(*track);
    if (!parsed) return parsed.errors();
    flags.tracks.push_back(std::move(parsed.value()));
  }
  if (!flags.tracks.empty() && !flags.frames) return make_error("--animate needs --frames A:B");
  return flags;
}

Result<PixelRect> part_rect(const SplitFlags& flags, int width, int height) {
  if (flags.tile_count > 0) return tile_rect(flags.tile_index, flags.tile_count, width, height);
  if (!flags.crop) return PixelRect{};
  if (Status s = check_crop(*flags.crop, width, height); !s) return s.errors();
  return *flags.crop;
}

}  // namespace procsdf::cli
