// Bounds of the scene's shapes, from the graph on the CPU: a sphere and an axis-aligned box, each
// known to contain the node's surface, or none where nothing is known (a plane, a custom node
// without a bounding annotation). The generator uses them to cull: a bounding-volume hierarchy
// over the objects' bounds, so a point evaluates only the objects that can be nearer than the
// nearest found so far (a sphere test per object where there are few), and a ray marches only
// where it is inside both bounds of the whole scene.
#pragma once

#include <algorithm>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "procsdf/bounding_volumes.h"
#include "procsdf/scene.h"

namespace procsdf {

// The smallest sphere holding both, and the smallest box; for bounds, each of the two.
BoundingSphere enclose(const BoundingSphere& a, const BoundingSphere& b);
BoundingBox enclose(const BoundingBox& a, const BoundingBox& b);
Bounds enclose(const Bounds& a, const Bounds& b);

// Bounds holding the surface of node `node_index`'s sub-graph (in world space), or nullopt.
// Lipschitz-aware: blends grow the bounds by their radius, round and onion by theirs.
std::optional<Bounds> node_bounds(const Scene& scene, int node_index);
// The same for every entry of scene.objects, sharing the work of shared sub-graphs.
std::vector<std::optional<Bounds>> object_bounds(const Scene& scene);
// The same for each of `nodes`.
std::vector<std::optional<Bounds>> nodes_bounds(const Scene& scene, const std::vector<int>& nodes);

// A bounding-volume hierarchy over bounds, flattened in depth-first order: node i's first
// child is i + 1 and its second is `second`; a leaf holds one item. `skip` is the node after
// i's subtree (the node count for the last), so a traversal needs no stack.
struct BvhNode {
  BoundingSphere sphere;  // holds every item's sphere of the subtree; centred on its box
  BoundingBox box;        // holds every item's box of the subtree
  int second = -1;  // internal nodes
  int item = -1;    // leaves: the index into the items given to build_bvh
  int skip = -1;
};

// Top-down, splitting at the median of the centres along the widest axis: balanced, so its
// depth is ceil(log2(n)). A node's box holds its items' boxes, and its sphere, centred on that
// box, each item's sphere (tighter than a sphere around its children's spheres).
std::vector<BvhNode> build_bvh(const std::vector<Bounds>& items);

}  // namespace procsdf
