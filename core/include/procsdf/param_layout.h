// The parameter block: every value a scene's shader reads that a user can change without a
// recompile (camera, sky, render settings, node parameters, material parameters) lives in one
// std430 storage buffer. ParamLayout is the single description of that buffer: the generator
// emits the GLSL block from it, the host packs values by it, and the backend checks it against
// the SPIR-V's reflection so the two can never silently disagree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace procsdf {

enum class FieldType { Float, Int, UInt, Vec3, Vec4 };

const char* glsl_type_name(FieldType type);
std::uint32_t std430_size(FieldType type);
std::uint32_t std430_alignment(FieldType type);

struct ParamField {
  std::string name;  // a valid GLSL identifier, unique in the block
  FieldType type;
  std::uint32_t offset;  // bytes from the start of the block, std430 rules
  std::uint32_t count = 0;  // 0: one value; n: an array of n (vec4 only, stride 16)
  // The array is declared without a length (the block's last member): code of the same text
  // then serves blocks of any length, as the generic program's does (generator.h).
  bool runtime_sized = false;
};

class ParamLayout {
 public:
  // Appends a field at the next std430 position and returns its offset.
  std::uint32_t add(std::string name, FieldType type);
  // Appends an array of `count` vec4s (std430 stride 16) and returns its offset.
  std::uint32_t add_vec4_array(std::string name, std::uint32_t count);
  // The same, declared `name[]`: it must be the last field.
  std::uint32_t add_runtime_vec4_array(std::string name, std::uint32_t count);

  const std::vector<ParamField>& fields() const { return fields_; }
  const ParamField* find(std::string_view name) const;
  // Size in bytes, rounded up to 16 so the buffer is never empty or misaligned.
  std::uint32_t size_bytes() const;
  // Whether a block of `bytes` fits: size_bytes(), or, where the last field is runtime-sized, any
  // whole number of texels from that array's offset on (the same code reads an array of any
  // length: the generic program's, a pruned fold's lists, whose length follows the values).
  bool accepts(std::size_t bytes) const;
  // With a runtime-sized last array, the layout whose array holds a block of `bytes`
  // (accepts(bytes) must hold).
  void resize_runtime_array(std::size_t bytes);

  // GLSL member declarations, one per line, in offset order ("    float n3_radius;").
  std::string glsl_members() const;

 private:
  std::vector<ParamField> fields_;
  std::uint32_t end_ = 0;
};

// The bytes of a parameter block, filled by field offset.
class ParamBlock {
 public:
  ParamBlock() = default;
  explicit ParamBlock(const ParamLayout& layout) : bytes_(layout.size_bytes(), std::byte{0}) {}

  void set_float(std::uint32_t offset, float v) { put(offset, &v, 4); }
  void set_int(std::uint32_t offset, std::int32_t v) { put(offset, &v, 4); }
  void set_uint(std::uint32_t offset, std::uint32_t v) { put(offset, &v, 4); }
  void set_vec3(std::uint32_t offset, float x, float y, float z) {
    const float v[3] = {x, y, z};
    put(offset, v, 12);
  }
  void set_vec4(std::uint32_t offset, float x, float y, float z, float w) {
    const float v[4] = {x, y, z, w};
    put(offset, v, 16);
  }
  float get_float(std::uint32_t offset) const {
    float v;
    std::memcpy(&v, bytes_.data() + offset, 4);
    return v;
  }

  const std::vector<std::byte>& bytes() const { return bytes_; }
  std::size_t size() const { return bytes_.size(); }
  const void* data() const { return bytes_.data(); }
  bool operator==(const ParamBlock&) const = default;

 private:
  void put(std::uint32_t offset, const void* src, std::size_t n) {
    std::memcpy(bytes_.data() + offset, src, n);
  }
  std::vector<std::byte> bytes_;
};

}  // namespace procsdf
