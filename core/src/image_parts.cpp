// Crop and tile rectangles, part sidecars (JSON) and the merge of PNG, HDR (stb_image) or PFM parts.
#include "procsdf/image_parts.h"

#include "procsdf/file_output.h"
#include "procsdf/image.h"
#include "procsdf/limits.h"

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_ONLY_HDR
#include <stb_image.h>

namespace procsdf {
namespace {

std::string rect_text(const PixelRect& r) {
  return std::to_string(r.x0) + "," + std::to_string(r.y0) + "," + std::to_string(r.x1) + "," +
         std::to_string(r.y1);
}

}  // namespace

Status check_crop(const PixelRect& r, int width, int height) {
  if (r.empty())
    return make_error("crop " + rect_text(r) + " is empty; expected x0 < x1 and y0 < y1");
  if (r.x0 < 0 || r.y0 < 0 || r.x1 > width || r.y1 > height)
    return make_error("crop " + rect_text(r) + " is not inside the " + std::to_string(width) + "x" +
                      std::to_string(height) + " image");
  return Ok{};
}

Result<PixelRect> tile_rect(int index, int count, int width, int height) {
  if (count < 1 || index < 0 || index >= count)
    return make_error("tile " + std::to_string(index) + "/" + std::to_string(count) +
                      ": expected I/N with 0 <= I < N (tiles count from 0)");
  if (count > height)
    return make_error("cannot split " + std::to_string(height) + " rows into " + std::to_string(count) +
                      " tiles");
  auto row = [&](int i) { return int((long long)height * i / count); };
  return PixelRect{0, row(index), width, row(index + 1)};
}

Result<PixelRect> parse_crop(const std::string& text) {
  int v[4];
  const char* p = text.data();
  const char* end = text.data() + text.size();
  for (int i = 0; i < 4; ++i) {
    auto [next, ec] = std::from_chars(p, end, v[i]);
    const bool last = i == 3;
    if (ec != std::errc() || (last ? next != end : (next == end || *next != ',')))
      return make_error("crop '" + text + "': expected x0,y0,x1,y1 (four integers)");
    p = next + (last ? 0 : 1);
  }
  return PixelRect{v[0], v[1], v[2], v[3]};
}

std::string part_sidecar_path(const std::string& image_path) { return image_path + ".json"; }

Status write_part_sidecar(const std::string& image_path, const PartPlacement& p) {
  nlohmann::json j = {{"image_size", {p.image_width, p.image_height}},
                      {"crop", {p.rect.x0, p.rect.y0, p.rect.x1, p.rect.y1}},
                      {"scene_hash", p.scene_hash},
                      {"seed", p.seed},
                      {"samples", p.samples},
                      {"samples_done", p.samples_done},
                      {"exposure", p.exposure},
                      {"tonemap", p.tonemap},
                      {"view", p.view},
                      {"device", p.device}};
  j["frame"] = p.frame >= 0 ? nlohmann::json(p.frame) : nlohmann::json(nullptr);
  if (p.tile_count > 0) j["tile"] = {p.tile_index, p.tile_count};
  return write_file_atomically(part_sidecar_path(image_path), j.dump() + "\n", "the part's sidecar");
}

Result<PartPlacement> read_part_sidecar(const std::string& image_path) {
  const std::string path = part_sidecar_path(image_path);
  // A sidecar is a few hundred bytes; anything much larger is not one.
  constexpr std::streamoff kMaxSidecarBytes = 64 * 1024;
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f)
    return make_error("no sidecar beside the part (written by render --crop or --tile): cannot open it: " +
                          std::string(std::strerror(errno)),
                      path);
  const std::streamoff size = f.tellg();
  if (size < 0 || size > kMaxSidecarBytes)
    return make_error("the sidecar is " + std::to_string(size) + " bytes; expected at most " +
                          std::to_string(kMaxSidecarBytes),
                      path);
  std::string text(std::size_t(size), '\0');
  f.seekg(0);
  f.read(text.data(), size);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  const char* expected =
      "expected {\"image_size\": [W, H], \"crop\": [x0, y0, x1, y1], \"scene_hash\", \"seed\", \"samples\", "
      "\"samples_done\", \"frame\", \"exposure\", \"tonemap\", \"view\", \"device\"} (and \"tile\": [I, N] for a "
      "--tile part) as render --crop or --tile writes it";
  if (!j.is_object()) return make_error(std::string("the sidecar is not a JSON object; ") + expected, path);
  // Integers within [lo, hi], checked as JSON numbers before any conversion.
  auto ints = [&](const char* key, std::size_t n, long long lo, long long hi) {
    if (!j.contains(key) || !j[key].is_array() || j[key].size() != n) return false;
    for (const auto& v : j[key])
      if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi) return false;
    return true;
  };
  auto uint_at = [&](const char* key) {
    return j.contains(key) && j[key].is_number_unsigned() && j[key].get<unsigned long long>() <= 0xffffffffull;
  };
  auto string_at = [&](const char* key) { return j.contains(key) && j[key].is_string() && j[key].get_ref<const std::string&>().size() <= 1024; };
  const long long side = limits::kMaxImageSide;
  if (!ints("image_size", 2, 1, side))
    return make_error("\"image_size\" must be two integers in [1, " + std::to_string(side) + "]; " + expected, path);
  if (!ints("crop", 4, 0, side)) return make_error(std::string("\"crop\" must be four integers in the image; ") + expected, path);
  if (!string_at("scene_hash") || !uint_at("seed") || !uint_at("samples") || !uint_at("samples_done") ||
      !j.contains("frame") || !(j["frame"].is_null() || (j["frame"].is_number_integer() && j["frame"].get<long long>() >= 0 &&
                                                          j["frame"].get<long long>() <= 1'000'000'000)) ||
      !j.contains("exposure") || !j["exposure"].is_number() || !string_at("tonemap") || !string_at("view") ||
      !string_at("device"))
    return make_error(std::string("a field is missing or of the wrong kind (a sidecar of an older procsdf? render the part again); ") +
                          expected,
                      path);
  PartPlacement p;
  p.image_width = j["image_size"][0].get<int>();
  p.image_height = j["image_size"][1].get<int>();
  p.rect = {j["crop"][0].get<int>(), j["crop"][1].get<int>(), j["crop"][2].get<int>(), j["crop"][3].get<int>()};
  p.scene_hash = j["scene_hash"].get<std::string>();
  p.seed = j["seed"].get<std::uint32_t>();
  p.samples = j["samples"].get<std::uint32_t>();
  p.samples_done = j["samples_done"].get<std::uint32_t>();
  p.frame = j["frame"].is_null() ? -1 : j["frame"].get<int>();
  p.exposure = j["exposure"].get<double>();
  p.tonemap = j["tonemap"].get<std::string>();
  p.view = j["view"].get<std::string>();
  p.device = j["device"].get<std::string>();
  if (Status s = check_crop(p.rect, p.image_width, p.image_height); !s)
    return make_error(s.errors().front().message, path);
  if (j.contains("tile")) {
    // A band of the image: its index and count, and the rect they give.
    if (!ints("tile", 2, 0, side) || j["tile"][0].get<long long>() >= j["tile"][1].get<long long>())
      return make_error(std::string("\"tile\" must be [I, N] with 0 <= I < N; ") + expected, path);
    p.tile_index = j["tile"][0].get<int>();
    p.tile_count = j["tile"][1].get<int>();
    Result<PixelRect> band = tile_rect(p.tile_index, p.tile_count, p.image_width, p.image_height);
    if (!band || !(*band == p.rect))
      return make_error("the sidecar's crop " + rect_text(p.rect) + " is not tile " + std::to_string(p.tile_index) + "/" +
                            std::to_string(p.tile_count) + " of the " + std::to_string(p.image_width) + "x" +
                            std::to_string(p.image_height) + " image",
                        path);
  }
  return p;
}

namespace {

// What must agree between the parts of one render, as "what: this part's value, the first's".
std::string disagreement(const PartPlacement& a, const PartPlacement& first, bool allow_mixed_devices) {
  auto size = [](const PartPlacement& p) { return std::to_string(p.image_width) + "x" + std::to_string(p.image_height); };
  auto frame = [](const PartPlacement& p) { return p.frame < 0 ? std::string("none") : std::to_string(p.frame); };
  auto num = [](double v) { char b[32]; std::snprintf(b, sizeof b, "%g", v); return std::string(b); };
  std::string out;
  auto differ = [&](const char* what, const std::string& mine, const std::string& theirs) {
    if (mine != theirs) out += std::string(out.empty() ? "" : "; ") + what + " " + mine + ", the first part's " + theirs;
  };
  differ("a part of a", size(a), size(first));
  differ("scene (hash)", a.scene_hash, first.scene_hash);
  differ("frame", frame(a), frame(first));
  differ("seed", std::to_string(a.seed), std::to_string(first.seed));
  differ("samples", std::to_string(a.samples), std::to_string(first.samples));
  differ("exposure", num(a.exposure), num(first.exposure));
  differ("tone map", a.tonemap, first.tonemap);
  differ("view", a.view, first.view);
  if (!allow_mixed_devices) differ("device", "'" + a.device + "'", "'" + first.device + "'");
  if (a.tile_count > 0 && first.tile_count > 0)
    differ("a tile of", std::to_string(a.tile_count) + " bands", std::to_string(first.tile_count) + " bands");
  return out;
}


// A part's pixels, packed RGB (8-bit for PNG, floats for HDR and PFM), checked to be the size of
// its sidecar's crop `r`. The size is read first, so a damaged part cannot make the decoder
// allocate more than the (bounded) crop.
Result<std::vector<unsigned char>> read_part_pixels(const std::string& path, const std::string& format, const PixelRect& r) {
  auto wrong_size = [&](int w, int h) {
    return make_error("the part is " + std::to_string(w) + "x" + std::to_string(h) + "; its sidecar says crop " +
                          rect_text(r),
                      path);
  };
  if (format == ".pfm") {
    const std::uint64_t most = 64 + std::uint64_t(r.width()) * std::uint64_t(r.height()) * 12;
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) return make_error("cannot read the part: " + ec.message(), path);
    if (size > most) return make_error("the part is " + std::to_string(size) + " bytes, more than its sidecar's crop " +
                                           rect_text(r) + " takes as a PFM",
                                       path);
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in && !in.eof()) return make_error("cannot read the part: " + std::string(std::strerror(errno)), path);
    int w = 0, h = 0;
    Result<std::vector<float>> rgb = decode_pfm_rgb(bytes, w, h);
    if (!rgb) return make_error("cannot read the part: " + rgb.errors().front().message, path);
    if (w != r.width() || h != r.height()) return wrong_size(w, h);
    std::vector<unsigned char> out(rgb->size() * sizeof(float));
    std::memcpy(out.data(), rgb->data(), out.size());
    return out;
  }
  int w = 0, h = 0, channels = 0;
  if (!stbi_info(path.c_str(), &w, &h, &channels))
    return make_error(std::string("cannot read the part: ") + stbi_failure_reason(), path);
  if (w != r.width() || h != r.height()) return wrong_size(w, h);
  const bool linear = format == ".hdr";
  void* data = linear ? static_cast<void*>(stbi_loadf(path.c_str(), &w, &h, &channels, 3))
                      : static_cast<void*>(stbi_load(path.c_str(), &w, &h, &channels, 3));
  if (!data) return make_error(std::string("cannot read the part: ") + stbi_failure_reason(), path);
  const std::size_t n = std::size_t(w) * std::size_t(h) * 3 * (linear ? sizeof(float) : 1);
  std::vector<unsigned char> out(static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + n);
  stbi_image_free(data);
  return out;
}

}  // namespace

Status merge_parts(const std::vector<std::string>& part_paths, const std::string& output_path,
                   const MergeOptions& options) {
  if (part_paths.empty()) return make_error("no parts to merge");
  if (Status s = check_output_path(output_path, image_extensions(), "the merged image"); !s) return s;
  const std::string format = lower_extension(output_path);
  const bool linear = format != ".png";  // .hdr and .pfm: floats
  // No output over a part or its sidecar, checked before anything is read.
  std::vector<NamedPath> inputs;
  for (std::size_t i = 0; i < part_paths.size(); ++i) {
    inputs.push_back({part_paths[i], "part " + std::to_string(i + 1)});
    inputs.push_back({part_sidecar_path(part_paths[i]), "the sidecar of part " + std::to_string(i + 1)});
  }
  if (Status apart = check_outputs_apart({{output_path, "the merged image"}}, inputs); !apart) return apart;

  Diagnostics errors;
  std::vector<PartPlacement> placements;
  for (const std::string& path : part_paths) {
    Result<PartPlacement> placement = read_part_sidecar(path);
    if (!placement) {
      errors.insert(errors.end(), placement.errors().begin(), placement.errors().end());
      continue;
    }
    if (lower_extension(path) != format)
      errors.push_back(make_error("the part is a '" + lower_extension(path) + "' file; a '" + format +
                                      "' merges from '" + format + "' parts only (render the parts as " + format +
                                      ": converting would not give the full render's bytes)",
                                  path));
    if (placement->samples_done != placement->samples)
      errors.push_back(make_error("the part was interrupted after " + std::to_string(placement->samples_done) + " of " +
                                      std::to_string(placement->samples) + " samples; render it again",
                                  path));
    if (!placements.empty())
      if (std::string d = disagreement(*placement, placements.front(), options.allow_mixed_devices); !d.empty())
        errors.push_back(make_error("the part does not belong with the first (" + part_paths.front() + "): " + d, path));
    placements.push_back(std::move(placement).value());
  }
  if (!errors.empty()) return errors;

  const int width = placements.front().image_width, height = placements.front().image_height;
  const std::size_t channel_bytes = linear ? sizeof(float) : 1;
  std::vector<unsigned char> pixels(std::size_t(width) * height * 3 * channel_bytes, 0);
  std::vector<int> owner(std::size_t(width) * height, -1);  // part index per pixel, -1 where none yet
  for (std::size_t i = 0; i < part_paths.size(); ++i) {
    const std::string& path = part_paths[i];
    const PixelRect& r = placements[i].rect;
    Result<std::vector<unsigned char>> read = read_part_pixels(path, format, r);
    if (!read) {
      errors.insert(errors.end(), read.errors().begin(), read.errors().end());
      continue;
    }
    const unsigned char* bytes = read->data();
    const int w = r.width(), h = r.height();
    int overlaps = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t at = std::size_t(r.y0 + y) * width + (r.x0 + x);
        if (owner[at] >= 0) ++overlaps;
        owner[at] = int(i);
        std::copy_n(bytes + (std::size_t(y) * w + x) * 3 * channel_bytes, 3 * channel_bytes,
                    pixels.data() + at * 3 * channel_bytes);
      }
    if (overlaps > 0)
      errors.push_back(make_error(std::to_string(overlaps) + " of its pixels are also in an earlier part", path));
  }
  if (!errors.empty()) return errors;
  std::size_t missing = 0, first_missing = 0;
  for (std::size_t at = 0; at < owner.size(); ++at)
    if (owner[at] < 0 && missing++ == 0) first_missing = at;
  if (missing > 0 && !placements.empty() && placements.front().tile_count > 0) {
    // Tiles of one split: which of them are missing, so only those are rendered again.
    const int count = placements.front().tile_count;
    std::vector<bool> present(std::size_t(count), false);
    bool one_split = true;
    for (const PartPlacement& p : placements) {
      if (p.tile_count != count) one_split = false;
      else present[std::size_t(p.tile_index)] = true;
    }
    std::string names;
    int absent = 0;
    for (int t = 0; t < count && one_split; ++t)
      if (!present[std::size_t(t)]) {
        ++absent;
        if (absent <= 20) names += (names.empty() ? "" : ", ") + std::to_string(t) + "/" + std::to_string(count);
      }
    if (one_split && absent > 0)
      return make_error(std::to_string(absent) + " of the " + std::to_string(count) + " tiles are missing: " + names +
                            (absent > 20 ? ", ..." : "") + "; render each again (the same scene and flags, --tile I/" +
                            std::to_string(count) + ") and merge all the parts (docs/DISTRIBUTED.md, \"When a part fails\")",
                        output_path);
  }
  if (missing > 0)
    return make_error(std::to_string(missing) + " pixels are in no part (the first at x " +
                      std::to_string(first_missing % width) + ", y " + std::to_string(first_missing / width) + ")",
                      output_path);
  // Radiance HDR: each part's RGBE pixels decode to floats that encode back to the same bytes;
  // PFM's floats are the renderer's own.
  const float* floats = reinterpret_cast<const float*>(pixels.data());
  const std::string encoded = format == ".pfm"   ? encode_pfm_rgb(width, height, floats)
                              : format == ".hdr" ? encode_hdr_rgb(width, height, floats)
                                                 : encode_png_rgb8(width, height, pixels.data());
  if (encoded.empty()) return make_error("could not encode the merged image", output_path);
  return write_file_atomically(output_path, encoded, "the merged image");
}

}  // namespace procsdf
