// See cpu_field.h. A direct recursive evaluation: deliberately unlike the generator's flattening
// and transform-chain composition, so that agreement between the two is evidence for both.
#include "procsdf/cpu_field.h"

#include <limits>

namespace procsdf {

CpuField::CpuField(const Scene& scene) {
  entries_.reserve(scene.nodes.size());
  for (const Node& n : scene.nodes) {
    Entry e;
    e.type = find_node_type(n.type);
    for (const std::string& in : n.inputs) e.inputs.push_back(scene.node_index(in));
    e.params = &n.params;
    if (e.type && e.type->category == NodeCategory::Transform) {
      const Similarity motion = e.type->cpu_transform(n.params);
      e.to_local = motion.inverse();
      e.distance_scale = motion.scale;
    }
    entries_.push_back(std::move(e));
  }
  for (const std::string& o : scene.objects) objects_.push_back(scene.node_index(o));
}

double CpuField::evaluate_node(int index, const glm::dvec3& p) const {
  const Entry& e = entries_[std::size_t(index)];
  switch (e.type->category) {
    case NodeCategory::Primitive:
      return e.type->cpu_primitive(p, *e.params);
    case NodeCategory::Operation: {
      double inputs[64];
      std::vector<double> many;
      double* values = inputs;
      if (e.inputs.size() > 64) {
        many.resize(e.inputs.size());
        values = many.data();
      }
      for (std::size_t i = 0; i < e.inputs.size(); ++i) values[i] = evaluate_node(e.inputs[i], p);
      return e.type->cpu_operation(std::span<const double>(values, e.inputs.size()), *e.params);
    }
    case NodeCategory::Transform:
      return e.distance_scale * evaluate_node(e.inputs[0], e.to_local.apply(p));
    case NodeCategory::Object:
      return evaluate_node(e.inputs[0], p);
  }
  return std::numeric_limits<double>::infinity();
}

FieldSample CpuField::evaluate(const glm::dvec3& p) const {
  FieldSample best{std::numeric_limits<double>::infinity(), -1};
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const double d = evaluate_node(objects_[i], p);
    if (d < best.distance) best = FieldSample{d, int(i)};
  }
  return best;
}

}  // namespace procsdf
