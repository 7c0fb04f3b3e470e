// See bounds.h. Each built-in primitive's sphere and box come from its row (node_table.cpp),
// written from its formula; operations combine their inputs' bounds by their row's rule, and
// transforms move them.
#include "procsdf/bounds.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <unordered_map>
#include <numeric>

#include "graph_folds.h"
#include "procsdf/node_table.h"
#include "procsdf/type_registry.h"

namespace procsdf {
namespace {

using glm::dvec3;

BoundingBox box_around(const BoundingSphere& s) { return {s.center - s.radius, s.center + s.radius}; }

// A sphere, and the box around it: for shapes whose box is no tighter.
Bounds bounds_of(const BoundingSphere& sphere) { return {sphere, box_around(sphere)}; }

std::optional<Bounds> primitive_bounds(const NodeType& type, const ParamValues& v) {
  if (type.custom) {
    if (!type.bounds) return std::nullopt;
    const DeclaredBounds& b = *type.bounds;
    if (b.is_sphere) return bounds_of(BoundingSphere{b.center, b.radius});
    return Bounds{BoundingSphere{0.5 * (b.min + b.max), 0.5 * glm::length(b.max - b.min)}, BoundingBox{b.min, b.max}};
  }
  // A built-in row says how it is bounded (node_table.cpp); none there: unbounded.
  return type.primitive_bounds ? type.primitive_bounds(v) : std::nullopt;
}

Bounds grown(Bounds s, double by) {
  s.sphere.radius += by;
  s.box.min -= by;
  s.box.max += by;
  return s;
}

// Where a similarity takes bounds: the sphere's centre and radius, and the box around the
// rotated box (its half-size through the rotation's absolute values).
Bounds moved(const Bounds& in, const Similarity& m) {
  const dvec3 center = m.apply(in.box.center());
  glm::dmat3 a = m.rotation;
  for (int c = 0; c < 3; ++c) a[c] = glm::abs(a[c]);
  const dvec3 half = m.scale * (a * in.box.half_size());
  return {BoundingSphere{m.apply(in.sphere.center), m.scale * in.sphere.radius}, BoundingBox{center - half, center + half}};
}

class BoundsAnalysis {
 public:
  explicit BoundsAnalysis(const Scene& scene) : scene_(scene), types_(scene.registry()) {
    for (std::size_t i = 0; i < scene.nodes.size(); ++i) index_.emplace(scene.nodes[i].name, int(i));
  }

  int index_of(const std::string& name) const {
    const auto it = index_.find(name);
    return it == index_.end() ? -1 : it->second;
  }

  std::optional<Bounds> of(int index) {
    if (index < 0) return std::nullopt;
    if (auto it = memo_.find(index); it != memo_.end()) return it->second;
    const Node& node = scene_.nodes[std::size_t(index)];
    const NodeType* type = types_.find_node_type(node.type);
    std::optional<Bounds> out;
    if (type) out = compute(index, node, *type);
    memo_[index] = out;
    return out;
  }

 private:
  std::optional<Bounds> input(const Node& node, std::size_t i) {
    return i < node.inputs.size() ? of(index_of(node.inputs[i])) : std::nullopt;
  }

  std::optional<Bounds> compute(int index, const Node& node, const NodeType& type) {
    switch (type.category) {
      case NodeCategory::Object:
        return input(node, 0);
      case NodeCategory::Primitive:
        return primitive_bounds(type, node.params);
      case NodeCategory::Transform: {
        if (!type.is_similarity()) return std::nullopt;  // a custom warp can move anything anywhere
        const std::optional<Bounds> in = input(node, 0);
        if (!in) return std::nullopt;
        return moved(*in, type.cpu_transform(node.params));
      }
      case NodeCategory::Operation:
        return is_fold_link(&type, node) ? fold(index) : operation(node, type, input(node, 0));
    }
    return std::nullopt;
  }

  bool continues_fold(int index) const {
    if (index < 0 || memo_.count(index)) return false;
    const Node& node = scene_.nodes[std::size_t(index)];
    return is_fold_link(types_.find_node_type(node.type), node);
  }

  // A chain of fold links (graph_folds.h) in a loop, from the innermost out. The reach of the
  // blends is counted per step rather than per node: a polynomial smooth minimum of x >= m - k
  // and a >= m is at least m - k, so however many steps a fold of smooth unions takes it lies at
  // most its largest k (four times the one step's reach of k/4) below the minimum of its inputs,
  // and a chain of ten thousand links grows its bounds by k, not 2,500 k; a three-input smooth
  // union, which can lie 0.39 k below, grows by k/2.
  std::optional<Bounds> fold(int top) {
    const FoldChain chain = fold_chain(top, [&](int i) { return continues_fold(i); },
                                       [&](int i) { return index_of(scene_.nodes[std::size_t(i)].inputs[0]); });
    std::optional<Bounds> raw = of(chain.first);
    double reach = 0, largest = 0;
    auto settled = [&]() -> std::optional<Bounds> { return raw && reach > 0 ? grown(*raw, reach) : raw; };
    for (int link : chain.links) {
      const Node& node = scene_.nodes[std::size_t(link)];
      const NodeType& type = *types_.find_node_type(node.type);
      const OperationBounds& rule = type.operation_bounds;
      if (rule.kind != OperationBounds::Kind::Enclose) {
        raw = operation(node, type, settled());
        reach = largest = 0;
        continue;
      }
      bool bounded = raw.has_value();
      for (std::size_t i = 1; i < node.inputs.size() && bounded; ++i) {
        const std::optional<Bounds> in = input(node, i);
        if (!in) bounded = false;
        else raw = enclose(*raw, *in);
      }
      if (!bounded) {
        raw.reset();
        reach = largest = 0;
        continue;
      }
      if (!rule.grows_by) continue;
      const double step = rule.grows_by(node.params);
      for (std::size_t i = 1; i < node.inputs.size(); ++i) {
        largest = std::max(largest, step);
        reach = std::min(reach + step, 4 * largest);
      }
    }
    return settled();
  }

  // How the row's operation lies relative to its inputs (OperationBounds), grown by its reach.
  // `first`: the bounds of its first input.
  std::optional<Bounds> operation(const Node& node, const NodeType& type, const std::optional<Bounds>& first) {
    if (type.custom) return std::nullopt;
    const OperationBounds& rule = type.operation_bounds;
    std::optional<Bounds> out;
    switch (rule.kind) {
      case OperationBounds::Kind::Enclose:
        for (std::size_t i = 0; i < node.inputs.size(); ++i) {
          const std::optional<Bounds> in = i == 0 ? first : input(node, i);
          if (!in) return std::nullopt;
          out = out ? enclose(*out, *in) : *in;
        }
        break;
      case OperationBounds::Kind::Common:
        // Inside every input's bounds, so the smallest sphere will do, and the boxes' common part.
        for (std::size_t i = 0; i < node.inputs.size(); ++i) {
          const std::optional<Bounds> in = i == 0 ? first : input(node, i);
          if (!in) continue;
          if (!out) {
            out = in;
            continue;
          }
          if (in->sphere.radius < out->sphere.radius) out->sphere = in->sphere;
          out->box.min = glm::max(out->box.min, in->box.min);
          out->box.max = glm::min(out->box.max, in->box.max);
        }
        // Boxes that do not meet hold no surface: a box of no size between them says as much.
        if (out) {
          const dvec3 middle = 0.5 * (out->box.min + out->box.max);
          out->box.min = glm::min(out->box.min, middle);
          out->box.max = glm::max(out->box.max, middle);
        }
        break;
      case OperationBounds::Kind::FirstInput:
        out = first;
        break;
    }
    if (out && rule.grows_by) out = grown(*out, rule.grows_by(node.params));
    return out;
  }

  const Scene& scene_;
  const TypeRegistry& types_;
  std::unordered_map<std::string, int> index_;
  std::unordered_map<int, std::optional<Bounds>> memo_;
};

// A node's bounds from items order[begin, end): the box holding their boxes, and about its
// centre (the shader keeps one centre per node) the sphere holding their spheres.
void fit_node(const std::vector<Bounds>& items, const std::vector<int>& order, int begin, int end, BvhNode& node) {
  BoundingBox box = items[std::size_t(order[std::size_t(begin)])].box;
  for (int i = begin; i < end; ++i) box = enclose(box, items[std::size_t(order[std::size_t(i)])].box);
  const dvec3 center = box.center();
  double radius = 0;
  for (int i = begin; i < end; ++i) {
    const BoundingSphere& s = items[std::size_t(order[std::size_t(i)])].sphere;
    radius = std::max(radius, glm::length(s.center - center) + s.radius);
  }
  // Slightly larger than exact, so float rounding on the device never cuts a surface.
  node.sphere = BoundingSphere{center, radius * (1 + 1e-6)};
  node.box = box;
}

int build(const std::vector<Bounds>& items, std::vector<int>& order, int begin, int end, std::vector<BvhNode>& out) {
  const int index = int(out.size());
  out.push_back({});
  if (end - begin == 1) {
    fit_node(items, order, begin, end, out[std::size_t(index)]);
    out[std::size_t(index)].item = order[std::size_t(begin)];
    out[std::size_t(index)].skip = index + 1;
    return index;
  }
  dvec3 lo(INFINITY), hi(-INFINITY);
  for (int i = begin; i < end; ++i) {
    lo = glm::min(lo, items[std::size_t(order[std::size_t(i)])].sphere.center);
    hi = glm::max(hi, items[std::size_t(order[std::size_t(i)])].sphere.center);
  }
  const dvec3 extent = hi - lo;
  const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
  const int middle = begin + (end - begin) / 2;
  std::nth_element(order.begin() + begin, order.begin() + middle, order.begin() + end, [&](int a, int b) {
    return items[std::size_t(a)].sphere.center[axis] < items[std::size_t(b)].sphere.center[axis];
  });
  build(items, order, begin, middle, out);
  const int second = build(items, order, middle, end, out);
  fit_node(items, order, begin, end, out[std::size_t(index)]);
  out[std::size_t(index)].second = second;
  out[std::size_t(index)].skip = int(out.size());
  return index;
}

}  // namespace

BoundingSphere enclose(const BoundingSphere& a, const BoundingSphere& b) {
  const dvec3 ab = b.center - a.center;
  const double d = glm::length(ab);
  if (d + b.radius <= a.radius) return a;
  if (d + a.radius <= b.radius) return b;
  const double radius = 0.5 * (d + a.radius + b.radius);
  // Slightly larger than exact, so float rounding on the device never cuts a surface.
  return BoundingSphere{a.center + ab * ((radius - a.radius) / d), radius * (1 + 1e-6)};
}

BoundingBox enclose(const BoundingBox& a, const BoundingBox& b) {
  return {glm::min(a.min, b.min), glm::max(a.max, b.max)};
}

Bounds enclose(const Bounds& a, const Bounds& b) { return {enclose(a.sphere, b.sphere), enclose(a.box, b.box)}; }

std::optional<Bounds> node_bounds(const Scene& scene, int node_index) {
  return BoundsAnalysis(scene).of(node_index);
}

std::vector<std::optional<Bounds>> nodes_bounds(const Scene& scene, const std::vector<int>& nodes) {
  BoundsAnalysis analysis(scene);
  std::vector<std::optional<Bounds>> out;
  out.reserve(nodes.size());
  for (int n : nodes) out.push_back(analysis.of(n));
  return out;
}

std::vector<std::optional<Bounds>> object_bounds(const Scene& scene) {
  BoundsAnalysis analysis(scene);
  std::vector<std::optional<Bounds>> out;
  for (const std::string& name : scene.objects) out.push_back(analysis.of(analysis.index_of(name)));
  return out;
}

std::vector<BvhNode> build_bvh(const std::vector<Bounds>& items) {
  std::vector<BvhNode> out;
  if (items.empty()) return out;
  std::vector<int> order(items.size());
  std::iota(order.begin(), order.end(), 0);
  out.reserve(2 * items.size());
  build(items, order, 0, int(items.size()), out);
  return out;
}

}  // namespace procsdf
