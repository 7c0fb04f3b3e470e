// PNG and HDR output through stb_image_write, encoded in memory and written atomically.
#include "procsdf/image.h"

#include "procsdf/file_output.h"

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

// stb_image_write's output callback: appends to a std::string.
void append_to(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), std::size_t(size));
}

}  // namespace

unsigned char encode_srgb8(float linear, const OutputSettings& settings) {
  if (!std::isfinite(linear)) linear = 0.0f;
  float v = linear * std::exp2(float(settings.exposure));
  v = settings.tonemap == ToneMap::Filmic ? filmic(std::max(v, 0.0f)) : std::clamp(v, 0.0f, 1.0f);
  return static_cast<unsigned char>(std::lround(linear_to_srgb(v) * 255.0f));
}

const std::vector<std::string>& image_extensions() {
  static const std::vector<std::string> extensions = {".png", ".hdr"};
  return extensions;
}

std::string encode_png_rgb8(int width, int height, const unsigned char* rgb) {
  std::string bytes;
  if (!stbi_write_png_to_func(append_to, &bytes, width, height, 3, rgb, width * 3)) bytes.clear();
  return bytes;
}

std::string encode_hdr_rgb(int width, int height, const float* rgb) {
  std::string bytes;
  if (!stbi_write_hdr_to_func(append_to, &bytes, width, height, 3, rgb)) bytes.clear();
  return bytes;
}

Result<std::string> encode_image(const ImageRGBA32F& image, const std::string& path,
                                 const OutputSettings& settings) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != std::size_t(image.width) * std::size_t(image.height) * 4)
    return make_error("cannot write an empty or malformed image", path);
  const std::size_t pixels = std::size_t(image.width) * image.height;
  const std::string format = lower_extension(path);
  std::string bytes;
  if (format == ".hdr") {
    std::vector<float> rgb(pixels * 3);
    for (std::size_t i = 0; i < pixels; ++i)
      for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = image.pixels[i * 4 + c];
    bytes = encode_hdr_rgb(image.width, image.height, rgb.data());
  } else if (format == ".png") {
    std::vector<unsigned char> rgb(pixels * 3);
    for (std::size_t i = 0; i < pixels; ++i)
      for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = encode_srgb8(image.pixels[i * 4 + c], settings);
    bytes = encode_png_rgb8(image.width, image.height, rgb.data());
    for (const PngText& t : settings.png_text)
      if (!bytes.empty())
        if (Status s = insert_png_text(bytes, t.keyword, t.text); !s) return make_error(s.errors().front().message, path);
  } else {
    return make_error("unknown image format; expected a path ending in .png or .hdr", path);
  }
  if (bytes.empty()) return make_error("could not encode the image", path);
  return bytes;
}

Status save_image(const ImageRGBA32F& image, const std::string& path, const OutputSettings& settings) {
  Result<std::string> bytes = encode_image(image, path, settings);
  if (!bytes) return bytes.errors();
  return write_file_atomically(path, *bytes, "the image");
}

}  // namespace procsdf
