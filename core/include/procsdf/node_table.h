// The node and material table: one row per built-in type, read by the loader (names, parameters,
// ranges, input counts), the generator (GLSL template and function), the CPU evaluator (its
// double-precision twin), the docs (`procsdf nodes`) and the every-node tests. Adding a node type
// is a row here, one .glsl file under glsl_templates/nodes/ and its CPU function in node_table.cpp.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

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
};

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

struct NodeType {
  std::string name;
  NodeCategory category;
  int min_inputs = 0;
  int max_inputs = 0;  // -1: no upper limit
  std::vector<ParamSpec> params;
  std::string glsl_template;  // file under glsl_templates/ holding the GLSL function
  std::string glsl_function;  // its name; signature by category (see generator.cpp)
  CpuPrimitive cpu_primitive;
  CpuOperation cpu_operation;
  CpuTransform cpu_transform;
  bool exact_distance = true;  // false: a bound only (smooth operations, round of a bound, ...)
  std::string doc;
  // A check across parameters that per-parameter ranges cannot express (a cylinder's ends must
  // differ); returns what was expected, or "" when the values are fine.
  std::function<std::string(const ParamValues&)> check_params;

  const ParamSpec* find_param(std::string_view param) const;
  int param_index(std::string_view param) const;
};

struct MaterialType {
  std::string name;
  std::vector<ParamSpec> params;
  std::string glsl_template;
  std::string glsl_function;  // "<name>_scatter"
  std::string doc;
  const ParamSpec* find_param(std::string_view param) const;
  int param_index(std::string_view param) const;
};

const std::vector<NodeType>& node_types();
const NodeType* find_node_type(std::string_view name);
const std::vector<MaterialType>& material_types();
const MaterialType* find_material_type(std::string_view name);

// "a, b, c": names for error messages that list the alternatives.
std::string known_node_type_names();
std::string known_material_type_names();

}  // namespace procsdf
