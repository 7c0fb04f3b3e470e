// The graph flattened into straight-line GLSL for the scene's own kernel: each (node, point) pair
// evaluated once, one statement a value; chains of built-in transforms composed on the CPU into
// one matrix (or one shift); n-ary operations folded left as the CPU evaluator folds them; the
// templates and custom files the nodes need, listed once each.
#pragma once

#include <map>
#include <utility>

#include "generator_base.h"

namespace procsdf {

class GraphFlattener : public GeneratorBase {
 public:
  using GeneratorBase::GeneratorBase;

 protected:
  // A user's GLSL file and the nodes and materials whose type it defines.
  struct CustomUse {
    const CustomGlsl* code;
    std::vector<std::string> users;
  };

  // The GLSL variable holding the distance of `node_index` at point variable p<point>, after the
  // statements that compute it (statements_).
  std::string eval(int node_index, int point);

  void use_template(const std::string& name);
  void use_custom(const CustomGlsl& code, const std::string& user);

  // scene_map's argument p0 is relative to frame_origin; p1 is the world point, for the nodes at
  // the top of the graph that are not transform chains (which read p0 directly, see
  // eval_transform_chain). An unused p1 costs nothing: the compiler drops it.
  static constexpr int kWorldPoint = 1;

  // Nodes of equal structure (a thousand translated copies of one shape, say) share one piece of
  // code that reads its values from row `row` of its group's array in the block: the hierarchy's
  // objects, and a data fold's elements. Code size then grows with the structures, not with the
  // nodes, and so does lavapipe's compile time.
  struct InstanceGroup {
    std::string signature;  // the code with placeholders, and the value types
    std::vector<Statement> statements;
    std::string distance;
    std::size_t stride = 0;  // values per node
    std::vector<FieldType> types;
    std::uint32_t texel = 0;  // the first texel of its array in the block
    std::vector<std::vector<InstanceValue>> rows;  // until laid out
  };
  // Node `node_index` evaluated at p<point> as an instance, its names restarting (each case is
  // its own scope, so equal structures read alike), put in its group of `groups`: returns the
  // group and the row. What the flattening held before is as it was after.
  std::pair<int, int> add_instance(std::vector<InstanceGroup>& groups, int node_index, int point);
  // Each group's rows as a block array named <prefix><group>.
  void lay_out_groups(std::vector<InstanceGroup>& groups, const std::string& prefix);

  // A large fold evaluated from the parameter block over a pruned grid (generator_folds.cpp):
  // its elements' code grouped by structure, and its block arrays.
  struct DataFold {
    std::string name;  // "fold0", ...
    std::vector<InstanceGroup> groups;
    std::size_t elements = 0;
    std::uint32_t element_texel = 0;
    // Block fields: the grid's cells per axis, frame and words in the last array; the fold's box.
    std::string resolution, origin, inverse_cell, cell, cells, lists, box_center, box_half, reach;
    bool spheres = false;  // every element a sphere under built-in transforms: no code of its own
    int uniform_op = -1;   // one n-ary node: its FoldOp, and k its blend (else per element)
    std::string k;
  };
  // Elements of a fold from which it is evaluated from the block (measured: docs/PERFORMANCE.md).
  static constexpr std::size_t kDataFoldMinElements = 32;
  // A fold's element functions take their point as p<kFoldPoint>.
  static constexpr int kFoldPoint = kWorldPoint + 1;

  // The data fold of chain `top` at `point`, or "" where it stays code (too few elements, an
  // element without bounds, a context that needs its exact value far from it; see the .cpp).
  std::string eval_data_fold(int top, int point);
  // The folds' functions, after the templates and before the scene's function.
  void write_data_folds(CodeWriter& w) const;
  // The folds' lists, the block's last array: call once every other field is laid out.
  void add_fold_lists();
  // An instanced code's value placeholders (@j@) read from row `row` of its array.
  static std::string instance_code(const std::string& text, std::uint32_t texel, std::size_t stride,
                                   const std::vector<FieldType>& types);

  std::vector<DataFold> data_folds_;
  std::map<int, int> data_fold_of_;  // a fold's top node: its index in data_folds_, or -1: code
  std::vector<std::uint32_t> fold_lists_;
  std::uint32_t fold_lists_texel_ = 0;
  std::vector<char> exact_far_;  // per node: a use of it needs its exact value far from its surface

  std::vector<Statement> statements_;
  std::vector<std::string> templates_;
  std::vector<CustomUse> custom_uses_;
  // What one block of statements shares: a value computed in one `if` block is not seen after
  // it, and an instanced object's names and fields are its own (see flatten_objects).
  std::map<std::pair<int, int>, std::string> memo_;
  std::map<int, std::vector<std::string>> node_params_;
  std::map<std::pair<int, bool>, std::array<std::string, 4>> chain_fields_;
  int next_value_ = 0;
  int next_point_ = kWorldPoint + 1;

 private:
  void use_code_of(const NodeType& type, const Node& node);
  std::string lipschitz_scaled(const NodeType& type, const std::string& expression) const;
  std::string eval_custom_transform(int node_index, int point);
  std::string eval_transform_chain(int top, int point);
  std::string eval_fold(int top, int point);
  const std::vector<std::string>& node_params(int node_index);
  std::string emit_distance(const std::string& expression, int node_index);
};

}  // namespace procsdf
