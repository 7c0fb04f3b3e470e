// std430 layout of the parameter block (see param_layout.h).
#include "procsdf/param_layout.h"

#include "procsdf/compiled_scene.h"

namespace procsdf {

const char* glsl_type_name(FieldType type) {
  switch (type) {
    case FieldType::Float: return "float";
    case FieldType::Int: return "int";
    case FieldType::UInt: return "uint";
    case FieldType::Vec3: return "vec3";
    case FieldType::Vec4: return "vec4";
  }
  return "float";
}

std::uint32_t std430_size(FieldType type) {
  switch (type) {
    case FieldType::Vec3: return 12;
    case FieldType::Vec4: return 16;
    default: return 4;
  }
}

std::uint32_t std430_alignment(FieldType type) {
  // std430: a vec3 aligns like a vec4 but occupies 12 bytes, so a scalar may follow in its tail.
  return (type == FieldType::Vec3 || type == FieldType::Vec4) ? 16 : 4;
}

std::uint32_t ParamLayout::add(std::string name, FieldType type) {
  const std::uint32_t align = std430_alignment(type);
  const std::uint32_t offset = (end_ + align - 1) / align * align;
  fields_.push_back(ParamField{std::move(name), type, offset});
  end_ = offset + std430_size(type);
  return offset;
}

std::uint32_t ParamLayout::add_vec4_array(std::string name, std::uint32_t count) {
  const std::uint32_t offset = (end_ + 15) / 16 * 16;
  fields_.push_back(ParamField{std::move(name), FieldType::Vec4, offset, count});
  end_ = offset + 16 * count;
  return offset;
}

std::uint32_t ParamLayout::add_runtime_vec4_array(std::string name, std::uint32_t count) {
  const std::uint32_t offset = add_vec4_array(std::move(name), count);
  fields_.back().runtime_sized = true;
  return offset;
}

const ParamField* ParamLayout::find(std::string_view name) const {
  for (const ParamField& f : fields_)
    if (f.name == name) return &f;
  return nullptr;
}

std::uint32_t ParamLayout::size_bytes() const {
  const std::uint32_t size = (end_ + 15) / 16 * 16;
  return size == 0 ? 16 : size;
}

bool ParamLayout::accepts(std::size_t bytes) const {
  if (bytes == size_bytes()) return true;
  if (fields_.empty() || !fields_.back().runtime_sized) return false;
  return bytes >= fields_.back().offset + 16 && bytes % 16 == 0;
}

void ParamLayout::resize_runtime_array(std::size_t bytes) {
  ParamField& tail = fields_.back();
  tail.count = std::uint32_t((bytes - tail.offset) / 16);
  end_ = tail.offset + 16 * tail.count;
}

std::string ParamLayout::glsl_members() const {
  std::string out;
  for (const ParamField& f : fields_) {
    out += "    ";
    out += glsl_type_name(f.type);
    out += ' ';
    out += f.name;
    if (f.runtime_sized) out += "[]";
    else if (f.count > 0) out += "[" + std::to_string(f.count) + "]";
    out += ";\n";
  }
  if (fields_.empty()) out += "    vec4 unused;\n";
  return out;
}

std::uint64_t fnv1a_64(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t structure_hash(const std::string& source) {
  std::uint64_t h = 1469598103934665603ull;
  std::size_t at = 0;
  while (at < source.size()) {
    std::size_t end = source.find('\n', at);
    end = end == std::string::npos ? source.size() : end + 1;
    const std::size_t first = source.find_first_not_of(" \t", at);
    const bool marker = first < end && source.compare(first, 6, "#line ") == 0;
    if (!marker)
      for (std::size_t i = at; i < end; ++i) {
        h ^= static_cast<unsigned char>(source[i]);
        h *= 1099511628211ull;
      }
    at = end;
  }
  return h;
}

}  // namespace procsdf
