// glslang compile of a CompiledScene into SPIR-V with located, source-quoting diagnostics, and the
// SPIRV-Cross reflection check of the compiled interface against ParamLayout and shader_interface.
#include "procsdf/vk/shader_compiler.h"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>
#include <glslang/build_info.h>

#include <spirv_cross/spirv_cross.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>

#include "procsdf/shader_interface.h"
#include "procsdf/vk/spirv_containment.h"

namespace procsdf::vk {
namespace {

namespace si = shader_interface;

// The compile options, in one place: compile_glsl uses them and compiler_identity names them, so
// the SPIR-V disk cache's key changes whenever one of them does.
constexpr int kGlslVersion = 460;
constexpr int kVulkanClientVersion = 100;
constexpr glslang::EShTargetClientVersion kTargetVulkan = glslang::EShTargetVulkan_1_1;
constexpr glslang::EShTargetLanguageVersion kTargetSpirv = glslang::EShTargetSpv_1_3;
constexpr int kMessages = EShMsgSpvRules | EShMsgVulkanRules;

void initialise_glslang_once() {
  // glslang's process-wide tables; never finalised, as other threads may still be compiling
  // when a static destructor would run.
  static std::once_flag once;
  std::call_once(once, [] { glslang::InitializeProcess(); });
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
  }
  return lines;
}

// Line `line` (1-based) of the source that glslang's `file:line` refers to, or 0 when unknown.
// "0" is glslang's name for the first (only) source string before any named #line directive.
int source_line_for(const CompiledScene& scene, const std::string& file, int line,
                    std::size_t source_line_count) {
  if (file == scene.source_name || file == "0") {
    return line >= 1 && static_cast<std::size_t>(line) <= source_line_count ? line : 0;
  }
  for (std::size_t i = 0; i < scene.line_origins.size(); ++i) {
    if (scene.line_origins[i].line == line && scene.line_origins[i].file == file) {
      return static_cast<int>(i + 1);
    }
  }
  return 0;
}

// The generated source from 3 lines before to 3 lines after `line`, numbered, '>' marking it.
std::string quote_source(const std::vector<std::string>& lines, int line, const std::string& name) {
  const int first = std::max(1, line - 3);
  const int last = std::min(static_cast<int>(lines.size()), line + 3);
  std::string out = "\n  " + name + " source around line " + std::to_string(line) + ":";
  const std::size_t width = std::to_string(last).size();
  for (int i = first; i <= last; ++i) {
    std::string number = std::to_string(i);
    number.insert(0, width - number.size(), ' ');
    out += "\n  " + std::string(i == line ? "> " : "  ") + number + " | " + lines[i - 1];
  }
  return out;
}

// One Diagnostic per ERROR line of a glslang info log.
Diagnostics parse_glslang_log(const std::string& log, const CompiledScene& scene) {
  // "ERROR: file:line: message"; the file may itself hold colons (C:\...), so match lazily up to
  // the first ":<digits>: ".
  static const std::regex located(R"(^ERROR: (.+?):(\d+): (.*)$)");
  static const std::regex summary(R"(^ERROR: \d+ compilation errors?\..*$)");
  const std::vector<std::string> source_lines = split_lines(scene.source);
  Diagnostics out;
  for (const std::string& entry : split_lines(log)) {
    std::smatch m;
    if (std::regex_match(entry, m, located)) {
      std::string message = m[3].str();
      while (!message.empty() && message.back() == ' ') message.pop_back();  // glslang pads
      Diagnostic d = make_error(std::move(message));
      d.file = m[1].str() == "0" ? scene.source_name : m[1].str();
      d.line = std::stoi(m[2].str());
      const int at = source_line_for(scene, m[1].str(), d.line, source_lines.size());
      if (at > 0) {
        if (static_cast<std::size_t>(at) <= scene.line_origins.size()) {
          d.node = scene.line_origins[at - 1].node;
        }
        d.message += quote_source(source_lines, at, scene.source_name);
      }
      out.push_back(std::move(d));
    } else if (entry.rfind("ERROR: ", 0) == 0 && !std::regex_match(entry, summary)) {
      out.push_back(make_error(entry.substr(7), scene.source_name));
    }
  }
  return out;
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// ---- reflection ----

struct ExpectedType {
  spirv_cross::SPIRType::BaseType base;
  std::uint32_t vecsize;
};

ExpectedType expected_type(FieldType type) {
  using B = spirv_cross::SPIRType::BaseType;
  switch (type) {
    case FieldType::Float: return {B::Float, 1};
    case FieldType::Int: return {B::Int, 1};
    case FieldType::UInt: return {B::UInt, 1};
    case FieldType::Vec3: return {B::Float, 3};
    case FieldType::Vec4: return {B::Float, 4};
  }
  return {B::Unknown, 0};
}

bool type_is(const spirv_cross::SPIRType& t, ExpectedType e, bool array = false) {
  return t.basetype == e.base && t.vecsize == e.vecsize && t.columns == 1 && t.array.empty() != array;
}

std::string type_text(const spirv_cross::SPIRType& t) {
  using B = spirv_cross::SPIRType::BaseType;
  std::string base;
  switch (t.basetype) {
    case B::Float: base = t.vecsize == 1 ? "float" : "vec"; break;
    case B::Int: base = t.vecsize == 1 ? "int" : "ivec"; break;
    case B::UInt: base = t.vecsize == 1 ? "uint" : "uvec"; break;
    case B::Double: base = t.vecsize == 1 ? "double" : "dvec"; break;
    case B::Struct: base = "struct"; break;
    default: base = "type#" + std::to_string(static_cast<int>(t.basetype)); break;
  }
  if (t.vecsize > 1 && t.basetype != B::Struct) base += std::to_string(t.vecsize);
  if (t.columns > 1) base += "x" + std::to_string(t.columns);
  if (!t.array.empty()) base += "[]";
  return base;
}

void check_params_block(const spirv_cross::Compiler& comp, const spirv_cross::Resource& block,
                        const ParamLayout& layout, Diagnostics& errors) {
  const spirv_cross::SPIRType& type = comp.get_type(block.base_type_id);
  struct Member {
    std::string name;
    std::uint32_t offset;
    const spirv_cross::SPIRType* type;
  };
  std::vector<Member> members;
  for (std::uint32_t i = 0; i < type.member_types.size(); ++i) {
    members.push_back({comp.get_member_name(block.base_type_id, i),
                       comp.type_struct_member_offset(type, i), &comp.get_type(type.member_types[i])});
  }
  for (const ParamField& field : layout.fields()) {
    auto it = std::find_if(members.begin(), members.end(),
                           [&](const Member& m) { return m.name == field.name; });
    if (it == members.end()) {
      errors.push_back(make_error("parameter field '" + field.name + "' (layout offset " +
                                  std::to_string(field.offset) +
                                  ") is missing from the shader's parameter block"));
      continue;
    }
    if (it->offset != field.offset) {
      errors.push_back(make_error("parameter field '" + field.name + "': shader offset " +
                                  std::to_string(it->offset) + ", layout offset " +
                                  std::to_string(field.offset)));
    }
    // A runtime-sized array reflects as length 0, whatever the layout's holds.
    const std::uint32_t shader_count = it->type->array.empty() ? 0 : it->type->array[0];
    if (shader_count != (field.runtime_sized ? 0 : field.count)) {
      errors.push_back(make_error("parameter field '" + field.name + "': shader array length " +
                                  std::to_string(shader_count) + ", layout length " +
                                  std::to_string(field.count)));
    }
    if (!type_is(*it->type, expected_type(field.type), field.count > 0 || field.runtime_sized)) {
      errors.push_back(make_error("parameter field '" + field.name + "': shader type " +
                                  type_text(*it->type) + ", layout type " +
                                  glsl_type_name(field.type)));
    }
  }
  for (const Member& m : members) {
    // GLSL forbids empty blocks, so ParamLayout::glsl_members() declares a placeholder member
    // for an empty layout; it is no mismatch.
    if (layout.fields().empty() && m.name == "unused") continue;
    if (layout.find(m.name) == nullptr) {
      errors.push_back(make_error("parameter field '" + m.name + "' (shader offset " +
                                  std::to_string(m.offset) + ") is not in the layout"));
    }
  }
  const std::size_t declared = comp.get_declared_struct_size(type);
  if (declared > layout.size_bytes()) {
    errors.push_back(make_error("the shader's parameter block is " + std::to_string(declared) +
                                " bytes; the layout's is " + std::to_string(layout.size_bytes())));
  }
}

// Whether a block's only member is an array of `base` vectors of `size` components.
bool one_array_of(const spirv_cross::Compiler& comp, const spirv_cross::SPIRType& block,
                  spirv_cross::SPIRType::BaseType base, std::uint32_t size) {
  if (block.member_types.size() != 1) return false;
  const spirv_cross::SPIRType& m = comp.get_type(block.member_types[0]);
  return m.basetype == base && m.vecsize == size && !m.array.empty();
}

void check_push_constants(const spirv_cross::Compiler& comp, const spirv_cross::Resource& block,
                          Diagnostics& errors) {
  using B = spirv_cross::SPIRType::BaseType;
  struct Expected {
    const char* name;
    std::uint32_t offset;
    ExpectedType type;
  };
  static const std::array<Expected, 10> expected = {{
      {"tile_origin", offsetof(si::PushConstants, tile_origin), {B::Int, 2}},
      {"tile_size", offsetof(si::PushConstants, tile_size), {B::Int, 2}},
      {"image_size", offsetof(si::PushConstants, image_size), {B::Int, 2}},
      {"sample_base", offsetof(si::PushConstants, sample_base), {B::UInt, 1}},
      {"sample_count", offsetof(si::PushConstants, sample_count), {B::UInt, 1}},
      {"view", offsetof(si::PushConstants, view), {B::UInt, 1}},
      {"probe_count", offsetof(si::PushConstants, probe_count), {B::UInt, 1}},
      {"accumulation_origin", offsetof(si::PushConstants, accumulation_origin), {B::Int, 2}},
      {"list_slot", offsetof(si::PushConstants, list_slot), {B::UInt, 1}},
      {"list_entries", offsetof(si::PushConstants, list_entries), {B::UInt, 1}},
  }};
  const spirv_cross::SPIRType& type = comp.get_type(block.base_type_id);
  const std::size_t size = comp.get_declared_struct_size(type);
  if (size != sizeof(si::PushConstants)) {
    errors.push_back(make_error("push constant block is " + std::to_string(size) +
                                " bytes in the shader; shader_interface::PushConstants is " +
                                std::to_string(sizeof(si::PushConstants))));
  }
  if (type.member_types.size() != expected.size()) {
    errors.push_back(make_error("push constant block has " +
                                std::to_string(type.member_types.size()) + " members in the shader; "
                                "shader_interface::PushConstants has " +
                                std::to_string(expected.size())));
    return;
  }
  for (std::uint32_t i = 0; i < expected.size(); ++i) {
    const std::uint32_t offset = comp.type_struct_member_offset(type, i);
    const spirv_cross::SPIRType& member = comp.get_type(type.member_types[i]);
    const std::string name = comp.get_member_name(block.base_type_id, i);
    if (offset != expected[i].offset) {
      errors.push_back(make_error("push constant '" + name + "': shader offset " +
                                  std::to_string(offset) + ", PushConstants::" + expected[i].name +
                                  " offset " + std::to_string(expected[i].offset)));
    }
    if (!type_is(member, expected[i].type)) {
      errors.push_back(make_error("push constant '" + name + "': shader type " + type_text(member) +
                                  " does not match PushConstants::" + expected[i].name));
    }
  }
}

std::string binding_text(std::uint32_t set, std::uint32_t binding) {
  return "set " + std::to_string(set) + " binding " + std::to_string(binding);
}

}  // namespace

Result<CompileResult> compile_glsl(const CompiledScene& scene) {
  initialise_glslang_once();
  const auto start = std::chrono::steady_clock::now();

  const EShMessages messages = static_cast<EShMessages>(kMessages);
  glslang::TShader shader(EShLangCompute);
  const char* text = scene.source.c_str();
  const int length = static_cast<int>(scene.source.size());
  // Named, so lines before the first #line are reported as "<source_name>:N" rather than "0:N".
  const char* name = scene.source_name.c_str();
  shader.setStringsWithLengthsAndNames(&text, &length, &name, 1);
  shader.setEnvInput(glslang::EShSourceGlsl, EShLangCompute, glslang::EShClientVulkan,
                     kVulkanClientVersion);
  shader.setEnvClient(glslang::EShClientVulkan, kTargetVulkan);
  shader.setEnvTarget(glslang::EShTargetSpv, kTargetSpirv);
  if (!shader.parse(GetDefaultResources(), kGlslVersion, false, messages)) {
    Diagnostics errors = parse_glslang_log(shader.getInfoLog(), scene);
    if (errors.empty()) {
      errors.push_back(make_error("glslang failed: " + std::string(shader.getInfoLog()),
                                  scene.source_name));
    }
    return errors;
  }
  glslang::TProgram program;
  program.addShader(&shader);
  if (!program.link(messages)) {
    Diagnostics errors = parse_glslang_log(program.getInfoLog(), scene);
    if (errors.empty()) {
      errors.push_back(make_error("glslang link failed: " + std::string(program.getInfoLog()),
                                  scene.source_name));
    }
    return errors;
  }
  CompileResult out;
  spv::SpvBuildLogger logger;
  glslang::SpvOptions options;  // the defaults: no debug info, no optimizer (see compiler_identity)
  glslang::GlslangToSpv(*program.getIntermediate(EShLangCompute), out.spirv, &logger, &options);
  const std::string spv_messages = logger.getAllMessages();
  if (out.spirv.empty()) {
    return make_error("glslang produced no SPIR-V: " + spv_messages, scene.source_name);
  }
  out.glslang_ms = ms_since(start);
  return out;
}

std::string compiler_identity() {
  // SpvOptions are left at their defaults; say so, so a change there must change this text too.
  return "glslang " + std::to_string(GLSLANG_VERSION_MAJOR) + "." +
         std::to_string(GLSLANG_VERSION_MINOR) + "." + std::to_string(GLSLANG_VERSION_PATCH) +
         GLSLANG_VERSION_FLAVOR + "; compute glsl " + std::to_string(kGlslVersion) + " vulkan" +
         std::to_string(kVulkanClientVersion) + " client " + std::to_string(kTargetVulkan) +
         " spirv " + std::to_string(kTargetSpirv) + " messages " + std::to_string(kMessages) +
         " default resources; SpvOptions default";
}

Status check_reflection(const std::vector<std::uint32_t>& spirv, const CompiledScene& scene) {
  // First what the module may do at all: every module the renderer and the probes run passes
  // here, compiled or from a cache, so custom code cannot get past it.
  if (Status contained = check_spirv_containment(spirv, scene.source_name); !contained) return contained;
  Diagnostics errors;
  // SPIRV-Cross reports malformed input by throwing; keep that inside this function.
  try {
    const spirv_cross::Compiler comp(spirv);
    for (std::uint32_t axis = 0; axis < 3; ++axis) {
      const std::uint32_t size = comp.get_execution_mode_argument(spv::ExecutionModeLocalSize, axis);
      const std::uint32_t want = axis < 2 ? si::kWorkgroupSize : 1;
      if (size != want) {
        errors.push_back(make_error("workgroup size along " + std::string(1, "xyz"[axis]) + " is " +
                                    std::to_string(size) + "; the host dispatches for " +
                                    std::to_string(want)));
      }
    }

    const spirv_cross::ShaderResources res = comp.get_shader_resources();
    auto set_of = [&](const spirv_cross::Resource& r) {
      return comp.get_decoration(r.id, spv::DecorationDescriptorSet);
    };
    auto binding_of = [&](const spirv_cross::Resource& r) {
      return comp.get_decoration(r.id, spv::DecorationBinding);
    };

    bool params_found = false;
    for (const spirv_cross::Resource& r : res.storage_buffers) {
      const std::uint32_t set = set_of(r);
      const std::uint32_t binding = binding_of(r);
      const spirv_cross::SPIRType& type = comp.get_type(r.base_type_id);
      if (set != 0) {
        errors.push_back(make_error("storage buffer '" + r.name + "' is at " +
                                    binding_text(set, binding) + "; procsdf binds set 0 only"));
      } else if (binding == si::kBindingParams) {
        params_found = true;
        check_params_block(comp, r, scene.layout, errors);
      } else if (binding == si::kBindingStats) {
        const std::size_t size = comp.get_declared_struct_size(type);
        if (size != si::kCounterCount * sizeof(std::uint32_t)) {
          errors.push_back(make_error("stats block at binding " + std::to_string(binding) + " is " +
                                      std::to_string(size) + " bytes; the host allocates " +
                                      std::to_string(si::kCounterCount * 4)));
        }
      } else if (binding == si::kBindingProbe) {
        if (!one_array_of(comp, type, spirv_cross::SPIRType::Float, 4)) {
          errors.push_back(make_error("probe block at binding " + std::to_string(binding) +
                                      " must hold one vec4 array"));
        }
      } else if (binding == si::kBindingLists) {
        if (!one_array_of(comp, type, spirv_cross::SPIRType::UInt, 1)) {
          errors.push_back(make_error("lists block at binding " + std::to_string(binding) +
                                      " must hold one uint array"));
        }
      } else {
        errors.push_back(make_error("storage buffer '" + r.name + "' at " +
                                    binding_text(set, binding) +
                                    " is not part of the procsdf interface"));
      }
    }
    if (!params_found && !scene.layout.fields().empty()) {
      errors.push_back(make_error("the shader has no parameter block at set 0 binding " +
                                  std::to_string(si::kBindingParams)));
    }

    for (const spirv_cross::Resource& r : res.storage_images) {
      const std::uint32_t set = set_of(r);
      const std::uint32_t binding = binding_of(r);
      const spirv_cross::SPIRType& type = comp.get_type(r.type_id);
      if (set != 0 || binding != si::kBindingAccumulation) {
        errors.push_back(make_error("storage image '" + r.name + "' is at " +
                                    binding_text(set, binding) +
                                    "; the accumulation image is at set 0 binding " +
                                    std::to_string(si::kBindingAccumulation)));
      } else if (type.image.format != spv::ImageFormatRgba32f || type.image.dim != spv::Dim2D) {
        errors.push_back(make_error("storage image '" + r.name + "' must be a 2D rgba32f image"));
      }
    }

    for (const spirv_cross::Resource& r : res.sampled_images) {
      const std::uint32_t set = set_of(r);
      const std::uint32_t binding = binding_of(r);
      const spirv_cross::SPIRType& type = comp.get_type(r.type_id);
      if (set != 0 || binding != si::kBindingParamTexels || type.image.dim != spv::DimBuffer) {
        errors.push_back(make_error("sampled image '" + r.name + "' at " + binding_text(set, binding) +
                                    " is not part of the procsdf interface; the parameter block's texel buffer is "
                                    "a samplerBuffer at set 0 binding " + std::to_string(si::kBindingParamTexels)));
      }
    }

    if (res.push_constant_buffers.size() > 1) {
      errors.push_back(make_error("the shader declares more than one push constant block"));
    }
    for (const spirv_cross::Resource& r : res.push_constant_buffers) check_push_constants(comp, r, errors);

    auto reject = [&](const spirv_cross::SmallVector<spirv_cross::Resource>& list, const char* kind) {
      for (const spirv_cross::Resource& r : list) {
        errors.push_back(make_error(std::string(kind) + " '" + r.name + "' at " +
                                    binding_text(set_of(r), binding_of(r)) +
                                    " is not part of the procsdf interface"));
      }
    };
    reject(res.uniform_buffers, "uniform buffer");
    reject(res.separate_images, "texture");
    reject(res.separate_samplers, "sampler");
    reject(res.atomic_counters, "atomic counter");
    reject(res.acceleration_structures, "acceleration structure");
  } catch (const std::exception& e) {
    return make_error(std::string("SPIR-V reflection failed: ") + e.what());
  }
  if (!errors.empty()) return errors;
  return Ok{};
}

bool has_specialization_constant(const std::vector<std::uint32_t>& spirv, std::uint32_t constant_id) {
  try {
    const spirv_cross::Compiler comp(spirv);
    for (const spirv_cross::SpecializationConstant& c : comp.get_specialization_constants()) {
      if (c.constant_id == constant_id) return true;
    }
  } catch (const std::exception&) {
  }
  return false;
}

}  // namespace procsdf::vk
