// Large folds as data (generator_flattening.h): a chain of unions, intersections and
// subtractions (graph_folds.h) of many elements is one function that loops over the elements a
// grid cell lists (fold_pruning.h), each element the case of its structure's group, its values a
// row of the group's array. Compile time then grows with the structures, not the elements, and
// the cost of an evaluation with the elements that can change the value where it is evaluated.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "fold_pruning.h"
#include "generator_flattening.h"
#include "graph_folds.h"
#include "procsdf/cpu_field.h"

namespace procsdf {
namespace {

// A cell's count with this bit set: a cell a render kernel skips, its first word its bound.
constexpr std::uint32_t kSkippedCell = 0x80000000u;

// The fold operation of a built-in link's type, and its blend radius; false for a link no fold
// step takes.
bool fold_op_of(const NodeType& type, const Node& node, FoldOp& op, double& k) {
  k = 0;
  const std::string& n = type.name;
  if (n == "union" || n == "smooth_union") op = FoldOp::Union;
  else if (n == "intersection" || n == "smooth_intersection") op = FoldOp::Intersection;
  else if (n == "subtraction" || n == "smooth_subtraction") op = FoldOp::Subtraction;
  else return false;
  if (n.rfind("smooth_", 0) == 0) k = node.params[0].v.x;
  return true;
}

}  // namespace

std::string GraphFlattener::instance_code(const std::string& text, std::uint32_t texel, std::size_t stride,
                                          const std::vector<FieldType>& types) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '@') {
      out += text[i];
      continue;
    }
    const std::size_t end = text.find('@', i + 1);
    const std::size_t j = std::stoul(text.substr(i + 1, end - i - 1));
    const char* swizzle = types[j] == FieldType::Vec4 ? "" : types[j] == FieldType::Vec3 ? ".xyz" : ".x";
    const std::string element = texel_fetch(texel, "row * " + std::to_string(stride) + " + " + std::to_string(j)) + swizzle;
    out += types[j] == FieldType::Int ? "int(" + element + ")" : types[j] == FieldType::UInt ? "uint(" + element + ")" : element;
    i = end;
  }
  return out;
}

std::string GraphFlattener::eval_data_fold(int top, int point) {
  // Inside an instanced object or another fold's element the fold stays code: its values are
  // that row's, and the grid would be the group's, not the element's.
  if (instance_) return "";
  // Pruning inside a shape is culling: with it off (render kernels) every element is code, as
  // it was. The probe kernel, exact everywhere, always takes the data.
  if (options_.kind != KernelKind::Probe && !scene_.render.culling) return "";
  // Whether the fold is data, and its function, are the node's, at whatever point it is met.
  if (const auto known = data_fold_of_.find(top); known != data_fold_of_.end())
    return known->second < 0 ? "" : emit_distance(data_folds_[std::size_t(known->second)].name + "(p" + std::to_string(point) + ")", top);
  data_fold_of_[top] = -1;
  const FoldChain chain = fold_chain_below(top);
  std::vector<int> nodes{chain.first};
  std::vector<FoldElement> elements(1);
  for (int link : chain.links) {
    const Node& node = scene_.nodes[std::size_t(link)];
    FoldOp op;
    double k;
    if (!fold_op_of(*types_.find_node_type(node.type), node, op, k)) return "";
    for (std::size_t i = 1; i < node.inputs.size(); ++i) {
      nodes.push_back(index_of(node.inputs[i]));
      elements.push_back({{}, 0, op, k});
    }
  }
  if (nodes.size() < kDataFoldMinElements) return "";
  // Far from its elements a render kernel evaluates the fold as a lower bound (below), which a
  // use that needs the exact value there (a subtraction's cutter, an onion) cannot take.
  if (options_.kind != KernelKind::Probe) {
    if (exact_far_.empty()) {
      exact_far_.assign(scene_.nodes.size(), 0);
      std::vector<int> pending;
      for (const Node& n : scene_.nodes) {
        const NodeType* t = types_.find_node_type(n.type);
        if (!t || t->category != NodeCategory::Operation) continue;
        const bool cutter = t->name == "subtraction" || t->name == "smooth_subtraction";
        for (std::size_t i = 0; i < n.inputs.size(); ++i)
          if (t->custom || t->name == "onion" || (cutter && i == 1)) pending.push_back(index_of(n.inputs[i]));
      }
      while (!pending.empty()) {
        const int i = pending.back();
        pending.pop_back();
        if (i < 0 || exact_far_[std::size_t(i)]) continue;
        exact_far_[std::size_t(i)] = 1;
        for (const std::string& in : scene_.nodes[std::size_t(i)].inputs) pending.push_back(index_of(in));
      }
    }
    if (exact_far_[std::size_t(top)]) return "";
  }
  const std::vector<std::optional<Bounds>> bounds = nodes_bounds(scene_, nodes);
  for (const std::optional<Bounds>& b : bounds)
    if (!b) return "";

  // The elements' bounds, and the fold's: the box holding theirs, below which the fold lies by
  // at most its reach (bounds.cpp), and the grid's box, that box grown past the reach so the
  // fold is positive everywhere outside it.
  const CpuField cpu(scene_);
  BoundingBox raw = bounds[0]->box;
  double reach = 0, largest = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    FoldElement& e = elements[i];
    e.sphere = bounds[i]->sphere;
    const double at_center = cpu.evaluate_node(nodes[i], e.sphere.center);
    e.center_value = std::isfinite(at_center) ? std::min(at_center, e.sphere.radius) : e.sphere.radius;
    raw = enclose(raw, bounds[i]->box);
    if (i > 0 && e.op == FoldOp::Union) {
      largest = std::max(largest, 0.25 * e.k);
      reach = std::min(reach + 0.25 * e.k, 4 * largest);
    }
  }
  const glm::dvec3 extent = raw.max - raw.min;
  const double margin = reach + 0.05 * std::max({extent.x, extent.y, extent.z, 1e-6});
  const BoundingBox box{raw.min - margin, raw.max + margin};
  const std::size_t words_left = kMaxFoldWords - std::min(kMaxFoldWords, fold_lists_.size());
  const bool probe = options_.kind == KernelKind::Probe;
  const FoldGrid grid = prune_fold(elements, box, fold_grid_resolution(nodes.size()), words_left, probe);

  DataFold fold;
  fold.name = "fold" + std::to_string(data_folds_.size());
  fold.elements = nodes.size();
  // Spheres under built-in transforms (an atom, a ball of a crowd) are their bounding sphere:
  // the kernel computes their distance from it, with no code of their own.
  fold.spheres = std::all_of(nodes.begin(), nodes.end(), [&](int n) {
    while (true) {
      const Node& node = scene_.nodes[std::size_t(n)];
      const NodeType& type = *types_.find_node_type(node.type);
      if (!type.is_similarity()) return type.category == NodeCategory::Primitive && !type.custom && type.name == "sphere";
      n = index_of(node.inputs[0]);
    }
  });
  // One n-ary node: one operation and one k for every step, read once.
  if (chain.links.size() == 1) {
    const Node& node = scene_.nodes[std::size_t(chain.links[0])];
    const NodeType& type = *types_.find_node_type(node.type);
    fold.uniform_op = int(elements[1].op);
    fold.k = type.params.empty() ? "0.0" : param_expression(fold.name, type.params[0], node.params[0]);
  }
  // Each element's code, at p<kFoldPoint>, in its structure's group.
  std::vector<std::pair<int, int>> group_and_row(nodes.size(), {-1, 0});
  if (!fold.spheres)
    for (std::size_t i = 0; i < nodes.size(); ++i) group_and_row[i] = add_instance(fold.groups, nodes[i], kFoldPoint);

  // The block: per element (its sphere) and (group, row, operation, k); each group's rows; the
  // cells, two to a texel (first word, count); the grid's frame and the fold's outer bound.
  const std::uint32_t element_offset = layout_.add_vec4_array(fold.name + "_element", 2 * std::uint32_t(nodes.size()));
  fold.element_texel = element_offset / 16;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const FoldElement& e = elements[i];
    values_.push_back({element_offset + 32 * std::uint32_t(i), FieldType::Vec4, glm::dvec4(e.sphere.center, e.sphere.radius)});
    values_.push_back({element_offset + 32 * std::uint32_t(i) + 16, FieldType::Vec4,
                       glm::dvec4(group_and_row[i].first, group_and_row[i].second, double(e.op), e.k)});
  }
  lay_out_groups(fold.groups, fold.name + "_group");
  // The grid, in the block's last array (add_fold_lists), its size following the values: the
  // cells, two to a texel (first word, count), then the lists. A cell a render kernel skips
  // (FoldGrid::skipped) holds its bound instead: its low's bits and its layers, flagged by the
  // count's top bit.
  const std::size_t cells = grid.first.size();
  const std::size_t lists_at = fold_lists_.size() + (2 * cells + 3) / 4 * 4;
  fold.cells = field(fold.name + "_cells", FieldType::UInt, glm::dvec4(double(fold_lists_.size()), 0, 0, 0));
  fold.lists = field(fold.name + "_lists", FieldType::UInt, glm::dvec4(double(lists_at), 0, 0, 0));
  for (std::size_t c = 0; c < cells; ++c) {
    if (!probe && grid.skipped(c)) {
      std::uint32_t bits;
      std::memcpy(&bits, &grid.low[c], sizeof bits);
      fold_lists_.push_back(bits);
      fold_lists_.push_back(kSkippedCell | std::min<std::uint32_t>(grid.layers[c], 0xffff));
    } else {
      fold_lists_.push_back(grid.first[c]);
      fold_lists_.push_back(grid.count[c]);
    }
  }
  fold_lists_.resize(lists_at, 0);
  fold_lists_.insert(fold_lists_.end(), grid.lists.begin(), grid.lists.end());
  fold.resolution = field(fold.name + "_resolution", double(grid.resolution));
  fold.origin = field(fold.name + "_origin", box.min);
  fold.inverse_cell = field(fold.name + "_inverse_cell", 1.0 / grid.cell_size());
  if (!probe) fold.cell = field(fold.name + "_cell", grid.cell_size());
  fold.box_center = field(fold.name + "_box_center", raw.center());
  fold.box_half = field(fold.name + "_box_half", raw.half_size());
  fold.reach = field(fold.name + "_reach", reach);
  use_template("fold.glsl");
  const std::string call = fold.name + "(p" + std::to_string(point) + ")";
  data_fold_of_[top] = int(data_folds_.size());
  data_folds_.push_back(std::move(fold));
  return emit_distance(call, top);
}

void GraphFlattener::add_fold_lists() {
  if (data_folds_.empty()) return;
  const std::uint32_t offset = layout_.add_runtime_vec4_array("fold_lists", std::uint32_t(std::max<std::size_t>(1, (fold_lists_.size() + 3) / 4)));
  fold_lists_texel_ = offset / 16;
  words_.emplace_back(offset, std::move(fold_lists_));
  fold_lists_.clear();
}

void GraphFlattener::write_data_folds(CodeWriter& w) const {
  for (const DataFold& f : data_folds_) {
    w.line("// " + std::to_string(f.elements) + " elements evaluated from the block, each cell of a grid");
    w.line("// listing those that can change the value in it (core/src/fold_pruning.h).");
    if (!f.spheres) {
    w.line("float " + f.name + "_element(int e, vec3 p" + std::to_string(kFoldPoint) + ") {");
    w.line("    vec4 id = " + texel_fetch(f.element_texel, "2 * e + 1") + ";");
    w.line("    int row = int(id.y);");
    w.line("    switch (int(id.x)) {");
    for (std::size_t gi = 0; gi < f.groups.size(); ++gi) {
      const InstanceGroup& g = f.groups[gi];
      w.line("    case " + std::to_string(gi) + ": {");
      for (const Statement& st : g.statements) {
        const std::string text = instance_code(st.text, g.texel, g.stride, g.types);
        if (st.node < 0) {
          w.line("        " + text);
        } else {
          const Node& n = scene_.nodes[std::size_t(st.node)];
          w.node_line("        " + text + "  // " + n.type + " '" + comment_text(n.name) + "'", scene_.source_file, n.line, n.name);
        }
      }
      w.line("        return " + g.distance + ";");
      w.line("    }");
    }
    w.line("    }");
    w.line("    return INFINITY;");
    w.line("}");
    }
    const bool probe = options_.kind == KernelKind::Probe;
    w.line("float " + f.name + "(vec3 p) {");
    w.line("    vec3 cell = (p - " + f.origin + ") * " + f.inverse_cell + ";");
    w.line("    uint first = 0u;");
    w.line("    uint count = " + std::to_string(f.elements) + "u;");
    // Only the probe kernel evaluates every element (outside the grid); a render kernel's point
    // there has returned already.
    if (probe) w.line("    bool listed = false;");
    w.line("    if (all(greaterThanEqual(cell, vec3(0.0))) && all(lessThan(cell, vec3(" + f.resolution + ")))) {");
    w.line("        int r = int(" + f.resolution + ");");
    w.line("        ivec3 c = min(ivec3(cell), ivec3(r - 1));");
    w.line("        int index = (c.z * r + c.y) * r + c.x;");
    w.line("        uvec4 t = " + texel_words(std::to_string(fold_lists_texel_) + " + int(" + f.cells + " >> 2u) + (index >> 1)") + ";");
    w.line("        bool odd = (index & 1) != 0;");
    w.line("        first = odd ? t.z : t.x;");
    w.line("        count = odd ? t.w : t.y;");
    if (!probe) {
      // A cell with no surface (FoldGrid::skipped): p is at least its bound from the surface,
      // the cell's low plus the way out of the cell, or the way out of the clear cells around.
      w.line("        if (count >= " + std::to_string(kSkippedCell) + "u) {");
      w.line("            vec3 inside = cell - vec3(c);");
      w.line("            vec3 out_of_cell = min(inside, 1.0 - inside) * " + f.cell + ";");
      w.line("            vec3 out_of_clear = out_of_cell + float(count & 65535u) * " + f.cell + ";");
      w.line("            return max(uintBitsToFloat(first) + min(out_of_cell.x, min(out_of_cell.y, out_of_cell.z)),");
      w.line("                       min(out_of_clear.x, min(out_of_clear.y, out_of_clear.z)));");
      w.line("        }");
    }
    w.line("        first += " + f.lists + ";");
    if (probe) w.line("        listed = true;");
    if (!probe) {
      // Outside the grid the fold is at least its elements' box's distance less its reach, and
      // that is more than the grid's margin: a step there is safe and meets nothing. (The probe
      // kernel, the CPU's twin, evaluates every element instead.)
      w.line("    } else {");
      w.line("        vec3 q = abs(p - " + f.box_center + ") - " + f.box_half + ";");
      w.line("        return max(q.x, max(q.y, q.z)) - " + f.reach + ";");
    }
    w.line("    }");
    w.line("    float acc = INFINITY;");
    // Four elements an iteration, their indices one texel. lavapipe runs every element of an
    // iteration, masked, whichever lanes need it: with eight an iteration a list of three cost
    // eight, and the molecules' samples 13% more (docs/PERFORMANCE.md). It ends an invocation's
    // loops after 65,535 iterations in all (docs/RENDERING.md, "lavapipe's loop limit"), which
    // four an iteration reaches with lists of thousands. A union step whose element's sphere is
    // k above the value so far is a no-op, skipped before the element is evaluated.
    const std::string op = f.uniform_op >= 0 ? std::to_string(f.uniform_op) + ".0" : "step.z";
    const std::string k = f.uniform_op >= 0 ? f.k : "step.w";
    const std::string lists = std::to_string(fold_lists_texel_);
    constexpr std::size_t unroll = 4;
    w.line("    for (uint i = 0u; i < count; i += " + std::to_string(unroll) + "u) {");
    const std::string listed = probe ? "listed" : "true";
    w.line("        uvec4 w0 = " + listed + " ? " + texel_words(lists + " + int((first + i) >> 2u)") + " : uvec4(0u);");
    for (std::size_t j = 0; j < unroll; ++j) {
      const std::string at = "i + " + std::to_string(j) + "u";
      w.line("        if (" + at + " < count) {");
      const std::string word = "w0[" + std::to_string(j) + "]";
      w.line(probe ? "            int e = listed ? int(" + word + ") : int(" + at + ");" : "            int e = int(" + word + ");");
      w.line("            vec4 sphere = " + texel_fetch(f.element_texel, "2 * e") + ";");
      if (f.uniform_op < 0) w.line("            vec4 step = " + texel_fetch(f.element_texel, "2 * e + 1") + ";");
      if (f.spheres) {
        w.line("            float d = length(p - sphere.xyz) - sphere.w;");
        w.line(j == 0 ? "            acc = i == 0u ? d : fold_step(acc, d, " + op + ", " + k + ");"
                      : "            acc = fold_step(acc, d, " + op + ", " + k + ");");
      } else {
        const std::string eval = f.name + "_element(e, p)";
        if (j == 0) {
          w.line("            if (i == 0u) {");
          w.line("                acc = " + eval + ";");
          w.line("            } else if (" + op + " != 0.0 || length(p - sphere.xyz) - sphere.w < acc + " + k + ") {");
        } else {
          w.line("            if (" + op + " != 0.0 || length(p - sphere.xyz) - sphere.w < acc + " + k + ") {");
        }
        w.line("                acc = fold_step(acc, " + eval + ", " + op + ", " + k + ");");
        w.line("            }");
      }
      w.line("        }");
    }
    w.line("    }");
    w.line("    return acc;");
    w.line("}");
  }
}

}  // namespace procsdf
