// Graph validation of a Scene and parameter edits; shared by the loader and by code that builds
// scenes in memory, so both get the same checks and the same messages.
#include "procsdf/scene.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>

namespace procsdf {

const Node* Scene::find_node(std::string_view name) const {
  for (const Node& n : nodes)
    if (n.name == name) return &n;
  return nullptr;
}
Node* Scene::find_node(std::string_view name) {
  for (Node& n : nodes)
    if (n.name == name) return &n;
  return nullptr;
}
const Material* Scene::find_material(std::string_view name) const {
  for (const Material& m : materials)
    if (m.name == name) return &m;
  return nullptr;
}
int Scene::node_index(std::string_view name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return int(i);
  return -1;
}
int Scene::material_index(std::string_view name) const {
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == name) return int(i);
  return -1;
}

namespace {

std::string input_count_text(const NodeType& t) {
  if (t.max_inputs < 0) return std::to_string(t.min_inputs) + " or more inputs";
  if (t.min_inputs == t.max_inputs)
    return t.min_inputs == 1 ? "exactly 1 input" : "exactly " + std::to_string(t.min_inputs) + " inputs";
  return std::to_string(t.min_inputs) + " to " + std::to_string(t.max_inputs) + " inputs";
}

}  // namespace

Diagnostics validate_scene(const Scene& scene) {
  Diagnostics errors;
  const std::string& file = scene.source_file;
  auto error = [&](const std::string& message, int line, const std::string& node) {
    errors.push_back(make_error(message, file, line, node));
  };

  std::set<std::string> names;
  for (const Material& m : scene.materials) {
    if (!find_material_type(m.type))
      error("unknown material type '" + m.type + "'; known types: " + known_material_type_names(),
            m.line, m.name);
  }
  for (const Node& n : scene.nodes) {
    if (!names.insert(n.name).second) error("a second node of the same name", n.line, n.name);
    const NodeType* type = find_node_type(n.type);
    if (!type) {
      error("unknown node type '" + n.type + "'; known types: " + known_node_type_names(), n.line,
            n.name);
      continue;
    }
    const int count = int(n.inputs.size());
    if (count < type->min_inputs || (type->max_inputs >= 0 && count > type->max_inputs)) {
      error("a " + type->name + " node takes " +
                (type->max_inputs == 0 ? std::string("no inputs") : input_count_text(*type)) +
                ", got " + std::to_string(count),
            n.line, n.name);
    }
    for (const std::string& in : n.inputs) {
      const Node* target = scene.find_node(in);
      if (!target) {
        error("input '" + in + "' names no node of this scene", n.line, n.name);
      } else if (target->type == "object") {
        error("input '" + in + "' is an object node; objects are the roots of the scene and "
              "cannot feed other nodes (use the shape below it instead)", n.line, n.name);
      }
    }
    if (type->category == NodeCategory::Object && type->params.size() == n.params.size()) {
      const std::string& material = n.params[0].text;
      if (material.empty())
        error("an object node needs a material; expected \"material\": \"<name>\"", n.line, n.name);
      else if (!scene.find_material(material)) {
        std::string known;
        for (const Material& m : scene.materials) known += (known.empty() ? "" : ", ") + m.name;
        error("material '" + material + "' is not defined in \"materials\"" +
                  (known.empty() ? std::string(" (there are none)") : "; defined: " + known),
              n.line, n.name);
      }
    }
    if (type->params.size() != n.params.size())
      error("internal: parameter count does not match the node type", n.line, n.name);
    else if (type->check_params)
      if (std::string problem = type->check_params(n.params); !problem.empty())
        error(problem, n.line, n.name);
  }

  // Cycles: depth-first search, reporting the loop it closes.
  std::map<std::string, int> state;  // 0 unvisited, 1 on the stack, 2 done
  std::vector<std::string> path;
  std::function<void(const Node&)> visit = [&](const Node& n) {
    state[n.name] = 1;
    path.push_back(n.name);
    for (const std::string& in : n.inputs) {
      const Node* target = scene.find_node(in);
      if (!target) continue;
      if (state[in] == 1) {
        std::string loop;
        auto start = std::find(path.begin(), path.end(), in);
        for (auto it = start; it != path.end(); ++it) loop += *it + " -> ";
        error("the graph has a cycle: " + loop + in, n.line, n.name);
      } else if (state[in] == 0) {
        visit(*target);
      }
    }
    path.pop_back();
    state[n.name] = 2;
  };
  for (const Node& n : scene.nodes)
    if (state[n.name] == 0) visit(n);

  if (scene.objects.empty())
    error("the scene has no objects; \"objects\" must list at least one object node", 0, "");
  std::set<std::string> listed;
  for (const std::string& o : scene.objects) {
    const Node* n = scene.find_node(o);
    if (!n) {
      error("\"objects\" names '" + o + "', which is no node of this scene", 0, o);
    } else if (n->type != "object") {
      error("\"objects\" names '" + o + "', a " + n->type +
                " node; it must name object nodes (type \"object\")", n->line, o);
    } else if (!listed.insert(o).second) {
      error("\"objects\" lists '" + o + "' twice", n->line, o);
    }
  }
  return errors;
}

Status set_parameter(Scene& scene, std::string_view owner, std::string_view param,
                     const glm::dvec3& value) {
  const ParamSpec* spec = nullptr;
  ParamValue* slot = nullptr;
  std::string owner_name(owner);
  if (Node* n = scene.find_node(owner)) {
    const NodeType* t = find_node_type(n->type);
    const int i = t ? t->param_index(param) : -1;
    if (i < 0) {
      std::string known;
      if (t)
        for (const ParamSpec& p : t->params) known += (known.empty() ? "" : ", ") + p.name;
      return make_error("no parameter '" + std::string(param) + "'; " +
                            (known.empty() ? "this node has none" : "parameters: " + known),
                        scene.source_file, n->line, owner_name);
    }
    spec = &t->params[i];
    slot = &n->params[i];
  } else if (Material* m = const_cast<Material*>(scene.find_material(owner))) {
    const MaterialType* t = find_material_type(m->type);
    const int i = t ? t->param_index(param) : -1;
    if (i < 0)
      return make_error("material has no parameter '" + std::string(param) + "'",
                        scene.source_file, m->line, owner_name);
    spec = &t->params[i];
    slot = &m->params[i];
  } else {
    return make_error("no node or material named '" + owner_name + "'", scene.source_file);
  }
  if (spec->kind == ParamKind::Name)
    return make_error("parameter '" + spec->name + "' names a material; changing it changes the "
                      "scene's structure", scene.source_file, 0, owner_name);
  const int components = spec->kind == ParamKind::Vec3 ? 3 : 1;
  for (int c = 0; c < components; ++c) {
    if (!std::isfinite(value[c]) || value[c] < spec->min || value[c] > spec->max)
      return make_error("parameter '" + spec->name + "' must be in [" + std::to_string(spec->min) +
                            ", " + std::to_string(spec->max) + "]",
                        scene.source_file, 0, owner_name);
  }
  if (spec->nonzero_length && glm::length(value) == 0.0)
    return make_error("parameter '" + spec->name + "' must not be the zero vector",
                      scene.source_file, 0, owner_name);
  const ParamValue previous = *slot;
  slot->v = components == 3 ? value : glm::dvec3(value.x, 0, 0);
  if (Node* n = scene.find_node(owner)) {
    const NodeType* t = find_node_type(n->type);
    if (t && t->check_params)
      if (std::string problem = t->check_params(n->params); !problem.empty()) {
        *slot = previous;
        return make_error(problem, scene.source_file, n->line, owner_name);
      }
  }
  return Ok{};
}

}  // namespace procsdf
