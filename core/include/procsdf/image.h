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

struct OutputSettings {
  double exposure = 0;  // stops; applies to 8-bit outputs only
  ToneMap tonemap = ToneMap::Clamp;
};

// Linear value -> 8-bit sRGB, after exposure and tone mapping.
unsigned char encode_srgb8(float linear, const OutputSettings& settings);

// Writes a PNG (sRGB, 8-bit) or, for a path ending in ".hdr", linear Radiance HDR.
Status save_image(const ImageRGBA32F& image, const std::string& path, const OutputSettings& settings);

}  // namespace procsdf
