// The node and material types one scene can use: the built-in rows of node_table.h plus the
// custom rows its GLSL files define. The loader, validate_scene, set_parameter, the generator,
// the CPU evaluator and the saver all look types up here, so a custom type is checked, emitted
// and documented exactly like a built-in one. A Scene holds its registry by shared pointer; a
// scene without one uses TypeRegistry::builtin().
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "procsdf/diagnostics.h"
#include "procsdf/node_table.h"

namespace procsdf {

class TypeRegistry {
 public:
  // The registry of the built-in rows only, shared by every scene without custom types.
  static std::shared_ptr<const TypeRegistry> builtin();

  const NodeType* find_node_type(std::string_view name) const;
  const MaterialType* find_material_type(std::string_view name) const;
  // Built-in rows first, then custom rows in the order they were added.
  const std::vector<NodeType>& node_types() const { return nodes_; }
  const std::vector<MaterialType>& material_types() const { return materials_; }
  std::string known_node_type_names() const;
  std::string known_material_type_names() const;
  bool has_custom_types() const;

  // Adds a custom row. Refused (with the custom file's name line) when the name is already a
  // node or material type, built-in or custom: a custom type may not shadow another.
  Status add_node_type(NodeType type);
  Status add_material_type(MaterialType type);

  // For programs that supply a CPU twin of a custom node (tests, bounds code): the CPU evaluator
  // uses it instead of reporting that the node has no CPU function.
  Status set_cpu_primitive(std::string_view type, CpuPrimitive f);
  Status set_cpu_operation(std::string_view type, CpuOperation f);
  Status set_cpu_point_map(std::string_view type, CpuPointMap f);

 private:
  NodeType* find_custom_node(std::string_view name, Status& status);
  Status check_new_name(const std::string& name, const CustomGlsl& source) const;
  std::vector<NodeType> nodes_;
  std::vector<MaterialType> materials_;
  std::size_t builtin_nodes_ = 0;
  std::size_t builtin_materials_ = 0;
  friend std::shared_ptr<TypeRegistry> make_builtin_registry();
};

// A new registry holding the built-in rows, ready for custom ones.
std::shared_ptr<TypeRegistry> make_builtin_registry();

}  // namespace procsdf
