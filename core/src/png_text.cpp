// insert_png_text: one tEXt chunk spliced in after IHDR, with its CRC-32 (PNG spec, section 5.3).
#include "procsdf/image.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace procsdf {
namespace {

std::uint32_t crc32(const unsigned char* data, std::size_t size) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ data[i]) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

void put_u32(std::vector<unsigned char>& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<unsigned char>(v >> shift));
}

bool valid_keyword(const std::string& k) {
  if (k.empty() || k.size() > 79 || k.front() == ' ' || k.back() == ' ') return false;
  for (std::size_t i = 0; i < k.size(); ++i) {
    const auto c = static_cast<unsigned char>(k[i]);
    if (c < 32 || c == 127 || (c == ' ' && k[i + 1] == ' ')) return false;
  }
  return true;
}

}  // namespace

Status insert_png_text(std::string& png, const std::string& keyword, const std::string& text) {
  if (!valid_keyword(keyword)) return make_error("'" + keyword + "' is not a PNG text keyword");
  static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  // The signature, then IHDR: length 13, "IHDR", 13 bytes, CRC. Nothing may come before IHDR.
  constexpr std::size_t kAfterHeader = 8 + 4 + 4 + 13 + 4;
  if (png.size() < kAfterHeader || !std::equal(signature, signature + 8, png.begin(),
                                               [](unsigned char a, char b) { return a == static_cast<unsigned char>(b); }) ||
      png.compare(12, 4, "IHDR") != 0) {
    return make_error("not a PNG file");
  }
  std::vector<unsigned char> chunk;
  put_u32(chunk, static_cast<std::uint32_t>(keyword.size() + 1 + text.size()));
  const std::size_t type_at = chunk.size();
  for (char c : std::string("tEXt") + keyword) chunk.push_back(static_cast<unsigned char>(c));
  chunk.push_back(0);
  for (char c : text) chunk.push_back(static_cast<unsigned char>(c));
  put_u32(chunk, crc32(chunk.data() + type_at, chunk.size() - type_at));
  png.insert(png.begin() + kAfterHeader, chunk.begin(), chunk.end());
  return Ok{};
}

}  // namespace procsdf
