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

// The bounds of the value so far over a cell, from the steps kept before.
struct Interval {
  double low, high;
};

// The elements one cell keeps, in fold order, as candidates come (element 0 first): each is
// left out where it is a no-op everywhere in the cell's box, or starts the list afresh where it
// makes what came before one.
struct CellFold {
  BoundingBox box;
  Interval acc{kInf, kInf};
  std::uint32_t* kept = nullptr;  // room for every candidate
  std::size_t count = 0;

  void take(const FoldElement& e, std::uint32_t i) {
    const dvec3 gap = glm::max(glm::max(box.min - e.sphere.center, e.sphere.center - box.max), dvec3(0.0));
    const dvec3 far = glm::max(glm::abs(box.min - e.sphere.center), glm::abs(box.max - e.sphere.center));
    take(e, i, glm::dot(gap, gap), glm::dot(far, far));
  }

  // The same, given the squared nearest and farthest distances from the sphere's centre to the box.
  void take(const FoldElement& e, std::uint32_t i, double gap2, double far2) {
    // Most candidates of a union are left out for being far: that test first, on squares.
    if (e.op == FoldOp::Union && count > 0) {
      const double reach = acc.high + e.k + e.sphere.radius;  // low >= acc.high + k, below
      if (reach < 0 || gap2 >= reach * reach) return;
    }
    const double low = std::sqrt(gap2) - e.sphere.radius;
    const double high = std::sqrt(far2) + e.center_value;
    if (count == 0) {  // the fold's first value
      kept[count++] = i;
      acc = {low, high};
      return;
    }
    switch (e.op) {
      case FoldOp::Union:
        // smin(acc, d) is d where acc >= d + k: what came before is a no-op, and the fold may
        // start here. (Far elements early in the order would otherwise stay in every cell: the
        // value so far is far above everything until a near one comes.)
        if (acc.low >= high + e.k) {
          count = 0;
          kept[count++] = i;
          acc = {low, high};
          return;
        }
        // smin(acc, d) is acc where d >= acc + k.
        if (low >= acc.high + e.k) return;
        acc = {std::min(acc.low, low) - 0.25 * e.k, std::min(acc.high, high)};
        break;
      case FoldOp::Intersection:
        // smax(acc, d) is acc where d <= acc - k.
        if (high <= acc.low - e.k) return;
        acc = {std::max(acc.low, low), std::max(acc.high, high) + 0.25 * e.k};
        break;
      case FoldOp::Subtraction:
        // smax(acc, -d) is acc where -d <= acc - k.
        if (low >= e.k - acc.low) return;
        acc = {std::max(acc.low, -high), std::max(acc.high, -low) + 0.25 * e.k};
        break;
    }
    kept[count++] = i;
  }
};

// One level of the grid: per cell its place at the level, and its list (a span of `words`).
struct Level {
  std::vector<glm::ivec3> at;
  std::vector<std::size_t> first, count;
  std::vector<std::uint32_t> words;
};

}  // namespace

int fold_grid_resolution(std::size_t elements) {
  const double want = std::cbrt(256.0 * double(elements));
  int r = 4;
  while (r < 64 && r < want) r *= 2;
  return r;
}

FoldGrid prune_fold(const std::vector<FoldElement>& elements, const BoundingBox& box, int max_resolution,
                    std::size_t max_words) {
  FoldGrid grid;
  grid.box = box;
  int resolution = 1;
  if (elements.empty()) {
    grid.resolution = 1;
    grid.first = grid.count = {0};
    grid.lists.assign(8, 0);
    return grid;
  }
  // Level by level, each cell's list from its parent's: level l has 2^l cells per axis. The eight
  // children of a cell take its candidates together, each candidate read once for all eight.
  Level level;
  level.at.push_back(glm::ivec3(0));
  level.words.resize(elements.size());
  {
    CellFold root{box, {kInf, kInf}, level.words.data(), 0};
    for (std::size_t i = 0; i < elements.size(); ++i) root.take(elements[i], std::uint32_t(i));
    level.first.push_back(0);
    level.count.push_back(root.count);
    level.words.resize(root.count);
  }
  const dvec3 size = box.max - box.min;
  for (int per_axis = 2; per_axis <= max_resolution; per_axis *= 2) {
    const dvec3 cell = size / double(per_axis);
    // The parents are split over the machine's threads, each writing a level part of its own.
    const std::size_t parents = level.at.size();
    const std::size_t threads =
        std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), (parents + 63) / 64);
    std::vector<Level> parts(threads);
    auto build = [&](std::size_t part) {
      Level& out = parts[part];
      const std::size_t begin = parents * part / threads, end = parents * (part + 1) / threads;
      out.at.reserve(8 * (end - begin));
      std::vector<std::uint32_t> room;
      for (std::size_t p = begin; p < end; ++p) {
        const std::size_t n = level.count[p];
        const std::uint32_t* candidates = level.words.data() + level.first[p];
        CellFold children[8];
        room.resize(8 * n);
        for (int c = 0; c < 8; ++c) {
          const glm::ivec3 at = 2 * level.at[p] + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
          children[c] = {BoundingBox{box.min + dvec3(at) * cell, box.min + dvec3(at + 1) * cell}, {kInf, kInf},
                         room.data() + std::size_t(c) * n, 0};
          out.at.push_back(at);
        }
        if (n <= 4) {  // a list of a few is not worth testing again: the children keep it
          for (CellFold& c : children) {
            std::copy(candidates, candidates + n, c.kept);
            c.count = n;
          }
        } else {
          // Per axis, the squared gap and farthest reach to the lower and the upper half: each
          // child's squared distances are sums of one of each.
          const dvec3 lo = children[0].box.min, mid = children[0].box.max, hi = children[7].box.max;
          for (std::size_t k = 0; k < n; ++k) {
            const FoldElement& e = elements[candidates[k]];
            const dvec3 c = e.sphere.center;
            const dvec3 gap_low = glm::max(glm::max(lo - c, c - mid), dvec3(0.0));
            const dvec3 gap_high = glm::max(glm::max(mid - c, c - hi), dvec3(0.0));
            const dvec3 far_low = glm::max(glm::abs(lo - c), glm::abs(mid - c));
            const dvec3 far_high = glm::max(glm::abs(mid - c), glm::abs(hi - c));
            const dvec3 g[2] = {gap_low * gap_low, gap_high * gap_high};
            const dvec3 f[2] = {far_low * far_low, far_high * far_high};
            for (int ch = 0; ch < 8; ++ch) {
              const int x = ch & 1, y = (ch >> 1) & 1, z = (ch >> 2) & 1;
              children[ch].take(e, candidates[k], g[x].x + g[y].y + g[z].z, f[x].x + f[y].y + f[z].z);
            }
          }
        }
        for (const CellFold& c : children) {
          out.first.push_back(out.words.size());
          out.count.push_back(c.count);
          out.words.insert(out.words.end(), c.kept, c.kept + c.count);
        }
      }
    };
    std::vector<std::thread> workers;
    for (std::size_t t = 1; t < threads; ++t) workers.emplace_back(build, t);
    build(0);
    for (std::thread& w : workers) w.join();
    std::size_t words = 0;
    for (const Level& part : parts) words += part.words.size();
    // Worth it: within the words (a cell takes two) and, past 8 cells per axis (where cells are still far larger
    // than what they hold), shorter lists by a quarter on average. Else the level above.
    if (words + 2 * 8 * parents > max_words || (per_axis > 8 && double(words) / 8.0 > 0.75 * double(level.words.size())))
      break;
    Level next;
    for (Level& part : parts) {
      const std::size_t base = next.words.size();
      next.at.insert(next.at.end(), part.at.begin(), part.at.end());
      for (std::size_t f : part.first) next.first.push_back(base + f);
      next.count.insert(next.count.end(), part.count.begin(), part.count.end());
      next.words.insert(next.words.end(), part.words.begin(), part.words.end());
    }
    level = std::move(next);
    resolution = per_axis;
  }
  grid.resolution = resolution;
  const std::size_t cells = std::size_t(resolution) * std::size_t(resolution) * std::size_t(resolution);
  grid.first.assign(cells, 0);
  grid.count.assign(cells, 0);
  // Cells of the same list share it (those away from the surface often keep the same few).
  std::unordered_map<std::string_view, std::uint32_t> stored;
  for (std::size_t c = 0; c < level.at.size(); ++c) {
    const glm::ivec3 at = level.at[c];
    const std::size_t index =
        (std::size_t(at.z) * std::size_t(resolution) + std::size_t(at.y)) * std::size_t(resolution) + std::size_t(at.x);
    const std::uint32_t* list = level.words.data() + level.first[c];
    const std::string_view key(reinterpret_cast<const char*>(list), level.count[c] * sizeof(std::uint32_t));
    const auto [it, fresh] = stored.try_emplace(key, std::uint32_t(grid.lists.size()));
    if (fresh) {
      grid.lists.insert(grid.lists.end(), list, list + level.count[c]);
      grid.lists.resize((grid.lists.size() + 3) / 4 * 4, 0);
    }
    grid.first[index] = it->second;
    grid.count[index] = std::uint32_t(level.count[c]);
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
