// See fold_pruning.h.
#include "fold_pruning.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>
#include <unordered_map>
#include <thread>

namespace procsdf {
namespace {

using glm::dvec3;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The polynomial smooth minimum, as glsl_templates/nodes/smooth_union.glsl and node_table.cpp.
double smooth_min(double a, double b, double k) {
  if (k <= 0.0) return std::min(a, b);
  const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  return b + (a - b) * h - k * h * (1.0 - h);
}

// The nearest and farthest distances from `c` to a point of `box`.
double nearest(const BoundingBox& box, const dvec3& c) {
  const dvec3 q = glm::max(glm::max(box.min - c, c - box.max), dvec3(0.0));
  return glm::length(q);
}
double farthest(const BoundingBox& box, const dvec3& c) {
  const dvec3 q = glm::max(glm::abs(box.min - c), glm::abs(box.max - c));
  return glm::length(q);
}

// The bounds of the value so far over a cell, from the steps kept before.
struct Interval {
  double low, high;
};

// Writes into `kept` the elements of `candidates` (in fold order, element 0 first) that are not
// a no-op everywhere in `box`.
void keep(const std::vector<FoldElement>& elements, const std::vector<std::uint32_t>& candidates,
          const BoundingBox& box, std::vector<std::uint32_t>& kept) {
  kept.clear();
  Interval acc{kInf, kInf};
  for (std::uint32_t i : candidates) {
    const FoldElement& e = elements[i];
    // Most candidates of a union are left out for being far: that test first, on squares.
    const dvec3 gap = glm::max(glm::max(box.min - e.sphere.center, e.sphere.center - box.max), dvec3(0.0));
    if (e.op == FoldOp::Union && !kept.empty()) {
      const double reach = acc.high + e.k + e.sphere.radius;  // low >= acc.high + k, below
      if (reach < 0 || glm::dot(gap, gap) >= reach * reach) continue;
    }
    const double low = glm::length(gap) - e.sphere.radius;
    const double high = farthest(box, e.sphere.center) + e.center_value;
    if (kept.empty()) {  // the fold's first value (element 0, always a candidate)
      kept.push_back(i);
      acc = {low, high};
      continue;
    }
    switch (e.op) {
      case FoldOp::Union:
        // smin(acc, d) is d where acc >= d + k: what came before is a no-op, and the fold may
        // start here. (Far elements early in the order would otherwise stay in every cell: the
        // value so far is far above everything until a near one comes.)
        if (acc.low >= high + e.k) {
          kept.clear();
          kept.push_back(i);
          acc = {low, high};
          continue;
        }
        // smin(acc, d) is acc where d >= acc + k.
        if (low >= acc.high + e.k) continue;
        acc = {std::min(acc.low, low) - 0.25 * e.k, std::min(acc.high, high)};
        break;
      case FoldOp::Intersection:
        // smax(acc, d) is acc where d <= acc - k.
        if (high <= acc.low - e.k) continue;
        acc = {std::max(acc.low, low), std::max(acc.high, high) + 0.25 * e.k};
        break;
      case FoldOp::Subtraction:
        // smax(acc, -d) is acc where -d <= acc - k.
        if (low >= e.k - acc.low) continue;
        acc = {std::max(acc.low, -high), std::max(acc.high, -low) + 0.25 * e.k};
        break;
    }
    kept.push_back(i);
  }
}

}  // namespace

int fold_grid_resolution(std::size_t elements) {
  const double want = std::cbrt(16.0 * double(elements));
  int r = 4;
  while (r < 64 && r < want) r *= 2;
  return r;
}

FoldGrid prune_fold(const std::vector<FoldElement>& elements, const BoundingBox& box, int resolution) {
  FoldGrid grid;
  grid.resolution = resolution;
  grid.box = box;
  const std::size_t cells = std::size_t(resolution) * std::size_t(resolution) * std::size_t(resolution);
  grid.first.assign(cells, 0);
  grid.count.assign(cells, 0);
  if (elements.empty()) return grid;
  // Level by level, each cell's list from its parent's: level l has 2^l cells per axis.
  struct Cell {
    glm::ivec3 at;  // at its level
    std::vector<std::uint32_t> list;
  };
  std::vector<std::uint32_t> all(elements.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = std::uint32_t(i);
  std::vector<Cell> level;
  level.push_back({glm::ivec3(0), {}});
  keep(elements, all, box, level[0].list);
  const dvec3 size = box.max - box.min;
  for (int per_axis = 2; per_axis <= resolution; per_axis *= 2) {
    const dvec3 cell = size / double(per_axis);
    std::vector<Cell> next;
    next.reserve(level.size() * 8);
    next.resize(level.size() * 8);
    // The cells of a level are independent: split over the machine's threads.
    auto build = [&](std::size_t begin, std::size_t end) {
      for (std::size_t p = begin; p < end; ++p) {
        const Cell& parent = level[p];
        for (int child = 0; child < 8; ++child) {
          Cell& c = next[8 * p + std::size_t(child)];
          c.at = 2 * parent.at + glm::ivec3(child & 1, (child >> 1) & 1, (child >> 2) & 1);
          // A list of a few is not worth testing again: the cell keeps its parent's.
          if (parent.list.size() <= 4) {
            c.list = parent.list;
            continue;
          }
          const BoundingBox b{box.min + dvec3(c.at) * cell, box.min + dvec3(c.at + 1) * cell};
          keep(elements, parent.list, b, c.list);
        }
      }
    };
    const std::size_t threads = std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), (level.size() + 63) / 64);
    std::vector<std::thread> workers;
    for (std::size_t t = 1; t < threads; ++t)
      workers.emplace_back(build, level.size() * t / threads, level.size() * (t + 1) / threads);
    build(0, level.size() / threads);
    for (std::thread& w : workers) w.join();
    level = std::move(next);
  }
  // Cells of the same list share it (those away from the surface often keep the same few).
  std::unordered_map<std::string_view, std::uint32_t> stored;
  for (const Cell& c : level) {
    const std::size_t index = (std::size_t(c.at.z) * std::size_t(resolution) + std::size_t(c.at.y)) * std::size_t(resolution) +
                              std::size_t(c.at.x);
    const std::string_view key(reinterpret_cast<const char*>(c.list.data()), c.list.size() * sizeof(std::uint32_t));
    const auto [it, fresh] = stored.try_emplace(key, std::uint32_t(grid.lists.size()));
    if (fresh) {
      grid.lists.insert(grid.lists.end(), c.list.begin(), c.list.end());
      grid.lists.resize((grid.lists.size() + 3) / 4 * 4, 0);
    }
    grid.first[index] = it->second;
    grid.count[index] = std::uint32_t(c.list.size());
  }
  grid.lists.resize(grid.lists.size() + 8, 0);
  return grid;
}

double fold_value(const std::vector<FoldElement>& elements, const std::vector<double>& values,
                  const std::vector<std::uint32_t>& order) {
  double acc = kInf;
  bool first = true;
  for (std::uint32_t i : order) {
    const double d = values[i];
    if (first) {
      acc = d;
      first = false;
      continue;
    }
    const FoldElement& e = elements[i];
    switch (e.op) {
      case FoldOp::Union: acc = smooth_min(acc, d, e.k); break;
      case FoldOp::Intersection: acc = -smooth_min(-acc, -d, e.k); break;
      case FoldOp::Subtraction: acc = -smooth_min(-acc, d, e.k); break;
    }
  }
  return acc;
}

}  // namespace procsdf
