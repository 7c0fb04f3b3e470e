// Pruning inside a shape: for a large fold (graph_folds.h) evaluated from the parameter block,
// a grid over its bounds where each cell lists the fold's elements that can change its value
// there, in fold order. Leaving out the others is exact: a left-out step is a no-op everywhere in
// the cell (a smooth union with an input at least k above the value so far returns the value so
// far), so the fold over a cell's list computes what the fold over every element computes, up to
// float rounding (to the bit for sharp steps).
//
// A step can also make everything before it a no-op: a smooth union's value is its element's
// where the value so far is at least k above it, so a cell's list may start at such an element,
// its first value.
//
// Each element's bounds give an interval of its field over a box: below by its bounding sphere
// (the field is at least the distance to the sphere, as for the object hierarchy's culling), above
// by its value at the sphere's centre plus the distance from there (a slope of at most 1). A
// step's value so far has an interval too, from the kept steps before it, so what is left out
// depends on the order: that is the fold's own, since smooth operations are not associative.
//
// The grid is built top-down, as Lipschitz Pruning builds its tree: a cell keeps a subset of its
// parent's list (a step that is a no-op over the parent is one over any part of it), so each
// level tests what the level above kept.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "procsdf/bounding_volumes.h"

namespace procsdf {

// How a step takes its element into the value so far: acc = op(acc, d, k). Their codes are the
// kernel's (glsl_templates/fold.glsl): a union, an intersection, a subtraction (acc minus d), each
// smooth over k (k = 0: the sharp one, to the bit).
enum class FoldOp : std::uint32_t { Union = 0, Intersection = 1, Subtraction = 2 };

struct FoldElement {
  BoundingSphere sphere;  // holds the element's surface
  // An upper bound of the field at the sphere's centre (the field there, or the radius).
  double center_value = 0;
  FoldOp op = FoldOp::Union;  // element 0's is not used: it is the fold's first value
  double k = 0;
};

struct FoldGrid {
  int resolution = 0;  // cells per axis, a power of two
  BoundingBox box;     // the grid's box
  // Per cell (x fastest, then y, then z): its first word in `lists` and its count.
  std::vector<std::uint32_t> first, count;
  // Element indices, each cell's in fold order from a multiple of four words on (a texel), and
  // eight words of padding at the end: the kernel reads the words four at a time.
  std::vector<std::uint32_t> lists;
  // Per cell, a lower bound of the fold over it (rounded down to a float), and where that is
  // above 0 (the cell holds no surface), how many layers of such cells surround it in every
  // direction (0 where it is not; the cells past the grid's faces count as clear).
  std::vector<float> low;
  std::vector<std::uint32_t> layers;

  // The size of a cell, and its smallest edge.
  glm::dvec3 cell_size() const { return (box.max - box.min) / double(resolution); }
  double edge() const {
    const glm::dvec3 s = cell_size();
    return std::min(s.x, std::min(s.y, s.z));
  }
  // Whether a render kernel skips cell `c`: a point p in it is at least max(low + a, b) from the
  // surface, a its distance to the cell's faces and b to the faces of the box `layers` cells
  // around it (the surface lies outside that box, and the fold, 1-Lipschitz, is at least `low`
  // where a segment from p leaves the cell). Only where that is at least a cell's edge, so a
  // skipped cell never holds a hit, nor a normal's sample.
  bool skipped(std::size_t c) const { return low[c] > 0 && (layers[c] >= 1 || low[c] >= edge()); }
};

// The most cells per axis for a fold of `elements`: about 256 cells an element (measured:
// docs/PERFORMANCE.md), a power of two in [4, 64].
int fold_grid_resolution(std::size_t elements);

// The grid over `box` for `elements` in fold order, refined level by level up to
// `max_resolution` cells per axis while a level pays: its cells and lists within `max_words`
// and, past 8 cells per axis, the lists of the cells that may hold surface at most three
// quarters as long as the level above's on average. (A fold whose intersections or subtractions
// keep most elements everywhere stays coarse.) The resolution is a value of the block, not of
// the code: a parameter edit that changes it compiles nothing.
//
// With `lists_where_skipped` false (a render kernel's grid), a cell that `skipped` holds no list,
// and a cell where the fold is at least its edge is settled: it is not refined (its parts would
// all be skipped).
FoldGrid prune_fold(const std::vector<FoldElement>& elements, const BoundingBox& box, int max_resolution,
                    std::size_t max_words, bool lists_where_skipped = true);

// The words all of a scene's grids may take: the block is one storage buffer, its size rounded
// up to a power of two, and lavapipe binds at most 128 MiB in one (maxStorageBufferRange).
inline constexpr std::size_t kMaxFoldWords = std::size_t(12) << 20;

// The fold's value over `elements` in order at p, given each element's value: the reference the
// pruned lists are checked against (tests), in double.
double fold_value(const std::vector<FoldElement>& elements, const std::vector<double>& values,
                  const std::vector<std::uint32_t>& order);

}  // namespace procsdf
