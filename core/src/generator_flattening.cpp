// See generator_flattening.h.
#include "generator_flattening.h"

#include <algorithm>

namespace procsdf {

void GraphFlattener::use_template(const std::string& name) {
  if (std::find(templates_.begin(), templates_.end(), name) == templates_.end())
    templates_.push_back(name);
}

// A node type's GLSL: a template by name for built-in rows, the user's file for custom ones.
void GraphFlattener::use_code_of(const NodeType& type, const Node& node) {
  if (type.custom) use_custom(*type.custom, node.name);
  else use_template(type.glsl_template);
}

void GraphFlattener::use_custom(const CustomGlsl& code, const std::string& user) {
  for (CustomUse& u : custom_uses_)
    if (u.code == &code) {
      if (std::find(u.users.begin(), u.users.end(), user) == u.users.end()) u.users.push_back(user);
      return;
    }
  custom_uses_.push_back({&code, {user}});
}

// A custom function's distance divided by its declared Lipschitz bound L: the result is a bound
// of slope 1, so the tracer's steps never pass through the surface.
std::string GraphFlattener::lipschitz_scaled(const NodeType& type, const std::string& expression) const {
  if (!type.custom || type.lipschitz == 1.0) return expression;
  return expression + " * " + float_literal(1.0 / type.lipschitz);
}

// Returns the GLSL variable holding the distance of `node` evaluated at point variable `point`.
std::string GraphFlattener::eval(int node_index, int point) {
  const auto key = std::make_pair(node_index, point);
  if (auto it = memo_.find(key); it != memo_.end()) return it->second;
  const Node& node = scene_.nodes[std::size_t(node_index)];
  const NodeType& type = *types_.find_node_type(node.type);
  std::string result;
  switch (type.category) {
    case NodeCategory::Object:
      result = eval(index_of(node.inputs[0]), point);
      break;
    case NodeCategory::Primitive: {
      use_code_of(type, node);
      const std::string call = type.glsl_function + "(p" + std::to_string(point) +
                               argument_list(type.params, node_params(node_index)) + ")";
      result = emit_distance(lipschitz_scaled(type, call), node_index);
      break;
    }
    case NodeCategory::Operation: {
      if (is_fold_link(&type, node)) {
        result = eval_fold(node_index, point);
        break;
      }
      use_code_of(type, node);
      std::vector<std::string> inputs;
      for (const std::string& in : node.inputs) inputs.push_back(eval(index_of(in), point));
      const std::string params = argument_list(type.params, node_params(node_index));
      std::string acc = inputs[0];
      if (type.custom) {
        // A custom operation takes all of its pins at once, in pin order.
        for (std::size_t i = 1; i < inputs.size(); ++i) acc += ", " + inputs[i];
        acc = lipschitz_scaled(type, type.glsl_function + "(" + acc + params + ")");
      } else {
        // n-ary built-in operations fold left, exactly as the CPU evaluator does, one statement
        // a step: one nested call per input would pass the depth glslang's parser takes
        // ("memory exhausted" at 10,000) for a union of many inputs.
        if (inputs.size() == 1) acc = type.glsl_function + "(" + acc + params + ")";
        for (std::size_t i = 1; i < inputs.size(); ++i) {
          if (i > 1) acc = emit_distance(acc, node_index);
          acc = type.glsl_function + "(" + acc + ", " + inputs[i] + params + ")";
        }
      }
      result = emit_distance(acc, node_index);
      break;
    }
    case NodeCategory::Transform:
      result = type.is_similarity() ? eval_transform_chain(node_index, point)
                                    : eval_custom_transform(node_index, point);
      break;
  }
  memo_[key] = result;
  return result;
}

// A chain of fold links (graph_folds.h) in a loop, from the innermost out, each link's steps one
// statement each, exactly as one node's: the same statements, names and fields in the same order
// as evaluating each link's first input first. A link already evaluated at this point ends it.
std::string GraphFlattener::eval_fold(int top, int point) {
  if (std::string d = eval_data_fold(top, point); !d.empty()) return d;
  const FoldChain chain = fold_chain_below(top, [&](int i) { return memo_.count({i, point}) > 0; });
  for (std::size_t c = chain.links.size(); c-- > 0;) {
    const Node& node = scene_.nodes[std::size_t(chain.links[c])];
    use_code_of(*types_.find_node_type(node.type), node);
  }
  std::string acc = eval(chain.first, point);
  for (int link : chain.links) {
    const Node& node = scene_.nodes[std::size_t(link)];
    const NodeType& type = *types_.find_node_type(node.type);
    std::vector<std::string> inputs{acc};
    for (std::size_t i = 1; i < node.inputs.size(); ++i) inputs.push_back(eval(index_of(node.inputs[i]), point));
    const std::string params = argument_list(type.params, node_params(link));
    // One statement a step: one nested call per input would pass the depth glslang's parser
    // takes ("memory exhausted" at 10,000) for a union of many inputs.
    acc = inputs[0];
    for (std::size_t i = 1; i < inputs.size(); ++i) {
      if (i > 1) acc = emit_distance(acc, link);
      acc = type.glsl_function + "(" + acc + ", " + inputs[i] + params + ")";
    }
    acc = emit_distance(acc, link);
    memo_[{link, point}] = acc;
  }
  return acc;
}

std::pair<int, int> GraphFlattener::add_instance(std::vector<InstanceGroup>& groups, int node_index, int point) {
  std::vector<Statement> saved_statements = std::move(statements_);
  auto saved_memo = std::move(memo_);
  auto saved_params = std::move(node_params_);
  auto saved_chains = std::move(chain_fields_);
  const int saved_value = next_value_, saved_point = next_point_;
  statements_.clear();
  memo_.clear();
  node_params_.clear();
  chain_fields_.clear();
  std::vector<InstanceValue> values;
  instance_ = &values;
  next_value_ = 0;
  next_point_ = point + 1;
  const std::string d = eval(node_index, point);
  instance_ = nullptr;
  std::string signature = d;
  for (const Statement& st : statements_) signature += "\n" + st.text;
  for (const InstanceValue& v : values) signature += " " + std::to_string(int(v.type));
  auto g = std::find_if(groups.begin(), groups.end(), [&](const InstanceGroup& ig) { return ig.signature == signature; });
  if (g == groups.end()) {
    InstanceGroup group;
    group.signature = signature;
    group.statements = std::move(statements_);
    group.distance = d;
    group.stride = values.size();
    for (const InstanceValue& v : values) group.types.push_back(v.type);
    groups.push_back(std::move(group));
    g = groups.end() - 1;
  }
  const std::pair<int, int> at{int(g - groups.begin()), int(g->rows.size())};
  g->rows.push_back(std::move(values));
  statements_ = std::move(saved_statements);
  memo_ = std::move(saved_memo);
  node_params_ = std::move(saved_params);
  chain_fields_ = std::move(saved_chains);
  next_value_ = saved_value;
  next_point_ = saved_point;
  return at;
}

void GraphFlattener::lay_out_groups(std::vector<InstanceGroup>& groups, const std::string& prefix) {
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    InstanceGroup& g = groups[gi];
    const std::uint32_t count = std::uint32_t(std::max<std::size_t>(1, g.rows.size() * g.stride));
    const std::uint32_t offset = layout_.add_vec4_array(prefix + std::to_string(gi), count);
    g.texel = offset / 16;
    for (std::size_t r = 0; r < g.rows.size(); ++r)
      for (std::size_t j = 0; j < g.stride; ++j)
        values_.push_back({offset + 16 * std::uint32_t(r * g.stride + j), FieldType::Vec4, g.rows[r][j].value});
    g.rows.clear();
  }
}

// A custom transform is its own statement: the point its input is evaluated at. It is not a
// similarity, so it never joins a chain; its Lipschitz bound scales the input's distance.
std::string GraphFlattener::eval_custom_transform(int node_index, int point) {
  const Node& node = scene_.nodes[std::size_t(node_index)];
  const NodeType& type = *types_.find_node_type(node.type);
  use_code_of(type, node);
  const int local_point = next_point_++;
  statements_.push_back({"vec3 p" + std::to_string(local_point) + " = " + type.glsl_function + "(p" +
                             std::to_string(point) + argument_list(type.params, node_params(node_index)) + ");",
                         node_index});
  const std::string inner = eval(index_of(node.inputs[0]), local_point);
  return emit_distance(lipschitz_scaled(type, inner), node_index);
}

// A chain of transforms from `top` down to the first node that is not a transform becomes one
// similarity, multiplied out here in double: one matrix in the block, one call in the shader.
// A chain of translations alone (known by the nodes' types, so no value edit changes it) is
// one vector added to the point, and its distance needs no scale: three values to read rather
// than thirteen, and three additions rather than a matrix.
std::string GraphFlattener::eval_transform_chain(int top, int point) {
  // At the top of the graph the chain reads the frame-relative point: world = p0 + origin.
  const bool from_frame = point == kWorldPoint;
  const TransformChain chain = transform_chain(top, from_frame);
  if (!chain.translations) use_template("nodes/similarity.glsl");
  const int cursor = chain.bottom;
  const bool translations = chain.translations;
  auto fields = chain_fields_.find({top, from_frame});
  if (fields == chain_fields_.end()) {
    const Similarity& to_local = chain.to_local;
    const std::string prefix = "t" + std::to_string(chain_fields_.size());
    std::array<std::string, 4> f;
    if (translations) {
      f[0] = field(prefix + "_shift", to_local.translation);
    } else {
      const std::array<glm::dvec4, 3> rows = chain.rows();
      for (std::size_t r = 0; r < 3; ++r)
        f[r] = field(prefix + "_row" + std::to_string(r), FieldType::Vec4, rows[r]);
      f[3] = field(prefix + "_scale", chain.scale);
    }
    fields = chain_fields_.emplace(std::make_pair(top, from_frame), f).first;
  }
  const auto& [row0, row1, row2, scale] = fields->second;
  const int local_point = next_point_++;
  const std::string from = "p" + std::to_string(from_frame ? 0 : point);
  if (translations) {
    statements_.push_back({"vec3 p" + std::to_string(local_point) + " = " + from + " + " + row0 + ";", top});
    return eval(cursor, local_point);
  }
  statements_.push_back({"vec3 p" + std::to_string(local_point) + " = apply_similarity(" + from + ", " + row0 +
                             ", " + row1 + ", " + row2 + ");",
                         top});
  const std::string inner = eval(cursor, local_point);
  return emit_distance(scale + " * " + inner, top);
}

// The block fields of a node's parameters, created on first use: a node evaluated at several
// points reads the same fields.
const std::vector<std::string>& GraphFlattener::node_params(int node_index) {
  auto it = node_params_.find(node_index);
  if (it != node_params_.end()) return it->second;
  const Node& node = scene_.nodes[std::size_t(node_index)];
  const NodeType& type = *types_.find_node_type(node.type);
  const std::string prefix = "n" + std::to_string(node_params_.size());
  std::vector<std::string> params;
  for (std::size_t i = 0; i < type.params.size(); ++i)
    params.push_back(param_expression(prefix, type.params[i], node.params[i]));
  return node_params_[node_index] = std::move(params);
}

std::string GraphFlattener::emit_distance(const std::string& expression, int node_index) {
  const std::string var = "d" + std::to_string(next_value_++);
  statements_.push_back({"float " + var + " = " + expression + ";", node_index});
  return var;
}

}  // namespace procsdf
