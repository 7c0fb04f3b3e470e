// The sampler's Sobol points (glsl_templates/sampler.glsl): its direction numbers are written
// out as constants, one line per low bit of the index, and continued by a loop for the others. They are read from the template here and
// checked against the recurrences of their primitive polynomials, computed on the CPU, and the
// points they make against the properties of Sobol's sequence.
#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "procsdf/glsl_templates.h"

namespace {

// Dimensions 1 to 3's direction numbers, bit by bit, as the template writes them: one line for
// each of the low bits, then a loop that continues the recurrences from three starting values
// for the higher bits.
struct DirectionNumbers {
  std::vector<std::array<std::uint32_t, 3>> by_bit;
  std::vector<int> bits;  // the index bit each line reads, in order
  std::array<std::array<std::uint32_t, 3>, 3> loop_start{};  // p3, p2, p1: the loop's v_{k-3..k-1}
  bool loop_recurrence = false;  // the loop's line is the three recurrences
};

DirectionNumbers read_template_directions() {
  const char* text = procsdf::find_glsl_template("sampler.glsl");
  REQUIRE(text != nullptr);
  const std::string source(text);
  const std::size_t begin = source.find("uvec4 sobol4(uint index) {");
  REQUIRE(begin != std::string::npos);
  const std::size_t end = source.find("\n}", begin);
  REQUIRE(end != std::string::npos);
  const std::string body = source.substr(begin, end - begin);
  const std::regex line(
      R"(x \^= uvec3\(0x([0-9a-f]{8})u, 0x([0-9a-f]{8})u, 0x([0-9a-f]{8})u\) & uvec3\(0u - \(\(index >> (\d+)u\) & 1u\)\);)");
  DirectionNumbers d;
  for (auto it = std::sregex_iterator(body.begin(), body.end(), line); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    d.by_bit.push_back({std::uint32_t(std::stoul(m[1], nullptr, 16)), std::uint32_t(std::stoul(m[2], nullptr, 16)),
                        std::uint32_t(std::stoul(m[3], nullptr, 16))});
    d.bits.push_back(std::stoi(m[4]));
  }
  const std::regex start(R"(uvec3 p(\d) = uvec3\(0x([0-9a-f]{8})u, 0x([0-9a-f]{8})u, 0x([0-9a-f]{8})u\);)");
  for (auto it = std::sregex_iterator(body.begin(), body.end(), start); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const int which = std::stoi(m[1]);  // p3 is v_{k-3}
    REQUIRE((which >= 1 && which <= 3));
    d.loop_start[std::size_t(3 - which)] = {std::uint32_t(std::stoul(m[2], nullptr, 16)),
                                            std::uint32_t(std::stoul(m[3], nullptr, 16)),
                                            std::uint32_t(std::stoul(m[4], nullptr, 16))};
  }
  d.loop_recurrence =
      body.find("for (uint k = " + std::to_string(d.bits.size()) + "u; k < 32u && (index >> k) != 0u; ++k) {") !=
          std::string::npos &&
      body.find("uvec3 v = uvec3(p1.x ^ (p1.x >> 1u), p1.y ^ p2.y ^ (p2.y >> 2u), p2.z ^ p3.z ^ (p3.z >> 3u));") !=
          std::string::npos;
  return d;
}

// The direction numbers from the recurrences: x + 1 (m1 = 1), x^2 + x + 1 (m = 1, 3) and
// x^3 + x + 1 (m = 1, 3, 1), Joe and Kuo's first three.
std::vector<std::array<std::uint32_t, 3>> recurrence_directions() {
  std::vector<std::array<std::uint32_t, 3>> v(32);
  for (int i = 0; i < 32; ++i) {
    // dim 1, degree 1: v_i = v_{i-1} ^ (v_{i-1} >> 1)
    v[i][0] = i == 0 ? 0x80000000u : v[i - 1][0] ^ (v[i - 1][0] >> 1);
    // dim 2, degree 2 (a = 1): v_i = v_{i-1} ^ v_{i-2} ^ (v_{i-2} >> 2)
    if (i < 2)
      v[i][1] = std::uint32_t(i == 0 ? 1u : 3u) << (31 - i);
    else
      v[i][1] = v[i - 1][1] ^ v[i - 2][1] ^ (v[i - 2][1] >> 2);
    // dim 3, degree 3 (a = 1, x^3 + x + 1: the middle coefficient 0): v_i = v_{i-2} ^ v_{i-3} ^ (v_{i-3} >> 3)
    if (i < 3)
      v[i][2] = std::uint32_t(i == 0 ? 1u : i == 1 ? 3u : 1u) << (31 - i);
    else
      v[i][2] = v[i - 2][2] ^ v[i - 3][2] ^ (v[i - 3][2] >> 3);
  }
  return v;
}

std::array<std::uint32_t, 4> sobol4(std::uint32_t index, const DirectionNumbers& d) {
  std::uint32_t reversed = 0;
  for (int b = 0; b < 32; ++b)
    if (index & (1u << b)) reversed |= 1u << (31 - b);
  std::array<std::uint32_t, 4> x{reversed, 0, 0, 0};
  for (std::size_t line = 0; line < d.bits.size(); ++line)
    if (index & (1u << d.bits[line]))
      for (int k = 0; k < 3; ++k) x[1 + k] ^= d.by_bit[line][k];
  // The template's loop, from its starting values.
  auto p3 = d.loop_start[0], p2 = d.loop_start[1], p1 = d.loop_start[2];
  for (std::uint32_t k = std::uint32_t(d.bits.size()); k < 32 && (index >> k) != 0; ++k) {
    const std::array<std::uint32_t, 3> v = {p1[0] ^ (p1[0] >> 1), p1[1] ^ p2[1] ^ (p2[1] >> 2),
                                            p2[2] ^ p3[2] ^ (p3[2] >> 3)};
    if ((index >> k) & 1u)
      for (int c = 0; c < 3; ++c) x[1 + c] ^= v[c];
    p3 = p2;
    p2 = p1;
    p1 = v;
  }
  return x;
}

// Sobol's first three dimensions past 0 at `index`, from the recurrences' 32 direction numbers.
std::array<std::uint32_t, 3> sobol_reference(std::uint32_t index) {
  static const std::vector<std::array<std::uint32_t, 3>> v = recurrence_directions();
  std::array<std::uint32_t, 3> x{};
  for (int b = 0; b < 32; ++b)
    if (index & (1u << b))
      for (int c = 0; c < 3; ++c) x[c] ^= v[std::size_t(b)][c];
  return x;
}

}  // namespace

TEST_CASE("sampler: the written-out Sobol direction numbers follow their recurrences bit by bit") {
  const DirectionNumbers d = read_template_directions();
  REQUIRE(d.by_bit.size() == 16);
  const std::vector<std::array<std::uint32_t, 3>> expected = recurrence_directions();
  for (int b = 0; b < 16; ++b) {
    CAPTURE(b);
    CHECK(d.bits[b] == b);
    for (int k = 0; k < 3; ++k) {
      CAPTURE(k);
      CHECK(d.by_bit[b][k] == expected[b][k]);
    }
  }
  // The loop for the higher bits starts from the last three lines and is the recurrences.
  for (int j = 0; j < 3; ++j) CHECK(d.loop_start[std::size_t(j)] == expected[std::size_t(13 + j)]);
  CHECK(d.loop_recurrence);
  // So every index, high bits included, gives Sobol's points.
  std::uint32_t index = 12345;
  bool all = true;
  for (int i = 0; i < 2000; ++i) {
    index = index * 1664525u + 1013904223u;
    const auto x = sobol4(i < 1000 ? index : index >> 15, d);
    all = all && std::array<std::uint32_t, 3>{x[1], x[2], x[3]} == sobol_reference(i < 1000 ? index : index >> 15);
  }
  CHECK(all);
}

TEST_CASE("sampler: the first 2^m Sobol points stratify each dimension and dimensions 0 and 1 form a (0 m 2)-net") {
  const DirectionNumbers d = read_template_directions();
  REQUIRE(d.by_bit.size() == 16);
  for (int m = 1; m <= 10; ++m) {
    CAPTURE(m);
    const std::uint32_t n = 1u << m;
    std::vector<std::array<std::uint32_t, 4>> points;
    for (std::uint32_t i = 0; i < n; ++i) points.push_back(sobol4(i, d));
    // Each dimension alone: one point in each interval [k / n, (k + 1) / n).
    for (int dim = 0; dim < 4; ++dim) {
      std::set<std::uint32_t> cells;
      for (const auto& p : points) cells.insert(p[dim] >> (32 - m));
      CHECK(cells.size() == n);
    }
    // Dimensions 0 and 1: one point in every elementary box of area 1 / n, of every shape.
    for (int a = 0; a <= m; ++a) {
      const int b = m - a;
      std::set<std::uint64_t> boxes;
      for (const auto& p : points) {
        const std::uint64_t x = a == 0 ? 0 : p[0] >> (32 - a);
        const std::uint64_t y = b == 0 ? 0 : p[1] >> (32 - b);
        boxes.insert((x << 32) | y);
      }
      CAPTURE(a);
      CHECK(boxes.size() == n);
    }
  }
}
