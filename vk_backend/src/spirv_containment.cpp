// See spirv_containment.h. A linear walk over the module's instructions, no SPIR-V library: the
// words are the driver's input, so the check reads them exactly as the driver will. Its own file,
// because glslang's spirv.hpp (whose names it uses, with glslang's enum-to-name tables for
// messages) and SPIRV-Cross's define the same namespace.
#include "procsdf/vk/spirv_containment.h"

#include <glslang/SPIRV/doc.h>
#include <glslang/SPIRV/spirv.hpp>

#include <algorithm>
#include <cstring>
#include <map>
#include <set>

#include "procsdf/limits.h"

namespace procsdf::vk {
namespace {

// What the project's own kernels declare (render, probe, material test, display and the generic
// program, compiled by compile_glsl; docs/ROBUSTNESS.md lists them): nothing more is needed to
// run a custom node or material, and each addition is a power the renderer was not built for.
// Int64 and Float64 arithmetic, PhysicalStorageBufferAddresses (pointers into memory), the
// non-semantic debug printf and ray queries are among what stays out.
const std::vector<spv::Capability>& capabilities() {
  static const std::vector<spv::Capability> allowed = {
      spv::CapabilityShader,          // every Vulkan shader
      spv::CapabilitySampledBuffer,   // the parameter block's texel buffer (usamplerBuffer)
      spv::CapabilityImageQuery,      // imageSize / textureSize
      spv::CapabilityGroupNonUniform, spv::CapabilityGroupNonUniformVote,  // the generic program's subgroup votes
      spv::CapabilityGroupNonUniformArithmetic,  // the render kernel's counters, summed per subgroup
  };
  return allowed;
}

// Where the kernels keep data: their own functions' and private variables, the built-in inputs,
// push constants, the storage buffers and the images and texel buffer of set 0. No Workgroup (no
// kernel shares memory), no Uniform, no PhysicalStorageBuffer (memory addressed by a number).
const std::vector<spv::StorageClass>& storage_classes() {
  static const std::vector<spv::StorageClass> allowed = {
      spv::StorageClassFunction,     spv::StorageClassPrivate,       spv::StorageClassInput,
      spv::StorageClassPushConstant, spv::StorageClassStorageBuffer, spv::StorageClassUniformConstant,
  };
  return allowed;
}

std::string capability_name(std::uint32_t c) {
  const char* n = spv::CapabilityString(int(c));
  return n && std::strcmp(n, "Bad") != 0 ? n : "capability " + std::to_string(c);
}

std::string storage_class_name(std::uint32_t s) {
  const char* n = spv::StorageClassString(int(s));
  return n && std::strcmp(n, "Bad") != 0 ? n : "storage class " + std::to_string(s);
}

// A literal string operand: words from `first` up to the instruction's end, nul-terminated.
std::string literal_string(const std::uint32_t* words, std::size_t first, std::size_t count) {
  std::string s;
  for (std::size_t i = first; i < count; ++i)
    for (int b = 0; b < 4; ++b) {
      const char c = char((words[i] >> (8 * b)) & 0xffu);
      if (c == '\0') return s;
      s.push_back(c);
    }
  return s;
}

constexpr const char* kWhy =
    "; procsdf's kernels do not use it and custom code may not (docs/CUSTOM_NODES.md, \"What custom code may use\")";

}  // namespace

const std::vector<std::string>& allowed_spirv_capabilities() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (spv::Capability c : capabilities()) out.push_back(capability_name(c));
    return out;
  }();
  return names;
}

const std::vector<std::string>& allowed_spirv_storage_classes() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (spv::StorageClass s : storage_classes()) out.push_back(storage_class_name(s));
    return out;
  }();
  return names;
}

Status check_spirv_containment(const std::vector<std::uint32_t>& spirv, const std::string& module_name) {
  Diagnostics errors;
  auto refuse = [&](const std::string& message) {
    if (errors.size() < 20) errors.push_back(make_error(message, module_name));
  };
  if (spirv.size() < 5 || spirv[0] != spv::MagicNumber) return make_error("not a SPIR-V module (no magic number)", module_name);

  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  };
  // Types as far as array sizes need them: the scalars each type holds, the value of each integer
  // constant, and what each pointer type points at.
  std::map<std::uint32_t, std::uint64_t> scalars;
  std::map<std::uint32_t, std::uint64_t> constants;
  std::map<std::uint32_t, std::uint32_t> pointee;
  std::set<std::uint32_t> unknown_lengths;  // arrays whose length is a computed specialization constant
  std::set<std::uint32_t> capabilities_seen, storage_seen;
  // Control flow, for loops that never end: label positions, loop headers and merges, branch
  // targets and the positions of returns.
  struct Loop {
    std::size_t header;
    std::uint32_t merge;
  };
  std::vector<Loop> loops;
  std::map<std::uint32_t, std::size_t> label_at;
  std::set<std::uint32_t> targets;
  std::vector<std::size_t> leaves;
  std::size_t block = 0;
  const std::uint64_t cap = std::uint64_t(1) << 62;
  auto scalars_of = [&](std::uint32_t id) {
    auto it = scalars.find(id);
    return it == scalars.end() ? std::uint64_t(1) : it->second;
  };

  for (std::size_t at = 5; at < spirv.size();) {
    const std::uint32_t count = spirv[at] >> 16;
    const std::uint32_t op = spirv[at] & 0xffffu;
    if (count == 0 || at + count > spirv.size()) {
      refuse("malformed SPIR-V: an instruction at word " + std::to_string(at) + " runs past the module's end");
      break;
    }
    const std::uint32_t* w = &spirv[at];
    auto operand = [&](std::uint32_t k) { return k < count ? w[k] : 0u; };
    switch (op) {
      case spv::OpCapability: {
        const std::uint32_t c = operand(1);
        const auto& allowed = capabilities();
        if (std::find(allowed.begin(), allowed.end(), spv::Capability(c)) == allowed.end() &&
            capabilities_seen.insert(c).second)
          refuse("the shader declares the SPIR-V capability " + capability_name(c) + kWhy +
                 "; allowed: " + join(allowed_spirv_capabilities()));
        break;
      }
      case spv::OpExtension:
        // The kernels need no SPIR-V extension at all (Vulkan 1.1's SPIR-V 1.3 has what they use).
        refuse("the shader uses the SPIR-V extension " + literal_string(w, 1, count) + kWhy);
        break;
      case spv::OpExtInstImport:
        if (const std::string set = literal_string(w, 2, count); set != "GLSL.std.450")
          refuse("the shader imports the instruction set " + set + kWhy + "; allowed: GLSL.std.450");
        break;
      case spv::OpMemoryModel:
        if (operand(1) != spv::AddressingModelLogical)
          refuse(std::string("the shader's addressing model is ") + spv::AddressingString(int(operand(1))) +
                 ", not Logical: pointers would be numbers" + kWhy);
        if (operand(2) != spv::MemoryModelGLSL450)
          refuse(std::string("the shader's memory model is ") + spv::MemoryString(int(operand(2))) + ", not GLSL450" + kWhy);
        break;
      case spv::OpTypeBool:
      case spv::OpTypeInt:
      case spv::OpTypeFloat: scalars[operand(1)] = 1; break;
      case spv::OpTypeVector:
      case spv::OpTypeMatrix:
        scalars[operand(1)] = std::min(cap, scalars_of(operand(2)) * operand(3));
        break;
      case spv::OpTypeStruct: {
        std::uint64_t sum = 0;
        for (std::uint32_t k = 2; k < count; ++k) sum = std::min(cap, sum + scalars_of(w[k]));
        scalars[operand(1)] = sum;
        break;
      }
      case spv::OpTypeRuntimeArray: scalars[operand(1)] = 0; break;  // a buffer's, sized by what is bound
      case spv::OpTypeArray: {
        auto length = constants.find(operand(3));
        if (length == constants.end()) {
          unknown_lengths.insert(operand(1));
          scalars[operand(1)] = cap;
        } else {
          const std::uint64_t each = scalars_of(operand(2));
          scalars[operand(1)] = each == 0 ? 0 : std::min(cap, each * std::min(cap, length->second));
          if (each != 0 && length->second > cap / each) scalars[operand(1)] = cap;
        }
        break;
      }
      case spv::OpConstant:
      case spv::OpSpecConstant:  // its default; only the renderer's own code specialises
        constants[operand(2)] = count > 4 ? (std::uint64_t(operand(4)) << 32 | operand(3)) : operand(3);
        break;
      case spv::OpTypePointer:
      case spv::OpTypeForwardPointer:
      case spv::OpVariable: {
        const std::uint32_t storage = op == spv::OpVariable ? operand(3) : operand(2);
        const auto& allowed = storage_classes();
        if (std::find(allowed.begin(), allowed.end(), spv::StorageClass(storage)) == allowed.end() &&
            storage_seen.insert(storage).second)
          refuse("the shader uses the storage class " + storage_class_name(storage) + kWhy +
                 "; allowed: " + join(allowed_spirv_storage_classes()));
        if (op == spv::OpTypePointer) pointee[operand(1)] = operand(3);
        if (op == spv::OpVariable && (storage == spv::StorageClassFunction || storage == spv::StorageClassPrivate ||
                                      storage == spv::StorageClassWorkgroup)) {
          const std::uint32_t type = pointee.count(operand(1)) ? pointee[operand(1)] : 0;
          const std::uint64_t n = scalars_of(type);
          if (unknown_lengths.count(type))
            refuse("a " + storage_class_name(storage) + " variable is an array whose length is no constant; "
                   "custom code's arrays need constant lengths (docs/ROBUSTNESS.md, \"Limits\")");
          else if (n > limits::kMaxCustomArrayScalars)
            refuse("a " + storage_class_name(storage) + " variable holds " + std::to_string(n) + " scalars, more than the " +
                   std::to_string(limits::kMaxCustomArrayScalars) +
                   " an array of custom code may hold (docs/ROBUSTNESS.md, \"Limits\")");
        }
        break;
      }
      case spv::OpLabel: label_at[operand(1)] = at; block = at; break;
      case spv::OpLoopMerge: loops.push_back({block, operand(1)}); break;
      case spv::OpBranch: targets.insert(operand(1)); break;
      case spv::OpBranchConditional: targets.insert(operand(2)), targets.insert(operand(3)); break;
      case spv::OpSwitch:  // 32-bit selectors (GLSL's int and uint): literal, label pairs
        for (std::uint32_t k = 2; k < count; k += 2) targets.insert(w[k]);
        break;
      case spv::OpReturn:
      case spv::OpReturnValue:
      case spv::OpKill:
      case spv::OpTerminateInvocation: leaves.push_back(at); break;
      default: break;
    }
    at += count;
  }
  // A loop that no branch leaves and that holds no return runs until the device stops it; the
  // code after it is unreachable, so the driver may drop it and what it would have counted (the
  // loop-limit counter included) with it: `for (;;) {}` rendered sky, silently. glslang writes a
  // structured loop's blocks between its header and its merge block.
  for (const Loop& loop : loops) {
    if (targets.count(loop.merge)) continue;
    auto merge = label_at.find(loop.merge);
    const std::size_t end = merge == label_at.end() ? spirv.size() : merge->second;
    const bool returns = std::any_of(leaves.begin(), leaves.end(), [&](std::size_t a) { return a > loop.header && a < end; });
    if (!returns)
      refuse("the shader has a loop that nothing leaves (no break, no return, no condition that ends it): it would "
             "run until the device cut it short and the code after it is dropped; custom code's loops must be able to end");
  }
  if (!errors.empty()) return errors;
  return Ok{};
}

}  // namespace procsdf::vk
