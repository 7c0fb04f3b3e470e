// Graph validation of a Scene and parameter edits; shared by the loader and by code that builds
// scenes in memory, so both get the same checks and the same messages.
#include "procsdf/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <unordered_map>

#include "graph_folds.h"
#include "procsdf/limits.h"
#include "scene_checks.h"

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

std::string number_text(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
    return buf;
  }
  char buf[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string param_value_problem(const ParamSpec& spec, const glm::dvec3& value) {
  if (spec.kind == ParamKind::Name) return {};
  const int components = spec.kind == ParamKind::Vec3 ? 3 : 1;
  for (int c = 0; c < components; ++c) {
    const std::string what =
        "parameter '" + spec.name + "'" + (components == 3 ? "[" + std::to_string(c) + "]" : "");
    if (!std::isfinite(value[c])) return what + " must be a finite number";
    if (value[c] < spec.min || value[c] > spec.max)
      return what + " is " + number_text(value[c]) + "; expected a value in [" + number_text(spec.min) +
             ", " + number_text(spec.max) + "]";
  }
  if (spec.nonzero_length && glm::length(value) == 0.0)
    return "parameter '" + spec.name + "' must not be the zero vector";
  return {};
}

std::string input_count_text(const NodeType& t) {
  if (t.max_inputs == 0) return "no inputs";
  if (t.max_inputs < 0) return std::to_string(t.min_inputs) + " or more inputs";
  if (t.min_inputs == t.max_inputs)
    return t.min_inputs == 1 ? "exactly 1 input" : "exactly " + std::to_string(t.min_inputs) + " inputs";
  return std::to_string(t.min_inputs) + " to " + std::to_string(t.max_inputs) + " inputs";
}

namespace {

// A name short enough to quote in a message about its length.
std::string short_name(const std::string& name) {
  return name.size() <= 64 ? name : name.substr(0, 60) + "...";
}

std::string name_too_long(const std::string& name) {
  return "the name is " + std::to_string(name.size()) + " bytes long; expected at most " +
         std::to_string(limits::kMaxNameBytes) + " (docs/ROBUSTNESS.md, \"Limits\")";
}

// "'a' -> 'b' -> ... -> 'z', 1001 nodes": the deepest chain below `node`, its ends named.
std::string chain_text(const Scene& scene, std::size_t node, const std::vector<std::size_t>& deepest_input) {
  std::vector<std::size_t> chain;
  for (std::size_t i = node; i != SIZE_MAX; i = deepest_input[i]) chain.push_back(i);
  std::string out;
  for (std::size_t k = 0; k < chain.size(); ++k) {
    if (k == 3 && chain.size() > 5) {
      out += " -> ...";
      k = chain.size() - 1;
    }
    out += (k == 0 ? "'" : " -> '") + short_name(scene.nodes[chain[k]].name) + "'";
  }
  return out + ", " + std::to_string(chain.size()) + " nodes";
}

// The render block of a scene built in code gets the loader's ranges (the loader never stores a
// value outside them, so for a loaded scene this finds nothing).
void check_render_settings(const RenderSettings& r, const std::string& file, Diagnostics& errors) {
  auto check = [&](const char* what, long long value, long long min, long long max) {
    if (value < min || value > max)
      errors.push_back(make_error(std::string(what) + " is " + std::to_string(value) + "; expected an integer in [" +
                                      std::to_string(min) + ", " + std::to_string(max) + "]",
                                  file));
  };
  check("render width", r.width, 1, limits::kMaxImageSide);
  check("render height", r.height, 1, limits::kMaxImageSide);
  check("render samples", r.samples, 1, limits::kMaxSamples);
  check("max_bounces", r.max_bounces, 0, limits::kMaxBounces);
  check("max_steps", r.max_steps, 1, limits::kMaxSteps);
  if (!(r.max_distance >= 1e-6 && r.max_distance <= 1e12))
    errors.push_back(make_error("max_distance is " + number_text(r.max_distance) + "; expected a value in [1e-06, 1000000000000]", file));
}

std::string param_names(const std::vector<ParamSpec>& specs) {
  std::string out;
  for (const ParamSpec& p : specs) out += (out.empty() ? "" : ", ") + p.name;
  return out;
}

}  // namespace

Diagnostics validate_scene(const Scene& scene) { return validate_scene(scene, SceneLines{}); }

Diagnostics validate_scene(const Scene& scene, const SceneLines& lines) {
  Diagnostics errors;
  const std::string& file = scene.source_file;
  auto error = [&](const std::string& message, int line, const std::string& node) {
    errors.push_back(make_error(message, file, line, node));
  };
  auto material_error = [&](const std::string& message, int line, const std::string& material) {
    error(message, line, material);
    errors.back().subject = "material";
  };

  // Sizes first: past them nothing else is looked at, so a hostile scene costs no more than this.
  if (scene.nodes.size() > limits::kMaxNodes)
    error("the scene has " + std::to_string(scene.nodes.size()) + " nodes; expected at most " +
              std::to_string(limits::kMaxNodes) + " (docs/ROBUSTNESS.md, \"Limits\")",
          scene.nodes[limits::kMaxNodes].line, scene.nodes[limits::kMaxNodes].name);
  if (scene.materials.size() > limits::kMaxMaterials)
    material_error("the scene has " + std::to_string(scene.materials.size()) + " materials; expected at most " +
                       std::to_string(limits::kMaxMaterials) + " (docs/ROBUSTNESS.md, \"Limits\")",
                   scene.materials[limits::kMaxMaterials].line, scene.materials[limits::kMaxMaterials].name);
  if (!errors.empty()) return errors;
  check_render_settings(scene.render, file, errors);

  const TypeRegistry& types = scene.registry();
  std::set<std::string> material_names;
  for (const Material& m : scene.materials) {
    if (m.name.empty()) material_error("a material name must not be empty", m.line, m.name);
    if (m.name.size() > limits::kMaxNameBytes)
      material_error(name_too_long(m.name), m.line, short_name(m.name));
    if (!material_names.insert(m.name).second) material_error("a second material of the same name", m.line, m.name);
    const MaterialType* type = types.find_material_type(m.type);
    if (!type) {
      material_error("unknown material type '" + m.type + "'; known types: " + types.known_material_type_names(),
            m.line, m.name);
      continue;
    }
    if (type->params.size() != m.params.size()) {
      material_error("has " + std::to_string(m.params.size()) + " parameter values; a " + type->name +
                " material takes " + std::to_string(type->params.size()) + " (" + param_names(type->params) + ")",
            m.line, m.name);
      continue;
    }
    for (std::size_t i = 0; i < type->params.size(); ++i)
      if (std::string p = param_value_problem(type->params[i], m.params[i].v); !p.empty())
        material_error(p, lines.material(m, i), m.name);
  }

  // Nodes by name, once, so that large graphs validate in linear time.
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < scene.nodes.size(); ++i) {
    const Node& n = scene.nodes[i];
    if (n.name.empty()) error("a node name must not be empty", n.line, n.name);
    if (n.name.size() > limits::kMaxNameBytes) error(name_too_long(n.name), n.line, short_name(n.name));
    if (!index.emplace(n.name, i).second) error("a second node of the same name", n.line, n.name);
  }
  auto find = [&](const std::string& name) -> const Node* {
    auto it = index.find(name);
    return it == index.end() ? nullptr : &scene.nodes[it->second];
  };

  for (const Node& n : scene.nodes) {
    const NodeType* type = types.find_node_type(n.type);
    if (!type) {
      error("unknown node type '" + n.type + "'; known types: " + types.known_node_type_names(), n.line,
            n.name);
      continue;
    }
    const int count = int(n.inputs.size());
    if (count < type->min_inputs || (type->max_inputs >= 0 && count > type->max_inputs))
      error("a " + type->name + " node takes " + input_count_text(*type) + ", got " + std::to_string(count),
            lines.inputs(n), n.name);
    for (std::size_t i = 0; i < n.inputs.size(); ++i) {
      const std::string& in = n.inputs[i];
      const Node* target = find(in);
      if (!target) {
        error("input '" + in + "' names no node of this scene", lines.input(n, i), n.name);
      } else if (target->type == "object") {
        error("input '" + in + "' is an object node; objects are the roots of the scene and "
              "cannot feed other nodes (use the shape below it instead)", lines.input(n, i), n.name);
      }
    }
    if (type->params.size() != n.params.size()) {
      error("has " + std::to_string(n.params.size()) + " parameter values; a " + type->name +
                " node takes " + std::to_string(type->params.size()) +
                (type->params.empty() ? std::string() : " (" + param_names(type->params) + ")"),
            n.line, n.name);
      continue;
    }
    bool params_in_range = true;
    for (std::size_t i = 0; i < type->params.size(); ++i) {
      const ParamSpec& spec = type->params[i];
      if (spec.kind != ParamKind::Name) {
        if (std::string p = param_value_problem(spec, n.params[i].v); !p.empty()) {
          error(p, lines.param(n, i), n.name);
          params_in_range = false;
        }
        continue;
      }
      // The only name parameter is an object's material.
      const std::string& material = n.params[i].text;
      if (material.empty()) {
        error("an object node needs a material; expected \"material\": \"<name>\"", lines.param(n, i), n.name);
      } else if (!material_names.count(material)) {
        std::string known;
        for (const Material& m : scene.materials) known += (known.empty() ? "" : ", ") + m.name;
        error("material '" + material + "' is not defined in \"materials\"" +
                  (known.empty() ? std::string(" (there are none)") : "; defined: " + known),
              lines.param(n, i), n.name);
      }
    }
    // What per-parameter ranges cannot say (a cylinder's ends must differ).
    if (params_in_range && type->check_params)
      if (std::string p = type->check_params(n.params); !p.empty()) error(p, n.line, n.name);
  }

  // Cycles, depth and unfolded size: an iterative depth-first search (a long chain of transforms
  // must not exhaust the call stack), reporting each loop at the node whose input closes it. When
  // a node is done its inputs are, so its depth (the longest input chain below it, itself
  // included) and its unfolded size (shared inputs counted once per use) follow from theirs.
  enum : char { Unvisited, OnPath, Done };
  std::vector<char> state(scene.nodes.size(), Unvisited);
  std::vector<int> depth(scene.nodes.size(), 0);
  std::vector<std::size_t> deepest_input(scene.nodes.size(), SIZE_MAX);
  std::vector<std::uint64_t> unfolded(scene.nodes.size(), 0);
  bool depth_reported = false, unfolded_reported = false;
  auto finish = [&](std::size_t node) {
    const Node& n = scene.nodes[node];
    int d = 0;
    std::uint64_t size = 1;
    bool inputs_fit = true;
    // A fold link's first input, when it is a fold link too, continues the same fold: the walkers
    // go down it in a loop, so it adds no depth (graph_folds.h).
    const bool link = is_fold_link(types.find_node_type(n.type), n);
    for (std::size_t pin = 0; pin < n.inputs.size(); ++pin) {
      auto it = index.find(n.inputs[pin]);
      if (it == index.end() || state[it->second] != Done) continue;  // reported above / a cycle
      const std::size_t i = it->second;
      const Node& input = scene.nodes[i];
      const int below = pin == 0 && link && is_fold_link(types.find_node_type(input.type), input) ? depth[i] - 1 : depth[i];
      if (below > d) d = below, deepest_input[node] = i;
      // Saturating: the sum stops just past the limit, so it never overflows.
      size = std::min(size + unfolded[i], limits::kMaxUnfoldedNodes + 1);
      inputs_fit &= unfolded[i] <= limits::kMaxUnfoldedNodes;
    }
    depth[node] = d + 1;
    unfolded[node] = size;
    if (depth[node] > limits::kMaxGraphDepth && !depth_reported) {
      depth_reported = true;
      error("the graph is more than " + std::to_string(limits::kMaxGraphDepth) +
                " nodes deep here (" + chain_text(scene, node, deepest_input) +
                "); expected at most " + std::to_string(limits::kMaxGraphDepth) +
                " nodes along any chain of inputs (docs/ROBUSTNESS.md, \"Limits\")",
            n.line, n.name);
    }
    if (size > limits::kMaxUnfoldedNodes && inputs_fit && !unfolded_reported) {
      unfolded_reported = true;
      error("the graph below this node unfolds into more than " + std::to_string(limits::kMaxUnfoldedNodes) +
                " node evaluations per point (a node that feeds several others is evaluated once for "
                "each path that reaches it, and here its inputs together need that many); expected at most " +
                std::to_string(limits::kMaxUnfoldedNodes) + " (docs/ROBUSTNESS.md, \"Limits\")",
            lines.inputs(n), n.name);
    }
  };
  struct Step {
    std::size_t node;
    std::size_t next_input;
  };
  std::vector<Step> path;
  for (std::size_t root = 0; root < scene.nodes.size(); ++root) {
    if (state[root] != Unvisited) continue;
    state[root] = OnPath;
    path.push_back({root, 0});
    while (!path.empty()) {
      Step& step = path.back();
      const Node& n = scene.nodes[step.node];
      if (step.next_input == n.inputs.size()) {
        state[step.node] = Done;
        finish(step.node);
        path.pop_back();
        continue;
      }
      const std::size_t input = step.next_input++;
      auto it = index.find(n.inputs[input]);
      if (it == index.end()) continue;
      const std::size_t target = it->second;
      if (state[target] == OnPath) {
        std::string loop;
        auto start = std::find_if(path.begin(), path.end(), [&](const Step& s) { return s.node == target; });
        for (auto s = start; s != path.end(); ++s) loop += scene.nodes[s->node].name + " -> ";
        error("the graph has a cycle: " + loop + scene.nodes[target].name, lines.input(n, input), n.name);
      } else if (state[target] == Unvisited) {
        state[target] = OnPath;
        path.push_back({target, 0});  // `step` is not used after this
      }
    }
  }

  if (scene.objects.empty())
    error("the scene has no objects; \"objects\" must list at least one object node", lines.objects(), "");
  std::set<std::string> listed;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const std::string& o = scene.objects[i];
    const Node* n = find(o);
    const int line = lines.object(i) ? lines.object(i) : (n ? n->line : 0);
    if (!n) {
      error("\"objects\" names '" + o + "', which is no node of this scene", line, o);
    } else if (n->type != "object") {
      error("\"objects\" names '" + o + "', a " + n->type +
                " node; it must name object nodes (type \"object\")", line, o);
    } else if (!listed.insert(o).second) {
      error("\"objects\" lists '" + o + "' twice", line, o);
    }
  }
  // Every object is evaluated at each point; together they must fit too.
  if (!unfolded_reported) {
    std::uint64_t total = 0;
    for (const std::string& o : listed) total = std::min(total + unfolded[index.at(o)], limits::kMaxUnfoldedNodes + 1);
    if (total > limits::kMaxUnfoldedNodes)
      error("the scene's " + std::to_string(listed.size()) + " objects unfold into more than " +
                std::to_string(limits::kMaxUnfoldedNodes) + " node evaluations per point (a node that feeds "
                "several others is evaluated once for each path that reaches it); expected at most " +
                std::to_string(limits::kMaxUnfoldedNodes) + " (docs/ROBUSTNESS.md, \"Limits\")",
            lines.objects(), "");
  }
  return errors;
}

Status set_parameter(Scene& scene, std::string_view owner, std::string_view param,
                     const glm::dvec3& value) {
  const ParamSpec* spec = nullptr;
  ParamValue* slot = nullptr;
  int line = 0;
  const std::string owner_name(owner);
  // Nodes and materials have separate names; where both use one, the node is meant.
  if (Node* n = scene.find_node(owner)) {
    const NodeType* t = scene.registry().find_node_type(n->type);
    if (!t || t->params.size() != n->params.size())
      return make_error("the node does not match its type '" + n->type + "'; validate the scene first",
                        scene.source_file, n->line, owner_name);
    const int i = t->param_index(param);
    if (i < 0)
      return make_error("no parameter '" + std::string(param) + "' for a " + t->name + " node; " +
                            (t->params.empty() ? std::string("it takes no parameters")
                                               : "its parameters are: " + param_names(t->params)),
                        scene.source_file, n->line, owner_name);
    spec = &t->params[std::size_t(i)];
    slot = &n->params[std::size_t(i)];
    line = n->line;
  } else if (const Material* found = scene.find_material(owner)) {
    Material& m = scene.materials[std::size_t(found - scene.materials.data())];
    const MaterialType* t = scene.registry().find_material_type(m.type);
    if (!t || t->params.size() != m.params.size())
      return make_error("the material does not match its type '" + m.type + "'; validate the scene first",
                        scene.source_file, m.line, owner_name);
    const int i = t->param_index(param);
    if (i < 0)
      return make_error("no parameter '" + std::string(param) + "' for a " + t->name + " material; " +
                            "its parameters are: " + param_names(t->params),
                        scene.source_file, m.line, owner_name);
    spec = &t->params[std::size_t(i)];
    slot = &m.params[std::size_t(i)];
    line = m.line;
  } else {
    return make_error("no node or material named '" + owner_name + "'", scene.source_file);
  }
  if (spec->kind == ParamKind::Name)
    return make_error("parameter '" + spec->name + "' names a material; changing it changes the "
                      "scene's structure", scene.source_file, line, owner_name);
  const glm::dvec3 v = spec->kind == ParamKind::Vec3 ? value : glm::dvec3(value.x, 0, 0);
  if (std::string problem = param_value_problem(*spec, v); !problem.empty())
    return make_error(problem, scene.source_file, line, owner_name);
  slot->v = v;
  return Ok{};
}

}  // namespace procsdf
