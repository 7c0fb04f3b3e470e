// PNG and HDR output through stb_image_write, PFM by hand; encoded in memory and written
// atomically.
#include "procsdf/image.h"

#include "procsdf/file_output.h"
#include "procsdf/limits.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>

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
  static const std::vector<std::string> extensions = {".png", ".hdr", ".pfm"};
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

namespace {

// A 32-bit word between this machine's byte order and a PFM file's: little-endian when the file's
// scale is negative (as procsdf writes it), big-endian when positive. The same swap both ways.
std::uint32_t pfm_order(std::uint32_t word, bool little) {
  if (little == (std::endian::native == std::endian::little)) return word;
  return (word >> 24) | ((word >> 8) & 0xff00u) | ((word << 8) & 0xff0000u) | (word << 24);
}

}  // namespace

std::string encode_pfm_rgb(int width, int height, const float* rgb) {
  std::string bytes = "PF\n" + std::to_string(width) + " " + std::to_string(height) + "\n-1.0\n";
  const std::size_t header = bytes.size(), row = std::size_t(width) * 3;
  bytes.resize(header + row * std::size_t(height) * 4);
  for (int y = 0; y < height; ++y) {
    const float* from = rgb + std::size_t(height - 1 - y) * row;  // the file's first row is the bottom
    for (std::size_t i = 0; i < row; ++i) {
      std::uint32_t word;
      std::memcpy(&word, &from[i], 4);
      word = pfm_order(word, true);
      std::memcpy(&bytes[header + (std::size_t(y) * row + i) * 4], &word, 4);
    }
  }
  return bytes;
}

Result<std::vector<float>> decode_pfm_rgb(const std::string& bytes, int& width, int& height) {
  // The header: "PF", then width, height and scale, each after whitespace, then one whitespace
  // character before the floats.
  std::size_t at = 0;
  auto token = [&]() {
    while (at < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[at]))) ++at;
    const std::size_t start = at;
    while (at < bytes.size() && at - start < 32 && !std::isspace(static_cast<unsigned char>(bytes[at]))) ++at;
    return bytes.substr(start, at - start);
  };
  const std::string magic = token();
  if (magic != "PF")
    return make_error(magic == "Pf" ? "a greyscale PFM ('Pf'); expected a colour one ('PF')"
                                    : "not a PFM file (it does not start with 'PF')");
  const std::string w = token(), h = token(), scale = token();
  char* end = nullptr;
  const long wl = std::strtol(w.c_str(), &end, 10);
  const bool w_ok = !w.empty() && *end == '\0';
  const long hl = std::strtol(h.c_str(), &end, 10);
  const bool h_ok = !h.empty() && *end == '\0';
  const double s = std::strtod(scale.c_str(), &end);
  const bool s_ok = !scale.empty() && *end == '\0' && std::isfinite(s) && s != 0;
  if (!w_ok || !h_ok || !s_ok || wl < 1 || hl < 1 || wl > limits::kMaxImageSide || hl > limits::kMaxImageSide)
    return make_error("a PFM header of size '" + w + " " + h + "' and scale '" + scale + "'; expected a size of 1 to " +
                      std::to_string(limits::kMaxImageSide) + " a side and a non-zero scale");
  if (at >= bytes.size() || !std::isspace(static_cast<unsigned char>(bytes[at])))
    return make_error("the PFM header does not end in a whitespace character");
  ++at;
  width = int(wl);
  height = int(hl);
  const std::size_t row = std::size_t(width) * 3, expected = row * std::size_t(height) * 4;
  if (bytes.size() - at != expected)
    return make_error("the PFM holds " + std::to_string(bytes.size() - at) + " bytes of pixels; its size " + w + "x" + h +
                      " needs " + std::to_string(expected));
  const bool little = s < 0;
  std::vector<float> rgb(row * std::size_t(height));
  for (int y = 0; y < height; ++y)
    for (std::size_t i = 0; i < row; ++i) {
      std::uint32_t word;
      std::memcpy(&word, &bytes[at + (std::size_t(y) * row + i) * 4], 4);
      word = pfm_order(word, little);
      std::memcpy(&rgb[std::size_t(height - 1 - y) * row + i], &word, 4);
    }
  return rgb;
}

Result<std::string> encode_image(const ImageRGBA32F& image, const std::string& path,
                                 const OutputSettings& settings) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != std::size_t(image.width) * std::size_t(image.height) * 4)
    return make_error("cannot write an empty or malformed image", path);
  const std::size_t pixels = std::size_t(image.width) * image.height;
  const std::string format = lower_extension(path);
  std::string bytes;
  if (format == ".hdr" || format == ".pfm") {
    std::vector<float> rgb(pixels * 3);
    for (std::size_t i = 0; i < pixels; ++i)
      for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = image.pixels[i * 4 + c];
    bytes = format == ".hdr" ? encode_hdr_rgb(image.width, image.height, rgb.data())
                             : encode_pfm_rgb(image.width, image.height, rgb.data());
  } else if (format == ".png") {
    std::vector<unsigned char> rgb(pixels * 3);
    for (std::size_t i = 0; i < pixels; ++i)
      for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = encode_srgb8(image.pixels[i * 4 + c], settings);
    bytes = encode_png_rgb8(image.width, image.height, rgb.data());
    for (const PngText& t : settings.png_text)
      if (!bytes.empty())
        if (Status s = insert_png_text(bytes, t.keyword, t.text); !s) return make_error(s.errors().front().message, path);
  } else {
    return make_error("unknown image format; expected a path ending in .png, .hdr or .pfm", path);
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
