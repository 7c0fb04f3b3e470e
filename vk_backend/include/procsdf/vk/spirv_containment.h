// The SPIR-V every procsdf module must keep to before it reaches the driver: the capabilities,
// extensions, instruction sets, addressing and storage classes of the project's own kernels, and
// arrays of a bounded size. Custom GLSL is compiled into the same module as the renderer's code, and
// a driver runs whatever SPIR-V it is given: with GL_EXT_buffer_reference a pointer made from an
// integer reads and writes the process's memory on a CPU device (lavapipe). The custom file's
// #extension lines are checked first (scan_custom_code); this check is the one that holds whatever
// the GLSL said (a macro, a glslang quirk, a poisoned disk cache). docs/ROBUSTNESS.md, "What a
// shader can do".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "procsdf/diagnostics.h"

namespace procsdf::vk {

// Walks the module's words and refuses, one diagnostic each (at `module_name`): an OpCapability
// or OpExtension outside the lists below, an OpExtInstImport other than GLSL.std.450, an
// addressing model other than Logical or a memory model other than GLSL450, a pointer or variable
// in a storage class the kernels do not use (PhysicalStorageBuffer among them), an array of a
// function, private or workgroup variable with more than limits::kMaxCustomArrayScalars scalars
// (or a length that is no constant), and words that are no well-formed SPIR-V.
Status check_spirv_containment(const std::vector<std::uint32_t>& spirv, const std::string& module_name = {});

// The capabilities and storage classes allowed, by name, for messages and docs.
const std::vector<std::string>& allowed_spirv_capabilities();
const std::vector<std::string>& allowed_spirv_storage_classes();

}  // namespace procsdf::vk
