// PNG and HDR output through stb_image_write.
#include "procsdf/image.h"

#include <algorithm>
#include <cmath>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO_UNUSED
#include <stb_image_write.h>

namespace procsdf {
namespace {

// A filmic curve (Narkowicz's fit of the ACES reference transform), applied per channel.
float filmic(float x) {
  const float a = 2.51f, b = 0.03f, c = 2.43f, d = 0.59f, e = 0.14f;
  return std::clamp((x * (a * x + b)) / (x * (c * x + d) + e), 0.0f, 1.0f);
}

float linear_to_srgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

}  // namespace

unsigned char encode_srgb8(float linear, const OutputSettings& settings) {
  if (!std::isfinite(linear)) linear = 0.0f;
  float v = linear * std::exp2(float(settings.exposure));
  v = settings.tonemap == ToneMap::Filmic ? filmic(std::max(v, 0.0f)) : std::clamp(v, 0.0f, 1.0f);
  return static_cast<unsigned char>(std::lround(linear_to_srgb(v) * 255.0f));
}

Status save_image(const ImageRGBA32F& image, const std::string& path,
                  const OutputSettings& settings) {
  if (image.width <= 0 || image.height <= 0)
    return make_error("cannot write an empty image", path);
  int ok = 0;
  if (ends_with(path, ".hdr")) {
    std::vector<float> rgb(std::size_t(image.width) * image.height * 3);
    for (std::size_t i = 0; i < std::size_t(image.width) * image.height; ++i)
      for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = image.pixels[i * 4 + c];
    ok = stbi_write_hdr(path.c_str(), image.width, image.height, 3, rgb.data());
  } else if (ends_with(path, ".png")) {
    std::vector<unsigned char> rgb(std::size_t(image.width) * image.height * 3);
    for (std::size_t i = 0; i < std::size_t(image.width) * image.height; ++i)
      for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = encode_srgb8(image.pixels[i * 4 + c], settings);
    ok = stbi_write_png(path.c_str(), image.width, image.height, 3, rgb.data(), image.width * 3);
  } else {
    return make_error("unknown image format; expected a path ending in .png or .hdr", path);
  }
  if (!ok) return make_error("could not write the image file", path);
  return Ok{};
}

}  // namespace procsdf
