// Crop and tile rectangles, part sidecars (JSON) and the merge of PNG parts (stb_image).
#include "procsdf/image_parts.h"

#include <charconv>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_NO_HDR
#define STBI_NO_LINEAR
#include <stb_image.h>
#include <stb_image_write.h>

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

Status write_part_sidecar(const std::string& image_path, const PartPlacement& placement) {
  const nlohmann::json j = {
      {"image_size", {placement.image_width, placement.image_height}},
      {"crop", {placement.rect.x0, placement.rect.y0, placement.rect.x1, placement.rect.y1}}};
  const std::string path = part_sidecar_path(image_path);
  std::ofstream f(path, std::ios::binary);
  f << j.dump() << "\n";
  if (!f) return make_error("cannot write the part's placement", path);
  return Ok{};
}

Result<PartPlacement> read_part_sidecar(const std::string& image_path) {
  const std::string path = part_sidecar_path(image_path);
  std::ifstream f(path, std::ios::binary);
  if (!f)
    return make_error("no placement file beside the part (written by render --crop or --tile)", path);
  std::stringstream text;
  text << f.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  auto ints = [&](const char* key, std::size_t n) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_array() || j[key].size() != n) return false;
    for (const auto& v : j[key])
      if (!v.is_number_integer()) return false;
    return true;
  };
  if (!ints("image_size", 2) || !ints("crop", 4))
    return make_error("expected {\"image_size\": [W, H], \"crop\": [x0, y0, x1, y1]}", path);
  PartPlacement p;
  p.image_width = j["image_size"][0];
  p.image_height = j["image_size"][1];
  p.rect = {j["crop"][0], j["crop"][1], j["crop"][2], j["crop"][3]};
  if (Status s = check_crop(p.rect, p.image_width, p.image_height); !s)
    return make_error(s.errors().front().message, path);
  return p;
}

Status merge_parts(const std::vector<std::string>& part_paths, const std::string& output_path) {
  if (part_paths.empty()) return make_error("no parts to merge");
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  std::vector<int> owner;  // part index per pixel, -1 where none yet
  Diagnostics errors;
  for (std::size_t i = 0; i < part_paths.size(); ++i) {
    const std::string& path = part_paths[i];
    Result<PartPlacement> placement = read_part_sidecar(path);
    if (!placement) {
      errors.insert(errors.end(), placement.errors().begin(), placement.errors().end());
      continue;
    }
    if (i == 0 || width == 0) {
      width = placement->image_width;
      height = placement->image_height;
      rgb.assign(std::size_t(width) * height * 3, 0);
      owner.assign(std::size_t(width) * height, -1);
    } else if (placement->image_width != width || placement->image_height != height) {
      errors.push_back(make_error("a part of a " + std::to_string(placement->image_width) + "x" +
                                      std::to_string(placement->image_height) + " image; the first part's is " +
                                      std::to_string(width) + "x" + std::to_string(height),
                                  path));
      continue;
    }
    const PixelRect& r = placement->rect;
    int w = 0, h = 0, channels = 0;
    unsigned char* pixels = stbi_load(path.c_str(), &w, &h, &channels, 3);
    if (!pixels) {
      errors.push_back(make_error(std::string("cannot read the part as a PNG: ") + stbi_failure_reason(), path));
      continue;
    }
    if (w != r.width() || h != r.height()) {
      errors.push_back(make_error("the part is " + std::to_string(w) + "x" + std::to_string(h) +
                                      "; its placement says crop " + rect_text(r),
                                  path));
      stbi_image_free(pixels);
      continue;
    }
    int overlaps = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t at = std::size_t(r.y0 + y) * width + (r.x0 + x);
        if (owner[at] >= 0) ++overlaps;
        owner[at] = int(i);
        std::copy_n(pixels + (std::size_t(y) * w + x) * 3, 3, rgb.data() + at * 3);
      }
    stbi_image_free(pixels);
    if (overlaps > 0)
      errors.push_back(make_error(std::to_string(overlaps) + " of its pixels are also in an earlier part", path));
  }
  if (!errors.empty()) return errors;
  std::size_t missing = 0, first_missing = 0;
  for (std::size_t at = 0; at < owner.size(); ++at)
    if (owner[at] < 0 && missing++ == 0) first_missing = at;
  if (missing > 0)
    return make_error(std::to_string(missing) + " pixels are in no part (the first at x " +
                      std::to_string(first_missing % width) + ", y " + std::to_string(first_missing / width) + ")",
                      output_path);
  if (!stbi_write_png(output_path.c_str(), width, height, 3, rgb.data(), width * 3))
    return make_error("could not write the image file", output_path);
  return Ok{};
}

}  // namespace procsdf
