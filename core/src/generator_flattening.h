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
  const std::vector<std::string>& node_params(int node_index);
  std::string emit_distance(const std::string& expression, int node_index);
};

}  // namespace procsdf
