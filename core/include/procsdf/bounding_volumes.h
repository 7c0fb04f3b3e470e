// The two volumes every bound in procsdf is made of, a sphere and an axis-aligned box, on their
// own so the node table's rows can say how each built-in shape is bounded (node_table.h) and the
// bounds analysis (bounds.h) can combine them.
#pragma once

#include <algorithm>

#include <glm/glm.hpp>

namespace procsdf {

struct BoundingSphere {
  glm::dvec3 center{0.0};
  double radius = 0;
  // A lower bound of the distance from p to anything inside (negative inside).
  double lower_distance(const glm::dvec3& p) const { return glm::length(p - center) - radius; }
};

struct BoundingBox {
  glm::dvec3 min{0.0}, max{0.0};
  glm::dvec3 center() const { return 0.5 * (min + max); }
  glm::dvec3 half_size() const { return 0.5 * (max - min); }
  // A lower bound of the distance from p to anything inside (negative inside): the largest
  // distance along one axis.
  double lower_distance(const glm::dvec3& p) const {
    const glm::dvec3 q = glm::abs(p - center()) - half_size();
    return std::max(q.x, std::max(q.y, q.z));
  }
};

// Both bounds of one node: its surface lies inside the sphere and inside the box.
struct Bounds {
  BoundingSphere sphere;
  BoundingBox box;
};

}  // namespace procsdf
