// See type_registry.h.
#include "procsdf/type_registry.h"

namespace procsdf {
namespace {

template <class Row>
const Row* find_row(const std::vector<Row>& rows, std::string_view name) {
  for (const Row& r : rows)
    if (r.name == name) return &r;
  return nullptr;
}

template <class Row>
std::string names_of(const std::vector<Row>& rows) {
  std::string out;
  for (const Row& r : rows) out += (out.empty() ? "" : ", ") + r.name;
  return out;
}

}  // namespace

std::shared_ptr<TypeRegistry> make_builtin_registry() {
  auto r = std::make_shared<TypeRegistry>();
  r->nodes_ = node_types();
  r->materials_ = material_types();
  r->builtin_nodes_ = r->nodes_.size();
  r->builtin_materials_ = r->materials_.size();
  return r;
}

std::shared_ptr<const TypeRegistry> TypeRegistry::builtin() {
  static const std::shared_ptr<const TypeRegistry> registry = make_builtin_registry();
  return registry;
}

const NodeType* TypeRegistry::find_node_type(std::string_view name) const { return find_row(nodes_, name); }
const MaterialType* TypeRegistry::find_material_type(std::string_view name) const {
  return find_row(materials_, name);
}
std::string TypeRegistry::known_node_type_names() const { return names_of(nodes_); }
std::string TypeRegistry::known_material_type_names() const { return names_of(materials_); }
bool TypeRegistry::has_custom_types() const {
  return nodes_.size() > builtin_nodes_ || materials_.size() > builtin_materials_;
}

Status TypeRegistry::check_new_name(const std::string& name, const CustomGlsl& source) const {
  auto where = [](const std::optional<CustomGlsl>& c) {
    return c ? " (defined in " + c->file + ":" + std::to_string(c->name_line) + ")" : std::string();
  };
  if (const NodeType* n = find_node_type(name)) {
    return make_error("a custom type named '" + name + "' shadows the " +
                          std::string(n->custom ? "custom" : "built-in") + " node type '" + name + "'" +
                          where(n->custom) + "; give it another // name",
                      source.file, source.name_line, name);
  }
  if (const MaterialType* m = find_material_type(name)) {
    return make_error("a custom type named '" + name + "' shadows the " +
                          std::string(m->custom ? "custom" : "built-in") + " material '" + name + "'" +
                          where(m->custom) + "; give it another // name",
                      source.file, source.name_line, name);
  }
  return Ok{};
}

Status TypeRegistry::add_node_type(NodeType type) {
  if (!type.custom) return make_error("internal: add_node_type takes custom rows only");
  if (Status s = check_new_name(type.name, *type.custom); !s) return s;
  nodes_.push_back(std::move(type));
  return Ok{};
}

Status TypeRegistry::add_material_type(MaterialType type) {
  if (!type.custom) return make_error("internal: add_material_type takes custom rows only");
  if (Status s = check_new_name(type.name, *type.custom); !s) return s;
  materials_.push_back(std::move(type));
  return Ok{};
}

NodeType* TypeRegistry::find_custom_node(std::string_view name, Status& status) {
  for (std::size_t i = builtin_nodes_; i < nodes_.size(); ++i)
    if (nodes_[i].name == name) return &nodes_[i];
  status = make_error("no custom node type named '" + std::string(name) + "'");
  return nullptr;
}

Status TypeRegistry::set_cpu_primitive(std::string_view type, CpuPrimitive f) {
  Status s = Ok{};
  NodeType* t = find_custom_node(type, s);
  if (t && t->category != NodeCategory::Primitive) s = make_error("'" + std::string(type) + "' is not a primitive");
  if (s) t->cpu_primitive = std::move(f);
  return s;
}

Status TypeRegistry::set_cpu_operation(std::string_view type, CpuOperation f) {
  Status s = Ok{};
  NodeType* t = find_custom_node(type, s);
  if (t && t->category != NodeCategory::Operation) s = make_error("'" + std::string(type) + "' is not an operation");
  if (s) t->cpu_operation = std::move(f);
  return s;
}

Status TypeRegistry::set_cpu_point_map(std::string_view type, CpuPointMap f) {
  Status s = Ok{};
  NodeType* t = find_custom_node(type, s);
  if (t && t->category != NodeCategory::Transform) s = make_error("'" + std::string(type) + "' is not a transform");
  if (s) t->cpu_point_map = std::move(f);
  return s;
}

}  // namespace procsdf
