// Bounds of the scene's shapes, from the graph on the CPU: a sphere known to contain each node's
// surface, or none where nothing is known (a plane, a custom node without a bounding annotation).
// The generator uses them to cull: a bounding-volume hierarchy over the objects, so a point
// evaluates only the objects that can be nearer than the nearest found so far, and a ray
// marches only where it is inside the scene's bounds.
#pragma once

#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "procsdf/scene.h"

namespace procsdf {

struct BoundingSphere {
  glm::dvec3 center{0.0};
  double radius = 0;
  // A lower bound of the distance from p to anything inside (negative inside).
  double lower_distance(const glm::dvec3& p) const { return glm::length(p - center) - radius; }
};

// The smallest sphere holding both.
BoundingSphere enclose(const BoundingSphere& a, const BoundingSphere& b);

// A sphere holding the surface of node `node_index`'s sub-graph (in world space), or nullopt.
// Lipschitz-aware: blends grow the bound by their radius, round and onion by theirs.
std::optional<BoundingSphere> node_bounds(const Scene& scene, int node_index);
// The same for every entry of scene.objects, sharing the work of shared sub-graphs.
std::vector<std::optional<BoundingSphere>> object_bounds(const Scene& scene);

// A bounding-volume hierarchy over spheres, flattened in depth-first order: node i's first
// child is i + 1 and its second is `second`; a leaf holds one item. `skip` is the node after
// i's subtree (the node count for the last), so a traversal needs no stack.
struct BvhNode {
  BoundingSphere sphere;  // holds every item of the subtree
  int second = -1;  // internal nodes
  int item = -1;    // leaves: the index into the spheres given to build_bvh
  int skip = -1;
};

// Top-down, splitting at the median of the centres along the widest axis: balanced, so its
// depth is ceil(log2(n)). A node's sphere is centred on its items' box and holds each item's
// sphere (tighter than a sphere around its children's spheres).
std::vector<BvhNode> build_bvh(const std::vector<BoundingSphere>& items);

}  // namespace procsdf
