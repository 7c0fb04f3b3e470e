// See cpu_field.h. A direct recursive evaluation: deliberately unlike the generator's flattening
// and transform-chain composition, so that agreement between the two is evidence for both.
#include "procsdf/cpu_field.h"

#include <cmath>
#include <limits>
#include <string_view>
#include <unordered_map>

#include "graph_folds.h"

namespace procsdf {

namespace {

bool has_cpu_function(const NodeType& t) {
  switch (t.category) {
    case NodeCategory::Primitive: return bool(t.cpu_primitive);
    case NodeCategory::Operation: return bool(t.cpu_operation);
    case NodeCategory::Transform: return t.is_similarity() ? bool(t.cpu_transform) : bool(t.cpu_point_map);
    case NodeCategory::Object: return true;
  }
  return false;
}

constexpr double kNoCpuFunction = std::numeric_limits<double>::quiet_NaN();

}  // namespace

Status CpuField::missing_cpu_functions(const Scene& scene) {
  Diagnostics errors;
  for (const Node& n : scene.nodes) {
    const NodeType* t = scene.registry().find_node_type(n.type);
    if (t && !has_cpu_function(*t))
      errors.push_back(make_error("custom node of type '" + n.type + "' (from " +
                                      (t->custom ? t->custom->file : std::string("?")) +
                                      ") has no CPU evaluator; evaluate it on the device (vk::probe_distances) or "
                                      "supply one with TypeRegistry::set_cpu_*",
                                  scene.source_file, n.line, n.name));
  }
  if (!errors.empty()) return errors;
  return Ok{};
}

CpuField::CpuField(const Scene& scene) : types_(scene.types ? scene.types : TypeRegistry::builtin()) {
  // Names to indices once (Scene::node_index scans: quadratic over a large scene).
  std::unordered_map<std::string_view, int> index;
  for (std::size_t i = 0; i < scene.nodes.size(); ++i) index.emplace(scene.nodes[i].name, int(i));
  auto index_of = [&](const std::string& name) {
    const auto it = index.find(name);
    return it == index.end() ? -1 : it->second;
  };
  entries_.reserve(scene.nodes.size());
  for (const Node& n : scene.nodes) {
    Entry e;
    e.type = types_->find_node_type(n.type);
    for (const std::string& in : n.inputs) e.inputs.push_back(index_of(in));
    e.params = &n.params;
    if (e.type && e.type->is_similarity()) {
      const Similarity motion = e.type->cpu_transform(n.params);
      e.to_local = motion.inverse();
      e.distance_scale = motion.scale;
    } else if (e.type && e.type->custom) {
      e.distance_scale = 1.0 / e.type->lipschitz;
    }
    entries_.push_back(std::move(e));
  }
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    Entry& e = entries_[i];
    if (!is_fold_link(e.type, scene.nodes[i]) || e.inputs[0] < 0) continue;
    const Entry& first = entries_[std::size_t(e.inputs[0])];
    e.continues_fold = is_fold_link(first.type, scene.nodes[std::size_t(e.inputs[0])]);
  }
  for (const std::string& o : scene.objects) objects_.push_back(index_of(o));
}

double CpuField::evaluate_node(int index, const glm::dvec3& p) const {
  const Entry& e = entries_[std::size_t(index)];
  if (!has_cpu_function(*e.type)) return kNoCpuFunction;
  switch (e.type->category) {
    case NodeCategory::Primitive:
      return e.distance_scale * e.type->cpu_primitive(p, *e.params);
    case NodeCategory::Operation: {
      if (!e.continues_fold) return operation_value(e, nullptr, p);
      // A chain of fold links (graph_folds.h) in a loop, from its innermost link out: each link
      // takes the value so far as its first input.
      std::vector<int> chain{index};
      while (entries_[std::size_t(chain.back())].continues_fold) chain.push_back(entries_[std::size_t(chain.back())].inputs[0]);
      double acc = operation_value(entries_[std::size_t(chain.back())], nullptr, p);
      for (std::size_t c = chain.size() - 1; c-- > 0;) acc = operation_value(entries_[std::size_t(chain[c])], &acc, p);
      return acc;
    }
    case NodeCategory::Transform:
      if (!e.type->is_similarity())
        return e.distance_scale * evaluate_node(e.inputs[0], e.type->cpu_point_map(p, *e.params));
      return e.distance_scale * evaluate_node(e.inputs[0], e.to_local.apply(p));
    case NodeCategory::Object:
      return evaluate_node(e.inputs[0], p);
  }
  return std::numeric_limits<double>::infinity();
}

double CpuField::operation_value(const Entry& e, const double* first, const glm::dvec3& p) const {
  double inputs[64];
  std::vector<double> many;
  double* values = inputs;
  if (e.inputs.size() > 64) {
    many.resize(e.inputs.size());
    values = many.data();
  }
  for (std::size_t i = 0; i < e.inputs.size(); ++i) values[i] = i == 0 && first ? *first : evaluate_node(e.inputs[i], p);
  return e.distance_scale * e.type->cpu_operation(std::span<const double>(values, e.inputs.size()), *e.params);
}

FieldSample CpuField::evaluate(const glm::dvec3& p) const {
  FieldSample best{std::numeric_limits<double>::infinity(), -1};
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const double d = evaluate_node(objects_[i], p);
    if (std::isnan(d)) return FieldSample{d, int(i)};  // a node without a CPU function: say so
    if (d < best.distance) best = FieldSample{d, int(i)};
  }
  return best;
}

}  // namespace procsdf
