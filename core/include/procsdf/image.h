// Images leave the renderer as linear float RGBA; this file turns them into files a user opens.
#pragma once

#include <string>
#include <vector>

#include "procsdf/diagnostics.h"

namespace procsdf {

struct ImageRGBA32F {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;  // row 0 at the top, 4 floats per pixel, linear RGB and alpha

  const float* at(int x, int y) const { return &pixels[(std::size_t(y) * width + x) * 4]; }
  float* at(int x, int y) { return &pixels[(std::size_t(y) * width + x) * 4]; }
};

enum class ToneMap { Clamp, Filmic };

// A PNG text chunk (tEXt): a keyword of 1-79 printable Latin-1 characters and its text, which
// any PNG reader shows (`identify -verbose`, exiftool) or skips.
struct PngText {
  std::string keyword;
  std::string text;
};

struct OutputSettings {
  double exposure = 0;  // stops; applies to 8-bit outputs only
  ToneMap tonemap = ToneMap::Clamp;
  std::vector<PngText> png_text;  // written after a PNG's header; ignored by HDR
};

// The file formats save_image writes, by extension: {".png", ".hdr", ".pfm"}. PNG is 8-bit sRGB
// after exposure and tone map; Radiance HDR is linear with 8 bits of mantissa (about 1% relative
// error); PFM (portable float map) is linear and exact, the renderer's 32-bit floats.
const std::vector<std::string>& image_extensions();

// Linear value -> 8-bit sRGB, after exposure and tone mapping.
unsigned char encode_srgb8(float linear, const OutputSettings& settings);

// The bytes of a PNG (sRGB, 8-bit, with settings.png_text) or, for a path ending in ".hdr" or
// ".pfm", of a linear Radiance HDR or PFM file. The path only chooses the format; an unknown extension is an error.
Result<std::string> encode_image(const ImageRGBA32F& image, const std::string& path,
                                 const OutputSettings& settings);

// The file bytes of packed RGB rows, top row first, as encode_image and the merge of parts write
// them: 8-bit PNG, or Radiance HDR of floats. Empty when the encoder fails.
std::string encode_png_rgb8(int width, int height, const unsigned char* rgb);
std::string encode_hdr_rgb(int width, int height, const float* rgb);
std::string encode_pfm_rgb(int width, int height, const float* rgb);

// A colour PFM file's pixels as packed RGB floats, top row first (the file stores the bottom row
// first), and its size. An error says what is wrong with the bytes: not a colour PFM ("PF"), a
// size past limits::kMaxImageSide, fewer or more bytes than the size needs.
Result<std::vector<float>> decode_pfm_rgb(const std::string& bytes, int& width, int& height);

// encode_image, written to `path` through a temporary file and a rename (procsdf/file_output.h).
Status save_image(const ImageRGBA32F& image, const std::string& path, const OutputSettings& settings);

// Inserts keyword = text as a tEXt chunk right after the header of the PNG in `png`.
Status insert_png_text(std::string& png, const std::string& keyword, const std::string& text);

}  // namespace procsdf
