// The node and material table: one row per built-in type, read by the loader (names, parameters,
// ranges, input counts), the generator (GLSL template and function, the generic program's code),
// the bounds analysis (how the type is bounded), the CPU evaluator (its double-precision twin), the
// docs (`procsdf nodes`) and the every-node tests. Adding a node type is one row in
// node_table.cpp (its CPU twin and its bounds included: the row builders take both, so a row
// without them does not compile) and one .glsl file under glsl_templates/nodes/.
#pragma once

#include <cstdint>
#include <algorithm>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "procsdf/bounding_volumes.h"

namespace procsdf {

enum class NodeCategory { Primitive, Operation, Transform, Object };
const char* category_name(NodeCategory category);

enum class ParamKind {
  Float,
  Vec3,
  Name,  // a reference by name (an object's material)
};

struct ParamSpec {
  std::string name;
  ParamKind kind = ParamKind::Float;
  glm::dvec3 default_value{0.0};  // a Float uses .x
  double min = -1e30;             // inclusive range, per component
  double max = 1e30;
  std::string doc;
  bool nonzero_length = false;  // a Vec3 that must not be the zero vector (a normal, an axis)
  // Custom functions written for ProcSDF take a vec3 parameter as three floats; the generator
  // passes it the way the function's signature declares it.
  bool glsl_as_three_floats = false;
  // The values a scene of a few units typically takes, which the tests sample (every-node sweep,
  // bounds): within [min, max]. NaN: [-1.5, 1.5] clipped to [min, max] (test_range()).
  double typical_min = std::numeric_limits<double>::quiet_NaN();
  double typical_max = std::numeric_limits<double>::quiet_NaN();
};

// The range tests sample a parameter from: its row's typical range, else [-1.5, 1.5] within its
// allowed range.
inline std::pair<double, double> test_range(const ParamSpec& spec) {
  if (spec.typical_min == spec.typical_min && spec.typical_max == spec.typical_max)  // not NaN
    return {spec.typical_min, spec.typical_max};
  return {std::max(spec.min, -1.5), std::min(spec.max, 1.5)};
}

// A parameter's value: x for a Float, xyz for a Vec3, text for a Name.
struct ParamValue {
  glm::dvec3 v{0.0};
  std::string text;
  bool operator==(const ParamValue&) const = default;
};
using ParamValues = std::vector<ParamValue>;  // in the order of the type's ParamSpec list

// An affine map with a uniform scale: x -> scale * (rotation * x) + translation.
struct Similarity {
  glm::dmat3 rotation{1.0};
  glm::dvec3 translation{0.0};
  double scale = 1.0;

  Similarity then(const Similarity& outer) const;  // outer ∘ this
  Similarity inverse() const;
  glm::dvec3 apply(const glm::dvec3& p) const { return scale * (rotation * p) + translation; }
};

using CpuPrimitive = std::function<double(const glm::dvec3& p, const ParamValues& params)>;
using CpuOperation = std::function<double(std::span<const double> inputs, const ParamValues& params)>;
using CpuTransform = std::function<Similarity(const ParamValues& params)>;
// A custom transform's CPU twin: the point at which its input is evaluated.
using CpuPointMap = std::function<glm::dvec3(const glm::dvec3& p, const ParamValues& params)>;

// A built-in primitive's bounds from its parameters, or nullopt where it has none (a plane).
using PrimitiveBounds = std::function<std::optional<Bounds>(const ParamValues& params)>;

// How a built-in operation's surface lies relative to its inputs' (for 1-Lipschitz inputs).
struct OperationBounds {
  enum class Kind {
    Enclose,     // within the union of the inputs' bounds (union)
    Common,      // within every input's bounds (intersection)
    FirstInput,  // within the first input's bounds (subtraction, round, onion)
  } kind = Kind::Enclose;
  // How far the surface may move out past that (a smooth union's k/4, a round's radius); null: 0.
  std::function<double(const ParamValues& params)> grows_by;
};

// What a built-in transform (a similarity) is, for the generator: a chain of translations alone
// moves a point by one addition.
enum class TransformKind { Translation, Rotation, Scale };

// Where a custom type's GLSL comes from: the whole text of its file, emitted once per shader
// under `#line 1 "<file>"` so glslang reports errors at the user's own lines.
struct CustomGlsl {
  std::string file;  // as the user named it (the scene's "custom" entry, or an embedded name)
  std::string text;
  int name_line = 0;  // the line of its `// name` annotation, for messages about the type
  std::vector<std::string> macros;  // what it #defines: the generator #undefs them after it
  bool operator==(const CustomGlsl&) const = default;
};

// A region known to contain a primitive's surface (from `// bounding_sphere` or `// bounding_box`).
struct DeclaredBounds {
  bool is_sphere = false;
  glm::dvec3 center{0.0};  // sphere
  double radius = 0;
  glm::dvec3 min{0.0}, max{0.0};  // box
};

struct NodeType {
  // Stable, as libfive's opcodes: a new row takes the next id and an id never moves or returns,
  // so the generic program's instruction codes (kGenericFirstNode + id) stay put as rows are
  // added. Custom types have none (they never reach the generic program).
  std::uint32_t id = 0;
  std::string name;
  NodeCategory category;
  int min_inputs = 0;
  int max_inputs = 0;  // -1: no upper limit
  std::vector<ParamSpec> params;
  std::string glsl_template;  // file under glsl_templates/ holding the GLSL function
  std::string glsl_function;  // its name; signature by category (see generator_flattening.cpp)
  CpuPrimitive cpu_primitive;
  CpuOperation cpu_operation;
  CpuTransform cpu_transform;  // built-in transforms only: they are similarities
  CpuPointMap cpu_point_map;   // custom transforms, when a program supplies a CPU twin
  PrimitiveBounds primitive_bounds;  // built-in primitives
  OperationBounds operation_bounds;  // built-in operations
  // Built-in operations: whether scaling every input's distance by s scales the result by s to
  // the bit (min and max do; a smooth or unary one does not), so a scaled chain may be carried
  // down to the primitives below it in the generic program.
  bool commutes_with_scale = false;
  TransformKind transform_kind = TransformKind::Translation;  // built-in transforms
  bool exact_distance = true;  // false: a bound only (smooth operations, round of a bound, ...)
  std::string doc;
  // Custom types only (see custom_types.h): their GLSL, and the Lipschitz bound L of the function
  // as written; the generator divides its distance by L so the tracer never oversteps.
  std::optional<CustomGlsl> custom;
  double lipschitz = 1;
  std::optional<DeclaredBounds> bounds;
  bool is_similarity() const { return category == NodeCategory::Transform && !custom; }
  // A check across parameters that per-parameter ranges cannot express (a cylinder's ends must
  // differ); returns what was expected, or "" when the values are fine.
  std::function<std::string(const ParamValues&)> check_params;

  const ParamSpec* find_param(std::string_view param) const;
  int param_index(std::string_view param) const;
};

// How a custom material's GLSL is written: ours (scatter + evaluate with a pdf, able to take part in
// next-event estimation) or ProcSDF's (`scatter_info N_scatter(...)`, a sampled direction only).
enum class MaterialInterface { Native, ProcSdf };

struct MaterialType {
  std::uint32_t id = 0;  // stable, as NodeType::id
  std::string name;
  std::vector<ParamSpec> params;
  std::string glsl_template;
  std::string glsl_function;  // "<name>_scatter"
  std::string doc;
  std::optional<CustomGlsl> custom;  // custom materials: their GLSL file
  MaterialInterface interface = MaterialInterface::Native;
  // ProcSDF materials: whether scatter_info.scattered_ray is a point the ray aims at (the idiom
  // `position + random_in_hemisphere(...)` of ProcSDF's materials) or a direction.
  bool scattered_ray_is_target = true;
  const ParamSpec* find_param(std::string_view param) const;
  int param_index(std::string_view param) const;
};

// The built-in rows. A scene with custom types looks its types up through its TypeRegistry
// (type_registry.h) instead, which holds these rows and its own.
const std::vector<NodeType>& node_types();
const NodeType* find_node_type(std::string_view name);
const std::vector<MaterialType>& material_types();
const MaterialType* find_material_type(std::string_view name);

// "a, b, c": names for error messages that list the alternatives (built-in types).
std::string known_node_type_names();
std::string known_material_type_names();

}  // namespace procsdf
