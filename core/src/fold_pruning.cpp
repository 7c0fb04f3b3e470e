// See fold_pruning.h.
#include "fold_pruning.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

// A cell's index in a grid `r` cells a side: x fastest, then y, then z.
std::size_t cell_index(glm::ivec3 at, int r) {
  return (std::size_t(at.z) * std::size_t(r) + std::size_t(at.y)) * std::size_t(r) + std::size_t(at.x);
}

// Child c (0 to 7: x by bit 0, y by bit 1, z by bit 2) of the cell at `parent`, one level down.
glm::ivec3 child_at(glm::ivec3 parent, int c) { return 2 * parent + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1); }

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
  // Since the last step that was not a union (or the list's start): the least lower bound of
  // the values it took, the value so far's included, and the largest k. A polynomial smooth
  // minimum of x >= m - K and a >= m over k <= K is at least m - K, so however many unions the
  // run takes, the value so far stays above run_low - run_k (bounds.cpp counts a chain's reach
  // alike), where the steps' k/4 each would add up.
  double run_low = kInf, run_k = 0;

  void start(std::uint32_t i, double low, double high) {
    count = 0;
    kept[count++] = i;
    acc = {low, high};
    run_low = low;
    run_k = 0;
  }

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
      start(i, low, high);
      return;
    }
    switch (e.op) {
      case FoldOp::Union:
        // smin(acc, d) is d where acc >= d + k: what came before is a no-op, and the fold may
        // start here. (Far elements early in the order would otherwise stay in every cell: the
        // value so far is far above everything until a near one comes.)
        if (acc.low >= high + e.k) {
          start(i, low, high);
          return;
        }
        // smin(acc, d) is acc where d >= acc + k.
        if (low >= acc.high + e.k) return;
        run_low = std::min(run_low, low);
        run_k = std::max(run_k, e.k);
        acc = {std::max(std::min(acc.low, low) - 0.25 * e.k, run_low - run_k), std::min(acc.high, high)};
        kept[count++] = i;
        return;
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
    run_low = acc.low;
    run_k = 0;
    kept[count++] = i;
  }
};

// A part of one level of the grid, the cells one thread wrote: per cell its place at the level,
// its list (a span of `words`), the list's hash (to share equal lists, below) and a lower bound
// of the fold over the cell.
struct LevelPart {
  std::vector<glm::ivec3> at;
  std::vector<std::uint32_t> first, count;
  std::vector<std::uint64_t> hash;
  std::vector<double> low;
  std::vector<std::uint32_t> words;

  void add(glm::ivec3 place, const std::uint32_t* list, std::size_t n, double lower) {
    at.push_back(place);
    low.push_back(lower);
    first.push_back(std::uint32_t(words.size()));
    count.push_back(std::uint32_t(n));
    std::uint64_t h = 0x9e3779b97f4a7c15ull ^ n;
    for (std::size_t i = 0; i < n; ++i) h = (h ^ list[i]) * 0x100000001b3ull;
    hash.push_back(h ^ (h >> 29));
    words.insert(words.end(), list, list + n);
  }
};

// A level: its parts in cell order, and where each cell is (part, index in it).
struct Level {
  std::vector<LevelPart> parts;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> cells;

  void index() {
    cells.clear();
    for (std::size_t p = 0; p < parts.size(); ++p)
      for (std::size_t c = 0; c < parts[p].at.size(); ++c) cells.emplace_back(std::uint32_t(p), std::uint32_t(c));
  }
  // The words the grid would store at this level: every list, or (a render kernel's grid) those
  // of the cells it may not skip, where the fold is not at least a cell's edge (FoldGrid::skipped).
  std::size_t stored_words(bool all, double edge) const {
    std::size_t n = 0;
    for (const LevelPart& part : parts)
      for (std::size_t c = 0; c < part.count.size(); ++c)
        if (all || part.low[c] < edge) n += part.count[c];
    return n;
  }
  // The mean list of the cells that may hold surface, where rays need the lists.
  double surface_mean() const {
    double words = 0, cells = 0;
    for (const LevelPart& part : parts)
      for (std::size_t c = 0; c < part.count.size(); ++c)
        if (!(part.low[c] > 0)) {
          words += double(part.count[c]);
          cells += 1;
        }
    return cells > 0 ? words / cells : 0;
  }
};

// Per cell of a grid `resolution` cells a side, the layers of cells around it where the fold is
// positive all over (`low` above 0), in every direction: the Chebyshev distance to the nearest
// cell where it may not be, less one (0 for the cells themselves), in two sweeps over the 26
// neighbours, forward then back. Cells past the grid's faces count as clear: the fold is
// positive outside the grid, and a segment between two points of the grid stays inside it.
std::vector<std::uint32_t> clear_layers(const std::vector<float>& low, int resolution) {
  const int r = resolution;
  std::vector<int> d(low.size());
  for (std::size_t c = 0; c < low.size(); ++c) d[c] = low[c] > 0 ? r + 1 : 0;
  auto sweep = [&](int from, int to, int step) {
    for (int z = from; z != to; z += step)
      for (int y = from; y != to; y += step)
        for (int x = from; x != to; x += step) {
          int& here = d[cell_index({x, y, z}, r)];
          if (here == 0) continue;
          // The neighbours the sweep has passed: those before in (z, y, x) order.
          for (int dz = -1; dz <= 0; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
                const int nx = x + step * dx, ny = y + step * dy, nz = z + step * dz;
                if (nx < 0 || ny < 0 || nz < 0 || nx >= r || ny >= r || nz >= r) continue;
                here = std::min(here, 1 + d[cell_index({nx, ny, nz}, r)]);
              }
        }
  };
  sweep(0, r, 1);
  sweep(r - 1, -1, -1);
  std::vector<std::uint32_t> layers(low.size());
  for (std::size_t c = 0; c < low.size(); ++c) layers[c] = std::uint32_t(std::max(0, std::min(d[c], r) - 1));
  return layers;
}

}  // namespace

int fold_grid_resolution(std::size_t elements) {
  const double want = std::cbrt(256.0 * double(elements));
  int r = 4;
  while (r < 64 && r < want) r *= 2;
  return r;
}

FoldGrid prune_fold(const std::vector<FoldElement>& elements, const BoundingBox& box, int max_resolution,
                    std::size_t max_words, bool lists_where_skipped) {
  FoldGrid grid;
  grid.box = box;
  int resolution = 1;
  if (elements.empty()) {
    grid.resolution = 1;
    grid.first = grid.count = grid.layers = {0};
    grid.low = {0};
    grid.lists.assign(8, 0);
    return grid;
  }
  // Level by level, each cell's list from its parent's: level l has 2^l cells per axis. The eight
  // children of a cell take its candidates together, each candidate read once for all eight.
  Level level;
  {
    std::vector<std::uint32_t> room(elements.size());
    CellFold root{box, {kInf, kInf}, room.data(), 0};
    for (std::size_t i = 0; i < elements.size(); ++i) root.take(elements[i], std::uint32_t(i));
    level.parts.resize(1);
    level.parts[0].add(glm::ivec3(0), room.data(), root.count, root.acc.low);
    level.index();
  }
  const dvec3 size = box.max - box.min;
  for (int per_axis = 2; per_axis <= max_resolution; per_axis *= 2) {
    const dvec3 cell = size / double(per_axis), parent_cell = 2.0 * cell;
    const double parent_edge = std::min({parent_cell.x, parent_cell.y, parent_cell.z});
    // The parents are split over the machine's threads, each writing a part of the level.
    const std::size_t parents = level.cells.size();
    const std::size_t threads =
        std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), (parents + 63) / 64);
    Level next;
    next.parts.resize(threads);
    auto build = [&](std::size_t part) {
      LevelPart& out = next.parts[part];
      const std::size_t begin = parents * part / threads, end = parents * (part + 1) / threads;
      out.at.reserve(8 * (end - begin));
      std::vector<std::uint32_t> room;
      for (std::size_t p = begin; p < end; ++p) {
        const LevelPart& in = level.parts[level.cells[p].first];
        const std::uint32_t local = level.cells[p].second;
        const std::size_t n = in.count[local];
        const std::uint32_t* candidates = in.words.data() + in.first[local];
        const glm::ivec3 parent = in.at[local];
        // A render kernel's grid settles a cell where the fold is at least the cell's edge: it
        // and all its parts are skipped (FoldGrid::skipped) at any level, and need no list.
        if (!lists_where_skipped && in.low[local] >= parent_edge) {
          for (int c = 0; c < 8; ++c) out.add(child_at(parent, c), candidates, 0, in.low[local]);
          continue;
        }
        if (n <= 4) {  // a list of a few is not worth testing again: the children keep it
          for (int c = 0; c < 8; ++c) out.add(child_at(parent, c), candidates, n, in.low[local]);
          continue;
        }
        CellFold children[8];
        room.resize(8 * n);
        for (int c = 0; c < 8; ++c) {
          const glm::ivec3 at = child_at(parent, c);
          children[c] = {BoundingBox{box.min + dvec3(at) * cell, box.min + dvec3(at + 1) * cell}, {kInf, kInf},
                         room.data() + std::size_t(c) * n, 0};
        }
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
        for (int c = 0; c < 8; ++c)
          out.add(child_at(parent, c), children[c].kept, children[c].count, std::max(children[c].acc.low, in.low[local]));
      }
    };
    std::vector<std::thread> workers;
    for (std::size_t t = 1; t < threads; ++t) workers.emplace_back(build, t);
    build(0);
    for (std::thread& w : workers) w.join();
    // Worth it: within the words (a cell takes two) and, past 8 cells per axis (where cells are
    // still far larger than what they hold), shorter lists by a quarter on average where there
    // may be surface. Else the level above.
    const std::size_t words = next.stored_words(lists_where_skipped, std::min({cell.x, cell.y, cell.z}));
    if (words + 2 * 8 * parents > max_words || (per_axis > 8 && next.surface_mean() > 0.75 * level.surface_mean()))
      break;
    level = std::move(next);
    level.index();
    resolution = per_axis;
  }
  grid.resolution = resolution;
  const std::size_t cells = level.cells.size();
  grid.first.assign(cells, 0);
  grid.count.assign(cells, 0);
  grid.low.assign(cells, 0);
  std::vector<std::size_t> index_of(cells);  // a level's cell: its index in the grid
  for (std::size_t c = 0; c < cells; ++c) {
    const LevelPart& part = level.parts[level.cells[c].first];
    index_of[c] = cell_index(part.at[level.cells[c].second], resolution);
    // Rounded down in float, the kernel's.
    const double low = part.low[level.cells[c].second];
    float low_f = float(low);
    if (double(low_f) > low) low_f = std::nextafter(low_f, -INFINITY);
    grid.low[index_of[c]] = low_f;
  }
  grid.layers = clear_layers(grid.low, resolution);
  // Cells of the same list share it (those away from the surface often keep the same few): an
  // open-addressed table of the lists stored so far, by hash, each entry a cell holding one.
  std::size_t slots = 16;
  while (slots < 2 * cells) slots *= 2;
  std::vector<std::uint32_t> table(slots, std::uint32_t(-1));
  for (std::size_t c = 0; c < cells; ++c) {
    const LevelPart& part = level.parts[level.cells[c].first];
    const std::uint32_t local = level.cells[c].second;
    const std::size_t index = index_of[c];
    if (!lists_where_skipped && grid.skipped(index)) continue;  // no list: the kernel never reads it
    const std::uint32_t* list = part.words.data() + part.first[local];
    const std::uint32_t n = part.count[local];
    std::size_t slot = part.hash[local] & (slots - 1);
    while (table[slot] != std::uint32_t(-1)) {
      const std::size_t other = table[slot];
      const LevelPart& o = level.parts[level.cells[other].first];
      const std::uint32_t ol = level.cells[other].second;
      if (o.hash[ol] == part.hash[local] && o.count[ol] == n &&
          std::equal(list, list + n, o.words.data() + o.first[ol]))
        break;
      slot = (slot + 1) & (slots - 1);
    }
    if (table[slot] == std::uint32_t(-1)) {
      table[slot] = std::uint32_t(c);
      grid.first[index] = std::uint32_t(grid.lists.size());
      grid.lists.insert(grid.lists.end(), list, list + n);
      grid.lists.resize((grid.lists.size() + 3) / 4 * 4, 0);
    } else {
      grid.first[index] = grid.first[index_of[table[slot]]];
    }
    grid.count[index] = n;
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
