// See generator.h. The steps: flatten the graph into statements (memoised per node and point),
// lay out the parameter block, then write the shader: interface, parameter block, the templates
// the scene uses, the scene's own functions (accessors, scene_map, scatter_material), the kernel.
#include "procsdf/generator.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "code_writer.h"
#include "procsdf/bounds.h"
#include "procsdf/glsl_templates.h"

namespace procsdf {
namespace {

constexpr const char* kGeneratedName = "generated";

std::string identifier_part(const std::string& name) {
  std::string out;
  for (char c : name) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  return out;
}

// Parameter values waiting for the layout to be complete.
struct PendingValue {
  std::uint32_t offset;
  FieldType type;
  glm::dvec4 value;
};

struct Statement {
  std::string text;
  int node = -1;  // scene node index, or -1
};

class Generator {
 public:
  Generator(const Scene& scene, const GeneratorOptions& options)
      : scene_(scene), types_(scene.registry()), options_(options) {
    // Names to indices once: Scene::node_index scans, which made 100,000 nodes quadratic.
    for (std::size_t i = 0; i < scene.nodes.size(); ++i) node_indices_.emplace(scene.nodes[i].name, int(i));
    for (std::size_t i = 0; i < scene.materials.size(); ++i) material_indices_.emplace(scene.materials[i].name, int(i));
  }

  Result<CompiledScene> run() {
    add_frame_fields();
    if (options_.generic) return run_generic();
    flatten_objects();
    if (!errors_.empty()) return errors_;
    if (options_.kind != KernelKind::Probe) add_material_fields();
    if (!errors_.empty()) return errors_;
    return write();
  }

 private:
  int index_of(const std::string& name) const {
    const auto it = node_indices_.find(name);
    return it == node_indices_.end() ? -1 : it->second;
  }
  const Node* node_named(const std::string& name) const {
    const int i = index_of(name);
    return i < 0 ? nullptr : &scene_.nodes[std::size_t(i)];
  }

  // ---- parameter block ----
  // A value of the block, and the expression the code reads it by: the private copy g_<name>,
  // which scene_load_params fills once per invocation from the block's texel view (see write,
  // and interface.glsl). A private copy is a register: reading the block where the values are
  // used, at every step of the march, made taj17 3x slower and grid_ten 4x on lavapipe, which
  // reads memory lane by lane. Arrays (the hierarchy, instanced objects) are read where used, by
  // index (texel_fetch).
  std::string field(const std::string& name, FieldType type, glm::dvec4 value) {
    if (instance_) {
      // An instanced object's values go to its row of its group's array (see flatten_objects);
      // the code names them by position, so equal structures give equal code.
      const std::size_t j = instance_->size();
      instance_->push_back({type, value});
      return "@" + std::to_string(j) + "@";
    }
    const std::uint32_t offset = layout_.add(name, type);
    values_.push_back({offset, type, value});
    return "g_" + name;
  }
  std::string field(const std::string& name, const glm::dvec3& v) {
    return field(name, FieldType::Vec3, glm::dvec4(v, 0));
  }
  std::string field(const std::string& name, double v) {
    return field(name, FieldType::Float, glm::dvec4(v, 0, 0, 0));
  }

  void add_frame_fields() {
    const Camera& c = scene_.camera;
    const glm::dvec3 to_target = c.target - c.position;
    const glm::dvec3 forward = glm::normalize(to_target);
    const glm::dvec3 right = glm::normalize(glm::cross(forward, c.up));
    const glm::dvec3 up = glm::cross(right, forward);
    const double distance = glm::length(to_target);
    // Rendering works in camera-relative coordinates: the kernels' points are offsets from
    // frame_origin, and every transform chain at the top of the graph has that offset folded into
    // its matrix here in double. A scene far from the world's origin therefore keeps float
    // precision where its camera looks (the probe and material-test kernels work in world space).
    frame_origin_ = options_.kind == KernelKind::Render ? c.position : glm::dvec3(0);
    field("frame_origin", frame_origin_);
    field("camera_position", c.position - frame_origin_);
    field("camera_forward", forward);
    field("camera_right", right);
    field("camera_up", up);
    field("camera_tan_half_fov", std::tan(c.fov_y * 0.5 * 3.14159265358979323846 / 180.0));
    field("camera_aperture", c.aperture);
    field("camera_focus_distance", c.focus_distance > 0 ? c.focus_distance : distance);
    const World& w = scene_.world;
    field("sky_top", w.sky_top * w.sky_strength);
    field("sky_bottom", w.sky_bottom * w.sky_strength);
    const RenderSettings& r = scene_.render;
    field("max_bounces", FieldType::Int, glm::dvec4(r.max_bounces, 0, 0, 0));
    field("max_steps", FieldType::Int, glm::dvec4(r.max_steps, 0, 0, 0));
    field("max_distance", r.max_distance);
    field("seed", FieldType::UInt, glm::dvec4(r.seed, 0, 0, 0));
    // The hit threshold near the camera scales with the scene's size (camera to target), so a
    // scene scaled with its camera renders the same.
    field("min_hit_distance", 1e-5 * distance);
    field("relaxation", r.relaxation);
    field("footprint_scale", r.footprint_threshold ? 1.0 : 0.0);
    field("adaptive_threshold", r.adaptive_threshold);
    field("adaptive_min_samples", double(r.adaptive_min_samples));
    field("russian_roulette", FieldType::Int, glm::dvec4(r.russian_roulette ? 1 : 0, 0, 0, 0));
    field("next_event_estimation", FieldType::Int, glm::dvec4(r.next_event_estimation ? 1 : 0, 0, 0, 0));
    auto debug_color = [&](const char* name, const std::optional<glm::dvec3>& c) {
      field(name, FieldType::Vec4, c ? glm::dvec4(*c, 1) : glm::dvec4(0));
    };
    debug_color("debug_bounces_color", r.debug_bounces_color);
    debug_color("debug_distance_color", r.debug_distance_color);
    debug_color("debug_steps_color", r.debug_steps_color);
  }

  // ---- flattening ----
  void use_template(const std::string& name) {
    if (std::find(templates_.begin(), templates_.end(), name) == templates_.end())
      templates_.push_back(name);
  }

  std::string param_expression(const std::string& prefix, const ParamSpec& spec, const ParamValue& v) {
    const std::string name = prefix + "_" + identifier_part(spec.name);
    return spec.kind == ParamKind::Vec3 ? field(name, v.v) : field(name, v.v.x);
  }

  // A node type's GLSL: a template by name for built-in rows, the user's file for custom ones.
  void use_code_of(const NodeType& type, const Node& node) {
    if (type.custom) use_custom(*type.custom, node.name);
    else use_template(type.glsl_template);
  }

  void use_custom(const CustomGlsl& code, const std::string& user) {
    for (CustomUse& u : custom_uses_)
      if (u.code == &code) {
        if (std::find(u.users.begin(), u.users.end(), user) == u.users.end()) u.users.push_back(user);
        return;
      }
    custom_uses_.push_back({&code, {user}});
  }

  // A custom function's distance divided by its declared Lipschitz bound L: the result is a
  // bound of slope 1, so the tracer's steps never pass through the surface.
  std::string lipschitz_scaled(const NodeType& type, const std::string& expression) const {
    if (!type.custom || type.lipschitz == 1.0) return expression;
    return expression + " * " + float_literal(1.0 / type.lipschitz);
  }

  // Returns the GLSL variable holding the distance of `node` evaluated at point variable `point`.
  std::string eval(int node_index, int point) {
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

  // A custom transform is its own statement: the point its input is evaluated at. It is not a
  // similarity, so it never joins a chain; its Lipschitz bound scales the input's distance.
  std::string eval_custom_transform(int node_index, int point) {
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

  // The chain of built-in transforms from `top` down: the node under it, whether it is
  // translations alone (known by the nodes' types, so no value edit changes it), the map from the
  // top's space (the frame's, with its origin folded in, when `from_frame`) to the bottom's, and
  // the chain's scale, by which the bottom's distance returns to the top's space.
  struct TransformChain {
    int bottom = -1;
    bool translations = true;
    Similarity to_local;
    double scale = 1;
    // to_local as the three rows of a 3x4 matrix, as apply_similarity takes it.
    std::array<glm::dvec4, 3> rows() const {
      const glm::dmat3 m = to_local.scale * to_local.rotation;
      std::array<glm::dvec4, 3> out;
      for (int r = 0; r < 3; ++r) out[std::size_t(r)] = glm::dvec4(m[0][r], m[1][r], m[2][r], to_local.translation[r]);
      return out;
    }
  };
  TransformChain transform_chain(int top, bool from_frame) {
    TransformChain out;
    Similarity motion;  // maps the bottom shape's space to the top's
    std::vector<int> chain;
    int cursor = top;
    while (true) {
      const Node& n = scene_.nodes[std::size_t(cursor)];
      const NodeType& t = *types_.find_node_type(n.type);
      if (!t.is_similarity()) break;
      chain.push_back(cursor);
      out.translations = out.translations && t.transform_kind == TransformKind::Translation;
      cursor = index_of(n.inputs[0]);
    }
    out.bottom = cursor;
    // The innermost transform moves the shape first; each one above applies after it.
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const Node& n = scene_.nodes[std::size_t(*it)];
      motion = motion.then(types_.find_node_type(n.type)->cpu_transform(n.params));
    }
    // Float holds the composed matrix only within a range of scales (each scale node alone may be
    // 1e-6 to 1e6, but seven in a row overflow it).
    if (!(motion.scale >= kMinChainScale && motion.scale <= kMaxChainScale)) {
      const Node& n = scene_.nodes[std::size_t(top)];
      char text[160];
      std::snprintf(text, sizeof text, "the transforms from here down compose to a scale of %g; expected between %g and %g",
                    motion.scale, kMinChainScale, kMaxChainScale);
      errors_.push_back(make_error(text, scene_.source_file, n.line, n.name));
    }
    out.to_local = motion.inverse();
    if (from_frame) out.to_local.translation += out.to_local.scale * (out.to_local.rotation * frame_origin_);
    out.scale = motion.scale;
    return out;
  }

  // A chain of transforms from `top` down to the first node that is not a transform becomes one
  // similarity, multiplied out here in double: one matrix in the block, one call in the shader.
  // A chain of translations alone (known by the nodes' types, so no value edit changes it) is
  // one vector added to the point, and its distance needs no scale: three values to read rather
  // than thirteen, and three additions rather than a matrix.
  std::string eval_transform_chain(int top, int point) {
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
  const std::vector<std::string>& node_params(int node_index) {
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

  std::string emit_distance(const std::string& expression, int node_index) {
    const std::string var = "d" + std::to_string(next_value_++);
    statements_.push_back({"float " + var + " = " + expression + ";", node_index});
    return var;
  }

  // scene_map's argument p0 is relative to frame_origin; p1 is the world point, for the nodes at
  // the top of the graph that are not transform chains (which read p0 directly, see
  // eval_transform_chain). An unused p1 costs nothing: the compiler drops it.
  static constexpr int kWorldPoint = 1;
  static constexpr double kMinChainScale = 1e-12, kMaxChainScale = 1e12;

  // Objects without bounds (planes, custom nodes without a bounding annotation) are evaluated
  // at every point. With culling on (render kernels only: the probe kernel is the CPU's exact
  // twin), a bounded object is evaluated only where its bounding sphere is nearer than the
  // nearest distance found so far; skipping it cannot change the minimum. Up to
  // kBvhMinObjects objects that is an inline test per object: SIMD lanes (lavapipe's and a
  // GPU's) stay in step. From there on a bounding-volume hierarchy (bvh.glsl): each object is
  // one case of scene_object_distance, and a point visits only the subtrees that can be nearer,
  // so the cost grows with the objects near the point rather than with all of them.
  //
  // Without culling, as many objects are a plain loop over every object in order (the same
  // minimum the inline code gives), each object a case of scene_object_distance. Inlined, a
  // thousand objects are a thousand copies of their code, which lavapipe did not finish
  // compiling in 20 minutes; instanced, the loop compiles like one object.
  static constexpr std::size_t kBvhMinObjects = 64;
  static constexpr std::size_t kLoopUnrollMaxGroups = 4;
  static constexpr const char* kRayWindowSignature =
      "float scene_ray_window(vec3 origin, vec3 direction, float t_start, float t_end, float margin_min, float margin_slope)";

  void flatten_objects() {
    statements_.push_back({"vec3 p" + std::to_string(kWorldPoint) + " = p0 + g_frame_origin;", -1});
    const bool culled = options_.kind == KernelKind::Render && scene_.render.culling;
    std::vector<std::optional<Bounds>> bounds;
    if (culled) bounds = object_bounds(scene_);
    bounds.resize(scene_.objects.size());
    for (const std::string& name : scene_.objects)
      if (index_of(name) < 0) errors_.push_back(make_error("objects names an unknown node", scene_.source_file, 0, name));
    if (!errors_.empty()) return;
    // With culling, planes are met by intersection rather than marched (analytic_plane).
    std::vector<bool> is_plane(scene_.objects.size(), false);
    if (culled) {
      for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
        const std::optional<glm::dvec4> plane = analytic_plane(scene_.nodes[std::size_t(index_of(scene_.objects[i]))]);
        if (!plane) continue;
        is_plane[i] = true;
        use_template("bounds.glsl");
        planes_.push_back({int(i), field("plane" + std::to_string(planes_.size()), FieldType::Vec4, *plane)});
      }
    }
    std::vector<int> bounded;
    for (std::size_t i = 0; i < bounds.size(); ++i)
      if (bounds[i]) bounded.push_back(int(i));
    const bool use_bvh = bounded.size() >= kBvhMinObjects;
    object_loop_ = !culled && scene_.objects.size() >= kBvhMinObjects;
    hierarchy_ = use_bvh;
    // The objects that are cases of scene_object_distance: the hierarchy's, or the loop's.
    std::vector<int> instanced = use_bvh ? bounded : std::vector<int>();
    if (object_loop_) {
      instanced.resize(scene_.objects.size());
      std::iota(instanced.begin(), instanced.end(), 0);
    }
    // Unbounded objects first: a plane under the scene gives a tight distance to cull against
    // (when the plane is marched at all: see scene_field).
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < scene_.objects.size() && !object_loop_; ++i)
      if (!bounds[i] && is_plane[i]) order.push_back(i);
    for (std::size_t i = 0; i < scene_.objects.size() && !object_loop_; ++i)
      if (!bounds[i] && !is_plane[i]) order.push_back(i);
    for (std::size_t i = 0; i < scene_.objects.size(); ++i)
      if (bounds[i] && !use_bvh) order.push_back(i);
    int guards = 0;
    // With culling each object is a block of its own, entered when `only` (the object whose
    // normal is wanted, see sphere_trace) is it or none, and for a bounded one when its sphere is
    // nearer than the nearest distance so far; planes met by intersection only when asked.
    // Nothing computed inside a block is shared with what follows.
    for (std::size_t i : order) {
      const int index = index_of(scene_.objects[i]);
      std::vector<std::string> conditions;
      if (culled) conditions.push_back("(only < 0 || only == " + std::to_string(i) + ")");
      if (is_plane[i]) conditions.push_back("planes");
      if (bounds[i]) {
        // The sphere alone: a test that takes the box as well (the larger of the two lower
        // distances) cost more than it saved on every bench scene (docs/PERFORMANCE.md).
        const std::string sphere = sphere_field("object_sphere" + std::to_string(guards), bounds[i]->sphere);
        ++guards;
        conditions.push_back("length(p0 - " + sphere + ".xyz) - " + sphere + ".w < hit.distance");
      }
      if (!conditions.empty()) {
        std::string all;
        for (const std::string& c : conditions) all += (all.empty() ? "" : " && ") + c;
        statements_.push_back({"if (" + all + ") {", -1});
        memo_.clear();
      }
      const std::string d = eval(index, kWorldPoint);
      statements_.push_back({"if (" + d + " < hit.distance) { hit.distance = " + d +
                                 "; hit.object = " + std::to_string(i) + "; }",
                             index});
      if (!conditions.empty()) {
        memo_.clear();
        statements_.push_back({"}", -1});
      }
    }
    normal_of_hit_object_ = culled;
    if (!bounded.empty() && bounded.size() + planes_.size() == scene_.objects.size()) {
      Bounds all = *bounds[std::size_t(bounded[0])];
      for (int i : bounded) all = enclose(all, *bounds[std::size_t(i)]);
      scene_bounds_ = true;
      use_template("bounds.glsl");
      sphere_field("scene_sphere", all.sphere);
      const BoundingBox box = frame_box(all.box);
      field("scene_box_center", FieldType::Vec4, glm::dvec4(box.center(), 0));
      field("scene_box_half", FieldType::Vec4, glm::dvec4(box.half_size(), 0));
    }
    if (instanced.empty()) return;
    // Objects of equal structure (a thousand translated copies of one shape, say) share one case
    // of scene_object_distance: each object's values are one row of its group's array, and the
    // code reads them by the object's row. Code size then grows with the structures, not with
    // the objects, and so does lavapipe's compile time.
    std::vector<Statement> top = std::move(statements_);
    std::vector<InstanceValue> values;
    std::vector<std::pair<int, int>> group_and_row(scene_.objects.size(), {-1, -1});
    for (int i : instanced) {
      statements_.clear();
      memo_.clear();
      node_params_.clear();
      chain_fields_.clear();
      values.clear();
      instance_ = &values;
      // Names restart per object (each case is its own scope), so equal structures read alike.
      const int saved_value = next_value_, saved_point = next_point_;
      next_value_ = 0;
      next_point_ = kWorldPoint + 1;
      const std::string d = eval(index_of(scene_.objects[std::size_t(i)]), kWorldPoint);
      next_value_ = saved_value;
      next_point_ = saved_point;
      instance_ = nullptr;
      std::string signature = d;
      for (const Statement& st : statements_) signature += "\n" + st.text;
      for (const InstanceValue& v : values) signature += " " + std::to_string(int(v.type));
      auto g = std::find_if(object_groups_.begin(), object_groups_.end(),
                            [&](const ObjectGroup& og) { return og.signature == signature; });
      if (g == object_groups_.end()) {
        std::vector<FieldType> types;
        for (const InstanceValue& v : values) types.push_back(v.type);
        object_groups_.push_back({signature, std::move(statements_), d, values.size(), {}, types});
        g = object_groups_.end() - 1;
      }
      group_and_row[std::size_t(i)] = {int(g - object_groups_.begin()), int(g->rows.size())};
      g->rows.push_back(values);
    }
    statements_ = std::move(top);
    memo_.clear();
    node_params_.clear();
    chain_fields_.clear();
    for (std::size_t gi = 0; gi < object_groups_.size(); ++gi) {
      ObjectGroup& g = object_groups_[gi];
      const std::uint32_t count = std::uint32_t(std::max<std::size_t>(1, g.rows.size() * g.stride));
      const std::uint32_t offset = layout_.add_vec4_array("group" + std::to_string(gi), count);
      g.texel = offset / 16;
      for (std::size_t r = 0; r < g.rows.size(); ++r)
        for (std::size_t j = 0; j < g.stride; ++j)
          values_.push_back({offset + 16 * std::uint32_t(r * g.stride + j), FieldType::Vec4, g.rows[r][j].value});
      g.rows.clear();
    }
    const std::uint32_t ids = layout_.add_vec4_array("object_group", std::uint32_t(scene_.objects.size()));
    object_group_texel_ = ids / 16;
    for (std::size_t i = 0; i < scene_.objects.size(); ++i)
      values_.push_back({ids + 16 * std::uint32_t(i), FieldType::Vec4,
                         glm::dvec4(group_and_row[i].first, group_and_row[i].second, 0, 0)});
    if (use_bvh) add_bvh_fields(bounds, bounded);
  }

  // Element `index` (GLSL) of the block's vec4 array whose first texel is `texel`: arrays are read
  // through the block's texel view (param_texels, interface.glsl), by index.
  static std::string texel_fetch(std::uint32_t texel, const std::string& index) {
    return "uintBitsToFloat(" + texel_words(std::to_string(texel) + " + " + index) + ")";
  }
  // The four words of texel `index` (GLSL) of the block's texel view.
  static std::string texel_words(const std::string& index) { return "texelFetch(param_texels, " + index + ")"; }
  // A single value of the block, read through the texel view: its words of its texel.
  static std::string block_value(const ParamField& f) {
    const std::string words = texel_words(std::to_string(f.offset / 16));
    const char* xyzw = "xyzw";
    const std::uint32_t first = (f.offset % 16) / 4;
    switch (f.type) {
      case FieldType::Float: return "uintBitsToFloat(" + words + "." + xyzw[first] + ")";
      case FieldType::Int: return "int(" + words + "." + xyzw[first] + ")";
      case FieldType::UInt: return words + "." + xyzw[first];
      case FieldType::Vec3: return "uintBitsToFloat(" + words + ".xyz)";
      case FieldType::Vec4: return "uintBitsToFloat(" + words + ")";
    }
    return "";
  }

  // An instanced group's code with its value placeholders (@j@) read from row `row` of its array.
  static std::string instance_code(const std::string& text, std::uint32_t texel, std::size_t stride,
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

  // A bounding sphere as a block value: its centre relative to frame_origin, its radius with
  // room for float rounding of the centre and of the object's own evaluation.
  BoundingSphere frame_sphere(BoundingSphere s) const {
    s.center -= frame_origin_;
    s.radius = with_rounding_room(s.radius, s.center);
    return s;
  }
  // An extent (a radius, a box's half-size) about a frame-relative centre, grown by room for
  // float rounding of the centre and of the object's own evaluation.
  template <typename Extent>
  static Extent with_rounding_room(const Extent& extent, const glm::dvec3& center) {
    return extent * (1 + 1e-5) + Extent(1e-6 * glm::length(center));
  }
  std::string sphere_field(const std::string& name, const BoundingSphere& world) {
    const BoundingSphere s = frame_sphere(world);
    return field(name, FieldType::Vec4, glm::dvec4(s.center, s.radius));
  }

  // The hierarchy's nodes, two texels each: (the box's frame-relative centre, the node's code)
  // and (the box's half-size, the radius of the sphere about the same centre). The code is an
  // int: for a leaf -1 - object, for an inner node the node after its subtree (a leaf's is the
  // next node). Its shape is fixed by the object count, so a parameter edit rebuilds it without
  // a new source.
  void add_bvh_fields(const std::vector<std::optional<Bounds>>& bounds, const std::vector<int>& bounded) {
    std::vector<Bounds> items;
    for (int i : bounded)
      items.push_back({frame_sphere(bounds[std::size_t(i)]->sphere), frame_box(bounds[std::size_t(i)]->box)});
    const std::vector<BvhNode> nodes = build_bvh(items);
    const std::uint32_t offset = layout_.add_vec4_array("bvh_node", 2 * std::uint32_t(nodes.size()));
    bvh_node_texel_ = offset / 16;
    bvh_size_ = nodes.size();
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      const BvhNode& node = nodes[n];
      const std::uint32_t at = offset + 32 * std::uint32_t(n);
      const int code = node.item >= 0 ? -1 - bounded[std::size_t(node.item)] : node.skip;
      values_.push_back({at, FieldType::Vec4, glm::dvec4(node.box.center(), 0)});
      values_.push_back({at + 12, FieldType::Int, glm::dvec4(code, 0, 0, 0)});
      values_.push_back({at + 16, FieldType::Vec4, glm::dvec4(node.box.half_size(), node.sphere.radius)});
    }
  }
  // A bounding box relative to frame_origin, with the room for rounding a sphere's radius has.
  BoundingBox frame_box(const BoundingBox& world) const {
    const glm::dvec3 center = world.center() - frame_origin_;
    const glm::dvec3 half = with_rounding_room(world.half_size(), center);
    return {center - half, center + half};
  }

  // ---- materials ----
  // The index of an object's material, or -1, reported.
  int material_of(const Node& object) {
    const auto found = material_indices_.find(object.params[0].text);
    if (found != material_indices_.end()) return found->second;
    errors_.push_back(make_error("unknown material '" + object.params[0].text + "'", scene_.source_file, object.line,
                                 object.name));
    return -1;
  }

  void add_material_fields() {
    std::map<int, MaterialCalls> call_by_material;
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      const Node& object = scene_.nodes[std::size_t(index_of(scene_.objects[i]))];
      const int m = material_of(object);
      if (m < 0) continue;
      if (!call_by_material.count(m)) {
        const Material& mat = scene_.materials[std::size_t(m)];
        const MaterialType& type = *types_.find_material_type(mat.type);
        const std::string prefix = "m" + std::to_string(call_by_material.size());
        std::vector<std::string> fields;
        for (std::size_t p = 0; p < type.params.size(); ++p)
          fields.push_back(param_expression(prefix, type.params[p], mat.params[p]));
        MaterialCalls calls;
        if (!type.custom) {
          use_template(type.glsl_template);
          const std::string params = argument_list(type.params, fields);
          calls.scatter = type.glsl_function + "(normal, wo, inside, u" + params + ")";
          calls.evaluate = type.name + "_evaluate(normal, wo, wi, inside" + params + ")";
        } else if (type.interface == MaterialInterface::Native) {
          // Our built-in materials are the building blocks a native custom material may call.
          use_template("materials/diffuse.glsl");
          use_template("materials/metal.glsl");
          use_custom(*type.custom, mat.name);
          const std::string params = argument_list(type.params, fields);
          calls.scatter = type.glsl_function + "(position, normal, wo, inside, u" + params + ")";
          calls.evaluate = type.name + "_evaluate(position, normal, wo, wi, inside" + params + ")";
        } else {
          // ProcSDF's materials sample a direction and nothing else: they go through a wrapper
          // (written once per type, see write_procsdf_wrappers) and take no part in NEE.
          use_template("materials/procsdf_compat.glsl");
          use_custom(*type.custom, mat.name);
          if (std::find(procsdf_materials_.begin(), procsdf_materials_.end(), &type) == procsdf_materials_.end())
            procsdf_materials_.push_back(&type);
          std::string params;
          for (const std::string& f : fields) params += ", " + f;
          calls.scatter = procsdf_wrapper_name(type) + "(position, normal, wo, inside, u" + params + ")";
          calls.evaluate = "MaterialEval(vec3(0.0), 0.0)";
        }
        // The albedo view shows the material's colour, its first parameter by convention.
        calls.albedo = !type.params.empty() && type.params[0].kind == ParamKind::Vec3
                           ? fields[0]
                           : "vec3(0.5)";
        call_by_material[m] = calls;
      }
      material_calls_.push_back(call_by_material[m]);
      add_light_if_sphere(int(i), object, scene_.materials[std::size_t(m)]);
    }
  }

  // The node under an object's chain of built-in transforms (similarities), and the chain's
  // motion from that node's space to the world; nullptr where the chain is broken.
  const Node* under_similarities(const Node& object, Similarity& motion) const {
    std::vector<const Node*> chain;
    const Node* cursor = object.inputs.empty() ? nullptr : node_named(object.inputs[0]);
    while (cursor) {
      const NodeType* type = types_.find_node_type(cursor->type);
      if (!type || !type->is_similarity() || cursor->inputs.empty()) break;
      chain.push_back(cursor);
      cursor = node_named(cursor->inputs[0]);
    }
    motion = Similarity();
    for (auto it = chain.rbegin(); it != chain.rend(); ++it)
      motion = motion.then(types_.find_node_type((*it)->type)->cpu_transform((*it)->params));
    return cursor;
  }

  // An object that is a plane under built-in transforms is a half-space dot(p, n) <= c in the
  // world: with culling, rays meet it by a ray-plane intersection instead of marching it (see
  // sphere_trace). Its plane in frame coordinates (n unit, c relative to frame_origin), or none.
  std::optional<glm::dvec4> analytic_plane(const Node& object) const {
    Similarity motion;
    const Node* cursor = under_similarities(object, motion);
    if (!cursor || cursor->type != "plane") return std::nullopt;
    const NodeType& type = *types_.find_node_type("plane");
    const glm::dvec3 local_normal = glm::normalize(cursor->params[std::size_t(type.param_index("normal"))].v);
    const double offset = cursor->params[std::size_t(type.param_index("offset"))].v.x;
    const glm::dvec3 n = glm::normalize(motion.rotation * local_normal);
    const glm::dvec3 on_plane = motion.apply(offset * local_normal);
    return glm::dvec4(n, glm::dot(on_plane - frame_origin_, n));
  }

  // An emissive object whose shape is a sphere under any chain of built-in transforms (which are
  // similarities) is a sphere light the integrator can sample directly: its frame-relative
  // centre, radius and radiance, or none.
  struct SphereLightValues {
    glm::dvec3 center;
    double radius;
    glm::dvec3 radiance;
  };
  std::optional<SphereLightValues> sphere_light(const Node& object, const Material& material) const {
    if (material.type != "emissive") return std::nullopt;
    Similarity motion;
    const Node* cursor = under_similarities(object, motion);
    if (!cursor || cursor->type != "sphere") return std::nullopt;
    const MaterialType& emissive = *types_.find_material_type("emissive");
    const glm::dvec3 radiance = material.params[std::size_t(emissive.param_index("color"))].v *
                                material.params[std::size_t(emissive.param_index("strength"))].v.x;
    return SphereLightValues{motion.apply(glm::dvec3(0)) - frame_origin_, motion.scale * cursor->params[0].v.x, radiance};
  }

  void add_light_if_sphere(int object_index, const Node& object, const Material& material) {
    const std::optional<SphereLightValues> values = sphere_light(object, material);
    if (!values) return;
    const std::string prefix = "light" + std::to_string(lights_.size());
    Light light;
    light.object = object_index;
    light.center = field(prefix + "_center", values->center);
    light.radius = field(prefix + "_radius", values->radius);
    light.radiance = field(prefix + "_radiance", values->radiance);
    lights_.push_back(light);
  }

  // ---- writing ----
  void write_template(CodeWriter& w, const std::string& name, std::set<std::string>& written) {
    if (written.count(name)) return;
    written.insert(name);
    const char* text = find_glsl_template(name);
    if (!text) {
      errors_.push_back(make_error("internal: no GLSL template '" + name + "' is embedded"));
      return;
    }
    // Includes first (each template once); the directive lines themselves become blank.
    std::string body;
    std::istringstream in(text);
    std::string l;
    while (std::getline(in, l)) {
      if (l.rfind("#include \"", 0) == 0) {
        const std::size_t end = l.find('"', 10);
        write_template(w, l.substr(10, end - 10), written);
        body += "\n";
      } else {
        body += l + "\n";
      }
    }
    w.template_text(name, body);
  }

  // The shader's first part: the interface, the parameter block and its private copies.
  void write_head(CodeWriter& w, std::set<std::string>& written, const std::string& comment,
                  const std::vector<std::string>& extensions = {}) {
    w.line("#version 460");
    w.line("#extension GL_GOOGLE_cpp_style_line_directive : require");
    for (const std::string& e : extensions) w.line("#extension " + e + " : require");
    w.line(comment);
    write_template(w, "interface.glsl", written);
    write_template(w, "common.glsl", written);

    w.line("layout(std430, set = 0, binding = 1) readonly buffer SceneParams {");
    std::istringstream members(layout_.glsl_members());
    for (std::string l; std::getline(members, l);) w.line(l);
    w.line("} P;");
    // The private copies of the block's single values (see field).
    for (const ParamField& f : layout_.fields())
      if (f.count == 0) w.line(std::string(glsl_type_name(f.type)) + " g_" + f.name + ";");
    w.line("void scene_load_params() {");
    for (const ParamField& f : layout_.fields())
      if (f.count == 0) w.line("    g_" + f.name + " = " + block_value(f) + ";");
    w.line("}");
  }

  // The frame's values as the templates take them.
  static void write_frame_accessors(CodeWriter& w) {
    w.line("Camera scene_camera() {");
    w.line("    return Camera(g_camera_position, g_camera_forward, g_camera_right, g_camera_up,");
    w.line("                  g_camera_tan_half_fov, g_camera_aperture, g_camera_focus_distance);");
    w.line("}");
    w.line("World scene_world() {");
    w.line("    return World(g_sky_top, g_sky_bottom);");
    w.line("}");
    w.line("AdaptiveSettings scene_adaptive() {");
    w.line("    return AdaptiveSettings(g_adaptive_threshold, g_adaptive_min_samples);");
    w.line("}");
    w.line("TraceSettings scene_settings() {");
    w.line("    return TraceSettings(g_max_bounces, g_max_steps, g_max_distance, g_seed, g_min_hit_distance,");
    w.line("                         g_relaxation, g_footprint_scale,");
    w.line("                         g_russian_roulette != 0, g_next_event_estimation != 0, g_debug_bounces_color,");
    w.line("                         g_debug_distance_color, g_debug_steps_color);");
    w.line("}");
  }

  Result<CompiledScene> write() {
    CodeWriter w(kGeneratedName);
    std::set<std::string> written;
    write_head(w, written,
               "// Generated by procsdf from " + (scene_.source_file.empty() ? std::string("a scene built in code")
                                                                              : line_directive_name(scene_.source_file)) + ".");
    for (const std::string& t : templates_) write_template(w, t, written);
    // Custom code after the templates, so it may use their helpers; each file once, reported
    // against its own name and lines, with the nodes and materials that use it.
    for (const CustomUse& u : custom_uses_) {
      std::string users;
      for (const std::string& n : u.users) users += (users.empty() ? "" : ", ") + n;
      w.template_text(u.code->file, u.code->text, users);
      // Its macros end with it: a `#define length(x) 0.0` must not rewrite the code after it.
      for (const std::string& m : u.code->macros) w.line("#undef " + m);
    }
    write_procsdf_wrappers(w);
    write_frame_accessors(w);

    if (!object_groups_.empty()) write_instanced_objects(w, written);
    w.line("SceneHit scene_field(vec3 p0, bool planes, int only) {");
    w.line("    SceneHit hit = SceneHit(INFINITY, -1);");
    write_statements(w, statements_, "    ");
    if (object_loop_) {
      // Several objects an iteration: lavapipe ends every loop of an invocation once its loops
      // have run 65,535 iterations in all (render_kernel.glsl), and an object an iteration spent
      // that on 65 evaluations of a thousand objects, a path or two. Each copy compiles every
      // structure's case, so scenes of many structures take fewer.
      const std::size_t n = scene_.objects.size();
      const std::size_t per_iteration = object_groups_.size() <= kLoopUnrollMaxGroups ? 8 : 2;
      w.line("    for (int first = 0; first < " + std::to_string(n) + "; first += " + std::to_string(per_iteration) +
             ") {");
      for (std::size_t k = 0; k < per_iteration; ++k) {
        w.line("        {");
        w.line("            int object = first + " + std::to_string(k) + ";");
        const bool partial = n % per_iteration != 0 && k >= n % per_iteration;
        w.line(partial ? "            float d = object < " + std::to_string(n) +
                             " ? scene_object_distance(object, p0) : INFINITY;"
                       : "            float d = scene_object_distance(object, p0);");
        w.line("            if (d < hit.distance) { hit.distance = d; hit.object = object; }");
        w.line("        }");
      }
      w.line("    }");
    } else if (hierarchy_) {
      w.line("    if (only < 0) {");
      w.line("        bvh_closest(p0, hit);");
      w.line("    } else if (" + texel_fetch(object_group_texel_, "only") + ".x >= 0.0) {  // an object of the hierarchy");
      w.line("        hit = SceneHit(scene_object_distance(only, p0), only);");
      w.line("    }");
    }
    w.line("    return hit;");
    w.line("}");
    w.line("SceneHit scene_map(vec3 p0) {");
    w.line("    return scene_field(p0, true, -1);");
    w.line("}");
    // Whose field a normal is the gradient of: with culling the hit object's alone (away from
    // other objects the two agree; within the tetrahedron's radius of another, the object's own
    // gradient is the right one); without, the whole scene's, as the plain renderer's.
    w.line("int scene_normal_object(int hit_object) {");
    w.line(normal_of_hit_object_ ? "    return hit_object;" : "    return -1;");
    w.line("}");
    write_plane_crossing(w);
    w.line(kRayWindowSignature + std::string(" {"));
    if (hierarchy_)
      w.line("    return bvh_gather_ray(origin, direction, t_start, t_end, margin_min, margin_slope);");
    else
      w.line("    return INFINITY;");
    w.line("}");
    // Where a ray can meet anything marched: with every object bounded (or a plane met by
    // intersection), inside the scene's sphere and its box.
    w.line("void scene_ray_interval(vec3 origin, vec3 direction, out float t_enter, out float t_exit) {");
    if (scene_bounds_) {
      w.line("    ray_bounds_interval(origin, direction, g_scene_sphere, g_scene_box_center, g_scene_box_half, t_enter, t_exit);");
    } else if (!planes_.empty() && planes_.size() == scene_.objects.size()) {
      w.line("    t_enter = INFINITY;  // nothing to march: every object is a plane met by intersection");
      w.line("    t_exit = 0.0;");
    } else {
      w.line("    t_enter = 0.0;");
      w.line("    t_exit = INFINITY;");
    }
    w.line("}");

    if (options_.kind != KernelKind::Probe) {
      write_material_dispatch(w);
      write_lights(w);
      write_template(w, options_.kind == KernelKind::Render ? "render_kernel.glsl"
                                                            : "material_test_kernel.glsl",
                     written);
    } else {
      write_template(w, "probe_kernel.glsl", written);
    }
    return finish(w);
  }

  Result<CompiledScene> finish(CodeWriter& w) {
    if (!errors_.empty()) return errors_;
    CompiledScene out;
    out.kind = options_.kind;
    out.generic = options_.generic;
    out.source_name = kGeneratedName;
    out.source = w.take_source();
    out.line_origins = w.take_origins();
    out.layout = layout_;
    out.params = pack();
    out.source_hash = structure_hash(out.source);  // without the #line markers
    return out;
  }

  void write_statements(CodeWriter& w, const std::vector<Statement>& statements, const std::string& indent) {
    for (const Statement& s : statements) {
      if (s.node < 0) {
        w.line(indent + s.text);
        continue;
      }
      const Node& n = scene_.nodes[std::size_t(s.node)];
      w.node_line(indent + s.text + "  // " + n.type + " '" + comment_text(n.name) + "'", scene_.source_file,
                  n.line, n.name);
    }
  }

  // One case of a switch over objects or groups: the case's statements, then its distance.
  void write_distance_case(CodeWriter& w, std::size_t label, const std::vector<Statement>& statements,
                           const std::string& distance) {
    w.line("    case " + std::to_string(label) + ": {");
    write_statements(w, statements, "        ");
    w.line("        return " + distance + ";");
    w.line("    }");
  }

  // Where a ray first comes within the hit threshold of an analytic plane (see analytic_plane),
  // where it crosses that plane, and whether it starts outside every such plane's half-space:
  // meet_plane (bounds.glsl) for each plane.
  void write_plane_crossing(CodeWriter& w) {
    w.line("bool scene_plane_crossing(vec3 origin, vec3 direction, float footprint, float min_distance, out float t_near,");
    w.line("                          out float t_surface, out int object) {");
    w.line("    t_near = INFINITY;");
    w.line("    t_surface = INFINITY;");
    w.line("    object = -1;");
    w.line("    bool outside = true;");
    if (options_.generic) {
      w.line("    generic_meet_planes(origin, direction, footprint, min_distance, t_near, t_surface, object, outside);");
    }
    for (const AnalyticPlane& plane : planes_) {
      w.line("    meet_plane(" + plane.field + ", " + std::to_string(plane.object) +
             ", origin, direction, footprint, min_distance, t_near, t_surface, object, outside);");
    }
    w.line("    return outside;");
    w.line("}");
  }

  // scene_object_distance, with the hierarchy's traversal unless the objects are a plain loop.
  void write_instanced_objects(CodeWriter& w, std::set<std::string>& written) {
    if (hierarchy_) {
      w.line("int scene_bvh_size() {");
      w.line("    return " + std::to_string(bvh_size_) + ";");
      w.line("}");
      w.line("void scene_bvh_node(int node, out vec4 box_center, out vec4 box_half) {");
      w.line("    box_center = " + texel_fetch(bvh_node_texel_, "2 * node") + ";");
      w.line("    box_half = " + texel_fetch(bvh_node_texel_, "2 * node + 1") + ";");
      w.line("}");
    }
    w.line("float scene_object_distance(int object, vec3 p0) {");
    w.line("    vec3 p" + std::to_string(kWorldPoint) + " = p0 + g_frame_origin;");
    w.line("    vec4 id = " + texel_fetch(object_group_texel_, "object") + ";");
    w.line("    int row = int(id.y);");
    w.line("    switch (int(id.x)) {");
    for (std::size_t gi = 0; gi < object_groups_.size(); ++gi) {
      const ObjectGroup& g = object_groups_[gi];
      std::vector<Statement> code = g.statements;
      for (Statement& st : code) st.text = instance_code(st.text, g.texel, g.stride, g.types);
      write_distance_case(w, gi, code, g.distance);
    }
    w.line("    }");
    w.line("    return INFINITY;");
    w.line("}");
    if (hierarchy_) write_template(w, "bvh.glsl", written);
  }

  // One switch per material entry point, over the objects (each object has one material).
  void write_material_dispatch(CodeWriter& w) {
    // Materials see world positions; the integrator's are frame-relative.
    auto dispatch = [&](const std::string& signature, const std::string& fallback,
                        std::string MaterialCalls::*call) {
      w.line(signature + " {");
      if (signature.find("frame_position") != std::string::npos)
        w.line("    vec3 position = frame_position + g_frame_origin;");
      // Objects that share a material share one call: one case list per distinct call, and no
      // switch at all when every object has the same material.
      std::vector<std::pair<std::string, std::vector<std::size_t>>> groups;
      for (std::size_t i = 0; i < material_calls_.size(); ++i) {
        const std::string& text = material_calls_[i].*call;
        auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == text; });
        if (it == groups.end()) groups.push_back({text, {i}});
        else it->second.push_back(i);
      }
      if (groups.size() == 1) {
        w.line("    return " + groups[0].first + ";");
        w.line("}");
        return;
      }
      w.line("    switch (object) {");
      for (const auto& [text, objects] : groups) {
        for (std::size_t i : objects) w.line("    case " + std::to_string(i) + ":");
        w.line("        return " + text + ";");
      }
      w.line("    }");
      w.line("    return " + fallback + ";");
      w.line("}");
    };
    dispatch("ScatterResult scatter_material(int object, vec3 frame_position, vec3 normal, vec3 wo, bool inside, vec4 u)",
             "ScatterResult(vec3(0.0), normal, vec3(0.0), 0.0, false, true)", &MaterialCalls::scatter);
    dispatch("MaterialEval evaluate_material(int object, vec3 frame_position, vec3 normal, vec3 wo, vec3 wi, bool inside)",
             "MaterialEval(vec3(0.0), 0.0)", &MaterialCalls::evaluate);
    dispatch("vec3 material_albedo(int object)", "vec3(0.0)", &MaterialCalls::albedo);
  }

  static std::string procsdf_wrapper_name(const MaterialType& type) { return type.name + "_procsdf_scatter"; }

  // One function per ProcSDF material type: seeds ProcSDF's random helpers from our sampler's
  // numbers, calls the user's N_scatter in ProcSDF's argument order (r_in is the incoming ray,
  // the normal faces it, is_front_face means the ray arrives from outside), and turns its
  // scatter_info into a ScatterResult.
  void write_procsdf_wrappers(CodeWriter& w) {
    for (const MaterialType* type : procsdf_materials_) {
      std::string declared, passed;
      for (std::size_t i = 0; i < type->params.size(); ++i) {
        const ParamSpec& p = type->params[i];
        const std::string name = "a" + std::to_string(i);
        declared += std::string(", ") + (p.kind == ParamKind::Vec3 ? "vec3 " : "float ") + name;
        passed += ", " + split_argument(p, name);
      }
      w.line("ScatterResult " + procsdf_wrapper_name(*type) +
             "(vec3 position, vec3 normal, vec3 wo, bool inside, vec4 u" + declared + ") {");
      w.line("    procsdf_begin_scatter(u);");
      w.line("    scatter_info info = " + type->glsl_function + "(position, normal, -wo, !inside" + passed + ");");
      w.line("    return procsdf_scatter_result(info, position, normal, " +
             std::string(type->scattered_ray_is_target ? "true" : "false") + ");");
      w.line("}");
    }
  }

  void write_lights(CodeWriter& w) {
    w.line("int scene_light_count() {");
    w.line("    return " + std::to_string(lights_.size()) + ";");
    w.line("}");
    w.line("SphereLight scene_light(int index) {");
    w.line("    switch (index) {");
    for (std::size_t i = 0; i < lights_.size(); ++i) {
      const Light& l = lights_[i];
      w.line("    case " + std::to_string(i) + ":");
      w.line("        return SphereLight(" + l.center + ", " + l.radius + ", " + l.radiance + ", " +
             std::to_string(l.object) + ");");
    }
    w.line("    }");
    w.line("    return SphereLight(vec3(0.0), 0.0, vec3(0.0), -1);");
    w.line("}");
    w.line("int light_of_object(int object) {");
    w.line("    switch (object) {");
    for (std::size_t i = 0; i < lights_.size(); ++i)
      w.line("    case " + std::to_string(lights_[i].object) + ": return " + std::to_string(i) + ";");
    w.line("    }");
    w.line("    return -1;");
    w.line("}");
  }

  // ---- the generic program (GeneratorOptions::generic) ----
  // The data the generic kernel interprets (the tables: glsl_templates/generic_scene.glsl) and
  // its interpreter, scene_field. The program is every object's distance, in the order
  // flatten_objects gives the objects: per object a record of two texels (x its index, y the
  // texel after its last instruction; its bounding sphere, radius kGenericUnbounded or
  // kGenericPlane: none), then its instructions, for a stack machine. The end is a record whose
  // x is kGenericEndOfObjects. Unless `only` is -1 or the object, and the sphere is nearer than
  // the nearest distance so far (a plane: scene_field is asked for planes), the object is
  // skipped; else its distance is the one on top after its last instruction.
  // An instruction is a header texel:
  //   x  its code, and (kCombineWith) the binary operation's code in the third byte
  //   y  its stack effect (GenericEffect), its chain's move << 2 (kGenericShift, kGenericMatrix,
  //      kGenericFromFrame), its length in texels << 8
  //   z  an operation's value (its one parameter), as float bits
  //   w  the chain's scale, as float bits (1 without one)
  // then, at fixed places, a primitive's parameters packed into two texels (kGenericPacked floats,
  // in order), and its chain's move: the shift, or the 3x4 matrix's three rows.
  //   PUSH_POINT         the point on top, or the frame-relative point p0 (kGenericFromFrame: the
  //                      chain is at the top of the graph, the frame's origin folded in), moved
  //                      by the chain, becomes the point on top.
  //   POP_POINT          back to the point below; the distance on top times the scale.
  //   a node type        kGenericFirstNode + its row's stable id (NodeType::id). A primitive at the point
  //                      on top, or moved by its own chain of transforms (a placed primitive, the
  //                      commonest pattern, is one instruction); an operation that takes a placed
  //                      primitive at once (kCombineWith) is in the primitive's instruction.
  // lavapipe runs both sides of every branch, and each texel fetch is a call: every iteration of
  // the instructions' loop costs every case of the switch and the same six fetches, so the
  // instructions are as few as the graph allows, and an object's record is read once, outside
  // that loop. A loop's body also runs once more, masked, after its last lane has left it: the
  // objects skipped are skipped in a loop of their own (generic_next_object), and the objects'
  // loop tests for more at its end.
  // Shared sub-graphs are written once per use, as the CPU evaluator evaluates them.
  static constexpr std::uint32_t kGenericPushPoint = 3, kGenericPopPoint = 4, kGenericFirstNode = 8;
  static constexpr std::uint32_t kGenericEndOfObjects = 0xffffffffu;
  // A chain's move of the point (bits 2-4 of the header's y): a shift, or a 3x4 matrix;
  // kGenericFromFrame: read from p0 (the chain is at the top of the graph).
  static constexpr std::uint32_t kGenericShift = 1, kGenericMatrix = 2, kGenericFromFrame = 4;
  // The floats of a primitive's parameters in an instruction, and where its texels are: the
  // parameters right after the header, the move after them.
  static constexpr std::size_t kGenericParamsAt = 1, kGenericMoveAt = 3, kGenericPacked = 4 * (kGenericMoveAt - kGenericParamsAt);
  // An object's sphere radius (its record) when it has no bounds: marched everywhere, or a plane
  // met by intersection, marched only where scene_field is asked for planes.
  static constexpr double kGenericUnbounded = -1, kGenericPlane = -2;
  // The flags of the first texel (GENERIC_FLAG_* in generic_scene.glsl).
  static constexpr std::uint32_t kGenericFlagHitObjectNormals = 1, kGenericFlagSceneBounds = 2;
  // The interpreter's stacks, in registers: distances live at once, and transform chains nested
  // within one another (the world point is the points' bottom).
  static constexpr int kGenericDistances = 8, kGenericNestedChains = 5;
  // A bound while the program is written: shared sub-graphs, written once per use, can double
  // its size at each level of sharing.
  static constexpr std::size_t kGenericMaxTexels = 1 << 16;
  // The whole program runs at each evaluation (less the objects culled), one loop iteration an
  // object and an instruction. A few hundred evaluations a sample then stay within lavapipe's loop limit; larger
  // scenes (many objects: they want the hierarchy) are the scene's own kernel's.
  static constexpr std::size_t kGenericMaxInstructions = 256;
  // A node instruction's effect on the distances: push its own; replace the top by it (a unary
  // operation); the top two become one (a binary operation); a primitive's own taken at once by
  // a binary operation with the top, which it replaces (the pattern union(..., placed primitive)).
  enum GenericEffect : std::uint32_t { kPush = 0, kReplace = 1, kCombine = 2, kCombineWith = 3 };
  using Texel = std::array<std::uint32_t, 4>;

  static std::uint32_t float_bits(double v) {
    const float f = float(v);
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
  }
  static Texel float_texel(const glm::dvec4& v) {
    return {float_bits(v.x), float_bits(v.y), float_bits(v.z), float_bits(v.w)};
  }
  // A type's code in the generic program: its row's stable id (NodeType::id), so adding a row
  // moves no other type's code.
  static std::uint32_t node_row(const NodeType& type) { return type.id; }
  static std::uint32_t material_row(const MaterialType& type) { return type.id; }

  Result<CompiledScene> run_generic() {
    if (options_.kind == KernelKind::MaterialTest)
      return make_error("the generic program has render and probe kernels only", scene_.source_file);
    build_generic();
    if (!errors_.empty()) return errors_;
    generic_texel_ = layout_.add_runtime_vec4_array("generic", std::uint32_t(generic_.size())) / 16;
    return write_generic();
  }

  void generic_error(const std::string& what, const Node* node) {
    if (!generic_errors_.insert(what).second) return;  // once per cause
    errors_.push_back(node ? make_error(what, scene_.source_file, node->line, node->name)
                           : make_error(what, scene_.source_file));
  }

  void build_generic() {
    for (const std::string& name : scene_.objects)
      if (index_of(name) < 0) errors_.push_back(make_error("objects names an unknown node", scene_.source_file, 0, name));
    if (!errors_.empty()) return;
    const std::size_t n = scene_.objects.size();
    generic_.assign(5, Texel{});
    const bool culled = options_.kind == KernelKind::Render && scene_.render.culling;
    std::vector<std::optional<Bounds>> bounds;
    if (culled) bounds = object_bounds(scene_);
    bounds.resize(n);
    // With culling, planes are met by intersection and objects go in the order flatten_objects
    // gives them: planes, other unbounded objects, bounded ones.
    std::vector<std::optional<glm::dvec4>> planes(n);
    if (culled)
      for (std::size_t i = 0; i < n; ++i) planes[i] = analytic_plane(scene_.nodes[std::size_t(index_of(scene_.objects[i]))]);
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < n; ++i)
      if (!bounds[i] && planes[i]) order.push_back(i);
    for (std::size_t i = 0; i < n; ++i)
      if (!bounds[i] && !planes[i]) order.push_back(i);
    for (std::size_t i = 0; i < n; ++i)
      if (bounds[i]) order.push_back(i);
    std::uint32_t flags = culled ? kGenericFlagHitObjectNormals : 0u;
    std::vector<std::size_t> bounded;
    for (std::size_t i = 0; i < n; ++i)
      if (bounds[i]) bounded.push_back(i);
    const std::size_t plane_count = std::size_t(std::count_if(planes.begin(), planes.end(), [](const auto& p) { return p.has_value(); }));
    if (!bounded.empty() && bounded.size() + plane_count == n) {
      Bounds all = *bounds[bounded[0]];
      for (std::size_t i : bounded) all = enclose(all, *bounds[i]);
      flags |= kGenericFlagSceneBounds;
      const BoundingSphere sphere = frame_sphere(all.sphere);
      const BoundingBox box = frame_box(all.box);
      generic_[1] = float_texel(glm::dvec4(sphere.center, sphere.radius));
      generic_[2] = float_texel(glm::dvec4(box.center(), 0));
      generic_[3] = float_texel(glm::dvec4(box.half_size(), 0));
    }
    // The object table, each material's values once, and the lights.
    const std::uint32_t objects_at = std::uint32_t(generic_.size());
    generic_.resize(objects_at + n, Texel{0, 0, std::uint32_t(-1), 0});
    std::vector<std::pair<SphereLightValues, std::size_t>> lights;
    if (options_.kind != KernelKind::Probe) {
      std::map<int, std::uint32_t> values_of;
      for (std::size_t i = 0; i < n; ++i) {
        const Node& object = scene_.nodes[std::size_t(index_of(scene_.objects[i]))];
        const int m = material_of(object);
        if (m < 0) continue;
        const Material& material = scene_.materials[std::size_t(m)];
        const MaterialType& type = *types_.find_material_type(material.type);
        if (type.custom) {
          generic_error("material '" + material.name + "' is of the custom type '" + type.name +
                            "'; the generic program takes the built-in materials only",
                        &object);
          continue;
        }
        const auto [values, fresh] = values_of.emplace(m, std::uint32_t(generic_.size()));
        if (fresh)
          for (const ParamValue& v : material.params) generic_.push_back(float_texel(glm::dvec4(v.v, 0)));
        std::uint32_t light = std::uint32_t(-1);
        if (const std::optional<SphereLightValues> l = sphere_light(object, material)) {
          light = std::uint32_t(lights.size());
          lights.push_back({*l, i});
        }
        generic_[objects_at + i] = {material_row(type), values->second, light, 0};
      }
    }
    const std::uint32_t lights_at = std::uint32_t(generic_.size());
    for (const auto& [l, object] : lights) {
      generic_.push_back(float_texel(glm::dvec4(l.center, l.radius)));
      generic_.push_back({float_bits(l.radiance.x), float_bits(l.radiance.y), float_bits(l.radiance.z),
                          std::uint32_t(object)});
    }
    const std::uint32_t planes_at = std::uint32_t(generic_.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!planes[i]) continue;
      generic_.push_back(float_texel(*planes[i]));
      generic_.push_back({std::uint32_t(i), 0, 0, 0});
    }
    generic_[4] = {objects_at, lights_at, planes_at, std::uint32_t(plane_count)};
    const std::uint32_t program_at = std::uint32_t(generic_.size());
    std::size_t iterations = 1;  // the end
    for (std::size_t i : order) {
      const std::size_t first = generic_.size();
      Texel sphere = float_texel(glm::dvec4(0, 0, 0, planes[i] ? kGenericPlane : kGenericUnbounded));
      if (bounds[i]) {
        const BoundingSphere s = frame_sphere(bounds[i]->sphere);
        sphere = float_texel(glm::dvec4(s.center, s.radius));
      }
      generic_.push_back({std::uint32_t(i), 0, 0, 0});
      generic_.push_back(sphere);
      generic_distances_ = generic_chains_ = 0;
      generic_node(index_of(scene_.objects[i]), true);
      if (generic_.size() == first + 2) {  // refused, and reported
        generic_.resize(first);
        continue;
      }
      generic_[first][1] = std::uint32_t(generic_.size());
      ++iterations;
      for (std::size_t t = first + 2; t < generic_.size(); t += generic_[t][1] >> 8) ++iterations;
    }
    generic_.push_back({kGenericEndOfObjects, 0, 0, 0});
    generic_.push_back(Texel{});
    generic_.resize(generic_.size() + generic_padding(), Texel{});
    generic_[0] = {std::uint32_t(n), std::uint32_t(lights.size()), flags, program_at};
    if (iterations > kGenericMaxInstructions)
      generic_error("the scene is " + std::to_string(iterations) + " instructions of the generic program; it takes at most " +
                        std::to_string(kGenericMaxInstructions) + " (each object and instruction is one iteration of a loop, and lavapipe ends an invocation's loops after 65,535)",
                    nullptr);
  }

  // The instructions of `node_index`'s distance at the point on top; `world`: that point is the
  // object's world point, where a chain of transforms reads p0 with the frame's origin folded in
  // (as eval_transform_chain does).
  void generic_node(int node_index, bool world) {
    const Node& node = scene_.nodes[std::size_t(node_index)];
    const NodeType& type = *types_.find_node_type(node.type);
    if (generic_.size() > kGenericMaxTexels) {
      generic_error("the graph, each shared node written once per use, is more than " +
                        std::to_string(kGenericMaxTexels) + " texels of instructions; the generic program takes no more",
                    nullptr);
      return;
    }
    if (type.custom) {
      generic_error("node type '" + type.name + "' is custom GLSL; the generic program takes the built-in node types only",
                    &node);
      return;
    }
    switch (type.category) {
      case NodeCategory::Object:
        generic_node(index_of(node.inputs[0]), world);
        return;
      case NodeCategory::Primitive:
        generic_values(node, type, kPush, generic_carried_, generic_carried_world_);
        return;
      case NodeCategory::Operation:
        generic_node(index_of(node.inputs[0]), world);
        if (type.max_inputs == 1) {
          generic_values(node, type, kReplace);
          return;
        }
        for (std::size_t i = 1; i < node.inputs.size(); ++i) {
          if (generic_placed_primitive(index_of(node.inputs[i]), world, kCombineWith, &node)) continue;
          generic_node(index_of(node.inputs[i]), world);
          generic_values(node, type, kCombine);
        }
        return;
      case NodeCategory::Transform: {
        if (generic_placed_primitive(node_index, world, kPush)) return;
        const TransformChain chain = transform_chain(node_index, world);
        if (!generic_carried_ && generic_carries(chain.bottom, chain.scale == 1.0)) {
          // Each primitive below moves the point by this chain in its own instruction: no
          // PUSH_POINT and POP_POINT around them.
          generic_carried_ = &chain;
          generic_carried_world_ = world;
          generic_node(chain.bottom, false);
          generic_carried_ = nullptr;
          return;
        }
        const std::size_t push = generic_header(kGenericPushPoint, 0);
        generic_.resize(generic_.size() + kGenericMoveAt - kGenericParamsAt, Texel{});
        generic_move(push, chain, world);
        generic_end(push);
        if (++generic_chains_ > kGenericNestedChains)
          generic_error("transform chains nest more than " + std::to_string(kGenericNestedChains) +
                            " deep below this node; the generic program's point stack holds no more",
                        &node);
        generic_node(chain.bottom, false);
        --generic_chains_;
        const std::size_t pop = generic_header(kGenericPopPoint, 0);
        generic_[pop][3] = float_bits(chain.scale);
        generic_end(pop);
        return;
      }
    }
  }

  // The instruction of a placed primitive (a built-in primitive, alone or under a chain of built-in
  // transforms) with `effect`; with kCombineWith, `combine` is the binary operation that takes it
  // at once. False, and nothing written, where `node_index` is no placed primitive.
  bool generic_placed_primitive(int node_index, bool world, GenericEffect effect, const Node* combine = nullptr) {
    int bottom = node_index;
    while (true) {
      const NodeType& t = *types_.find_node_type(scene_.nodes[std::size_t(bottom)].type);
      if (!t.is_similarity()) break;
      bottom = index_of(scene_.nodes[std::size_t(bottom)].inputs[0]);
    }
    const Node& node = scene_.nodes[std::size_t(bottom)];
    const NodeType& type = *types_.find_node_type(node.type);
    if (type.category != NodeCategory::Primitive || type.custom) return false;
    if (bottom == node_index) {
      generic_values(node, type, effect, generic_carried_, generic_carried_ ? generic_carried_world_ : world, combine);
    } else {
      const TransformChain chain = transform_chain(node_index, world);
      generic_values(node, type, effect, &chain, world, combine);
    }
    return true;
  }

  // Whether a chain of transforms above `node_index` can be carried down to its primitives, each
  // moving the point by the chain in its own instruction, with the arithmetic of a moved point
  // shared by all: where nothing below is a transform (whose chain would have to be composed
  // with it), and, unless the chain's scale is 1, every operation below is sharp (a scaled min or
  // max is the min or max of the scaled distances, to the bit; a smooth or unary one is not).
  bool generic_carries(int node_index, bool unit_scale) const {
    const Node& node = scene_.nodes[std::size_t(node_index)];
    const NodeType& type = *types_.find_node_type(node.type);
    if (type.custom) return false;
    if (type.category == NodeCategory::Primitive) return true;
    if (type.category != NodeCategory::Operation) return false;
    if (!unit_scale && !type.commutes_with_scale) return false;
    for (const std::string& input : node.inputs)
      if (!generic_carries(index_of(input), unit_scale)) return false;
    return true;
  }

  // An instruction's header, its code and stack effect, with no move and a scale of 1; its
  // length is set by generic_end.
  std::size_t generic_header(std::uint32_t code, std::uint32_t effect) {
    generic_.push_back({code, effect, 0, float_bits(1.0)});
    return generic_.size() - 1;
  }
  void generic_end(std::size_t header) { generic_[header][1] |= std::uint32_t(generic_.size() - header) << 8; }

  // A chain's move of the point, for the instruction whose header is at `header` and whose move
  // texels come next: its kind (and kGenericFromFrame at the top of the graph) in the header's
  // y, its scale in w, and its texels: the shift, or the matrix's three rows.
  void generic_move(std::size_t header, const TransformChain& chain, bool world) {
    std::uint32_t move = world ? kGenericFromFrame : 0u;
    if (chain.translations) {
      move |= kGenericShift;
      generic_.push_back(float_texel(glm::dvec4(chain.to_local.translation, 0)));
    } else {
      move |= kGenericMatrix;
      for (const glm::dvec4& row : chain.rows()) generic_.push_back(float_texel(row));
      generic_[header][3] = float_bits(chain.scale);
    }
    generic_[header][1] |= move << 2;
  }

  // A node type's instruction: a primitive's parameters packed into its two texels, and its
  // chain's move (generic_move) after them; an operation's one value in the header's z. For a
  // primitive that a binary operation takes at once (kCombineWith), the operation's code is the
  // third byte of x, and its value is the header's z.
  void generic_values(const Node& node, const NodeType& type, GenericEffect effect, const TransformChain* chain = nullptr,
                      bool world = false, const Node* combine = nullptr) {
    const std::size_t at = generic_header(kGenericFirstNode + node_row(type), effect);
    const Node* operation = combine ? combine : type.category == NodeCategory::Operation ? &node : nullptr;
    if (operation && !operation->params.empty()) generic_[at][2] = float_bits(operation->params[0].v.x);
    if (operation && operation->params.size() > 1)
      generic_error("operation type '" + operation->type + "' has more than one parameter; an instruction of the generic program holds one",
                    operation);
    if (combine) generic_[at][0] |= (kGenericFirstNode + node_row(*types_.find_node_type(combine->type))) << 16;
    if (type.category == NodeCategory::Primitive) {
      std::array<float, kGenericPacked> packed{};
      std::size_t k = 0;
      for (std::size_t p = 0; p < node.params.size(); ++p)
        for (int c = 0; c < (type.params[p].kind == ParamKind::Vec3 ? 3 : 1); ++c)
          if (k < kGenericPacked) packed[k++] = float(node.params[p].v[c]);
          else generic_error("node type '" + type.name + "' has more parameters than an instruction of the generic program holds (" +
                                 std::to_string(kGenericPacked) + " floats)",
                             &node);
      for (std::size_t t = 0; t < kGenericMoveAt - kGenericParamsAt; ++t) {
        Texel texel;
        for (std::size_t c = 0; c < 4; ++c) std::memcpy(&texel[c], &packed[4 * t + c], 4);
        generic_.push_back(texel);
      }
      if (chain) generic_move(at, *chain, world);
    }
    generic_end(at);
    if (effect == kPush && ++generic_distances_ > kGenericDistances)
      generic_error("the graph holds more than " + std::to_string(kGenericDistances) +
                        " distances at once here; the generic program's stack holds no more",
                    &node);
    if (effect == kCombine) --generic_distances_;
  }

  // A material's parameters as arguments: the texels a0, a1, ... read before the switch over the
  // materials (generic_material_values_read). lavapipe runs every case, so a read in each case's
  // arguments would be a read per case and parameter.
  static std::string generic_arguments(const std::vector<ParamSpec>& params) {
    std::string out;
    for (std::size_t k = 0; k < params.size(); ++k) out += ", a" + std::to_string(k) + (params[k].kind == ParamKind::Vec3 ? ".xyz" : ".x");
    return out;
  }
  // The declaration of a0, a1, ... from the texels at `at` on: as many as the built-in material
  // with the most parameters has.
  static std::string generic_material_values_read() {
    std::size_t most = 0;
    for (const MaterialType& m : material_types()) most = std::max(most, m.params.size());
    std::string out = "vec4 ";
    for (std::size_t k = 0; k < most; ++k)
      out += (k ? ", a" : "a") + std::to_string(k) + " = generic_vec4(at + " + std::to_string(k) + ")";
    return most == 0 ? "" : out + ";";
  }
  // The texels past the program's end that a read may touch: an instruction's (a masked lane
  // reads at the end, too) and a material's values.
  static std::size_t generic_padding() {
    std::size_t most = kGenericMoveAt + 3;
    for (const MaterialType& m : material_types()) most = std::max(most, m.params.size());
    return most;
  }

  // A primitive's parameters as arguments, from the floats packed into the texels t1 and t2.
  static std::string generic_packed_arguments(const std::vector<ParamSpec>& params) {
    static const char* const floats[kGenericPacked] = {"t1.x", "t1.y", "t1.z", "t1.w", "t2.x", "t2.y", "t2.z", "t2.w"};
    std::string out;
    std::size_t k = 0;
    for (const ParamSpec& p : params) {
      if (k + (p.kind == ParamKind::Vec3 ? 3 : 1) > kGenericPacked) break;  // refused by generic_values
      if (p.kind == ParamKind::Vec3) {
        out += std::string(", vec3(") + floats[k] + ", " + floats[k + 1] + ", " + floats[k + 2] + ")";
        k += 3;
      } else {
        out += std::string(", ") + floats[k++];
      }
    }
    return out;
  }

  void write_generic_field(CodeWriter& w) {
    auto code = [](std::uint32_t c) { return std::to_string(c) + "u"; };
    w.line("const uint GENERIC_PUSH_POINT = " + code(kGenericPushPoint) + ";");
    w.line("const uint GENERIC_FIRST_NODE = " + code(kGenericFirstNode) + ";");
    w.line("SceneHit scene_field(vec3 p0, bool planes, int only) {");
    w.line("    SceneHit hit = SceneHit(INFINITY, -1);");
    w.line("    vec3 p1 = p0 + g_frame_origin;");
    w.line("    // The stacks, top first: distances, and points (chains of transforms).");
    w.line("    float s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0, s4 = 0.0, s5 = 0.0, s6 = 0.0, s7 = 0.0;");
    w.line("    vec3 q0 = p1, q1 = p1, q2 = p1, q3 = p1, q4 = p1, q5 = p1;");
    w.line("    // Every lane of a subgroup runs the same instruction: lavapipe (and a GPU) runs each case");
    w.line("    // of the switch that any lane is at, so lanes at different instructions would each pay");
    w.line("    // for all. An object is skipped only where no lane needs it; a lane that did not, takes");
    w.line("    // no part in its result (`taking`).");
    w.line("    int pc = int(generic_words(0).w);");
    w.line("    int object, end;");
    w.line("    bool taking;");
    w.line("    if (generic_next_object(pc, p0, planes, only, hit.distance, object, end, taking)) {");
    w.line("        bool more;");
    w.line("        do {");
    w.line("            q0 = p1;");
    w.line("            for (;;) {");
    w.line("                uvec4 op = generic_words(pc);");
    w.line("                vec4 t1 = generic_vec4(pc + 1), t2 = generic_vec4(pc + 2);  // a primitive's parameters");
    w.line("                vec4 t3 = generic_vec4(pc + 3), t4 = generic_vec4(pc + 4), t5 = generic_vec4(pc + 5);  // a move");
    w.line("                pc += int(op.y >> 8);");
    w.line("                uint code = op.x & 255u, effect = op.y & 3u, move = (op.y >> 2) & 7u;");
    w.line("                float value = uintBitsToFloat(op.z), scale = uintBitsToFloat(op.w);");
    w.line("                // The point: the one on top, or a chain's move of it (PUSH_POINT, a placed primitive).");
    w.line("                vec3 from = (move & " + code(kGenericFromFrame) + ") != 0u ? p0 : q0;");
    w.line("                vec3 point = (move & " + code(kGenericShift) + ") != 0u    ? from + t3.xyz");
    w.line("                             : (move & " + code(kGenericMatrix) + ") != 0u ? apply_similarity(from, t3, t4, t5)");
    w.line("                                                      : q0;");
    w.line("                if (code >= GENERIC_FIRST_NODE) {");
    w.line("                    float v = 0.0;");
    w.line("                    switch (code) {");
    const std::vector<NodeType>& rows = node_types();
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const NodeType& t = rows[r];
      std::string call;
      if (t.category == NodeCategory::Primitive)
        call = t.glsl_function + "(point" + generic_packed_arguments(t.params) + ")";
      else if (t.category == NodeCategory::Operation)
        call = t.glsl_function + (t.max_inputs == 1 ? "(s0" : "(s1, s0") + (t.params.empty() ? "" : ", value") + ")";
      else
        continue;
      w.line("                    case " + code(kGenericFirstNode + t.id) + ": v = " + call + "; break;  // " + t.name);
    }
    w.line("                    }");
    w.line("                    v *= scale;");
    w.line("                    if (effect == " + code(kCombineWith) + ") {  // a binary operation takes the primitive at once");
    w.line("                        float d = v;");
    w.line("                        switch (op.x >> 16) {");
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const NodeType& t = rows[r];
      if (t.category != NodeCategory::Operation || t.max_inputs == 1) continue;
      w.line("                        case " + code(kGenericFirstNode + t.id) + ": v = " + t.glsl_function + "(s0, d" +
             (t.params.empty() ? "" : ", value") + "); break;  // " + t.name);
    }
    w.line("                        }");
    w.line("                    } else if (effect == " + code(kPush) + ") {");
    w.line("                        s7 = s6; s6 = s5; s5 = s4; s4 = s3; s3 = s2; s2 = s1; s1 = s0;");
    w.line("                    } else if (effect == " + code(kCombine) + ") {  // the top two become one");
    w.line("                        s1 = s2; s2 = s3; s3 = s4; s4 = s5; s5 = s6; s6 = s7;");
    w.line("                    }");
    w.line("                    s0 = v;");
    w.line("                } else if (code == GENERIC_PUSH_POINT) {");
    w.line("                    q5 = q4; q4 = q3; q3 = q2; q2 = q1; q1 = q0; q0 = point;");
    w.line("                } else {  // POP_POINT");
    w.line("                    q0 = q1; q1 = q2; q2 = q3; q3 = q4; q4 = q5;");
    w.line("                    s0 *= scale;");
    w.line("                }");
    w.line("                if (pc >= end) {");
    w.line("                    break;");
    w.line("                }");
    w.line("            }");
    w.line("            if (taking && s0 < hit.distance) {");
    w.line("                hit.distance = s0;");
    w.line("                hit.object = object;");
    w.line("            }");
    w.line("            more = generic_next_object(pc, p0, planes, only, hit.distance, object, end, taking);");
    w.line("        } while (more);");
    w.line("    }");
    w.line("    return hit;");
    w.line("}");
  }

  void write_generic_materials(CodeWriter& w) {
    auto dispatch = [&](const std::string& signature, const std::string& fallback,
                        const std::function<std::string(const MaterialType&)>& call) {
      w.line(signature + " {");
      w.line("    if (!generic_is_object(object)) {");
      w.line("        return " + fallback + ";");
      w.line("    }");
      w.line("    uvec4 m = generic_object(object);");
      w.line("    int at = int(m.y);");
      w.line("    " + generic_material_values_read());
      w.line("    switch (m.x) {");
      const std::vector<MaterialType>& rows = material_types();
      for (const MaterialType& m : rows)
        w.line("    case " + std::to_string(m.id) + "u: return " + call(m) + ";  // " + m.name);
      w.line("    }");
      w.line("    return " + fallback + ";");
      w.line("}");
    };
    dispatch("ScatterResult scatter_material(int object, vec3 frame_position, vec3 normal, vec3 wo, bool inside, vec4 u)",
             "ScatterResult(vec3(0.0), normal, vec3(0.0), 0.0, false, true)", [](const MaterialType& t) {
               return t.glsl_function + "(normal, wo, inside, u" + generic_arguments(t.params) + ")";
             });
    dispatch("MaterialEval evaluate_material(int object, vec3 frame_position, vec3 normal, vec3 wo, vec3 wi, bool inside)",
             "MaterialEval(vec3(0.0), 0.0)", [](const MaterialType& t) {
               return t.name + "_evaluate(normal, wo, wi, inside" + generic_arguments(t.params) + ")";
             });
    // The albedo view shows the material's colour, its first parameter by convention.
    dispatch("vec3 material_albedo(int object)", "vec3(0.0)", [](const MaterialType& t) {
      return !t.params.empty() && t.params[0].kind == ParamKind::Vec3 ? std::string("generic_vec4(at).xyz")
                                                                      : std::string("vec3(0.5)");
    });
    w.line("int scene_light_count() {");
    w.line("    return generic_light_count();");
    w.line("}");
    w.line("SphereLight scene_light(int index) {");
    w.line("    return generic_light(index);");
    w.line("}");
    w.line("int light_of_object(int object) {");
    w.line("    return generic_light_of_object(object);");
    w.line("}");
  }

  Result<CompiledScene> write_generic() {
    CodeWriter w(kGeneratedName);
    std::set<std::string> written;
    write_head(w, written, "// The generic program of procsdf: the scene is data, in the block's array generic.",
               {"GL_KHR_shader_subgroup_vote"});
    w.line("#define PROCSDF_GENERIC_BASE " + std::to_string(generic_texel_));
    w.line("#define PROCSDF_GENERIC_END_OF_OBJECTS " + std::to_string(kGenericEndOfObjects) + "u");
    w.line("#define PROCSDF_GENERIC_PLANE " + float_literal(kGenericPlane));
    write_template(w, "generic_scene.glsl", written);
    write_template(w, "nodes/similarity.glsl", written);
    for (const NodeType& t : node_types())
      if (t.category == NodeCategory::Primitive || t.category == NodeCategory::Operation)
        write_template(w, t.glsl_template, written);
    if (options_.kind != KernelKind::Probe)
      for (const MaterialType& m : material_types()) write_template(w, m.glsl_template, written);
    write_frame_accessors(w);
    write_generic_field(w);
    w.line("SceneHit scene_map(vec3 p0) {");
    w.line("    return scene_field(p0, true, -1);");
    w.line("}");
    w.line("int scene_normal_object(int hit_object) {");
    w.line("    return generic_normal_object(hit_object);");
    w.line("}");
    write_plane_crossing(w);  // none: every plane is marched
    w.line(kRayWindowSignature + std::string(" {"));
    w.line("    return INFINITY;");
    w.line("}");
    w.line("void scene_ray_interval(vec3 origin, vec3 direction, out float t_enter, out float t_exit) {");
    w.line("    generic_ray_interval(origin, direction, t_enter, t_exit);");
    w.line("}");
    if (options_.kind != KernelKind::Probe) {
      write_generic_materials(w);
      write_template(w, "render_kernel.glsl", written);
    } else {
      write_template(w, "probe_kernel.glsl", written);
    }
    return finish(w);
  }

  ParamBlock pack() const {
    ParamBlock block(layout_);
    for (const PendingValue& v : values_) {
      switch (v.type) {
        case FieldType::Float: block.set_float(v.offset, float(v.value.x)); break;
        case FieldType::Int: block.set_int(v.offset, std::int32_t(v.value.x)); break;
        case FieldType::UInt: block.set_uint(v.offset, std::uint32_t(v.value.x)); break;
        case FieldType::Vec3: block.set_vec3(v.offset, float(v.value.x), float(v.value.y), float(v.value.z)); break;
        case FieldType::Vec4:
          block.set_vec4(v.offset, float(v.value.x), float(v.value.y), float(v.value.z), float(v.value.w));
          break;
      }
    }
    for (std::size_t t = 0; t < generic_.size(); ++t)
      for (std::size_t k = 0; k < 4; ++k) block.set_uint(16 * std::uint32_t(generic_texel_ + t) + 4 * std::uint32_t(k), generic_[t][k]);
    return block;
  }

  // A parameter as the function's signature takes it: one vec3, or its three components for
  // functions written for ProcSDF.
  static std::string split_argument(const ParamSpec& spec, const std::string& expression) {
    if (!spec.glsl_as_three_floats) return expression;
    return expression + ".x, " + expression + ".y, " + expression + ".z";
  }

  static std::string argument_list(const std::vector<ParamSpec>& specs, const std::vector<std::string>& fields) {
    std::string out;
    for (std::size_t i = 0; i < fields.size(); ++i) out += ", " + split_argument(specs[i], fields[i]);
    return out;
  }

  static std::string float_literal(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    std::string s = buf;
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }

  const Scene& scene_;
  const TypeRegistry& types_;
  std::unordered_map<std::string_view, int> node_indices_, material_indices_;
  GeneratorOptions options_;
  ParamLayout layout_;
  std::vector<PendingValue> values_;
  std::vector<Statement> statements_;
  std::vector<std::string> templates_;
  struct MaterialCalls {
    std::string scatter, evaluate, albedo;
  };
  struct Light {
    int object;
    std::string center, radius, radiance;
  };
  struct CustomUse {
    const CustomGlsl* code;
    std::vector<std::string> users;  // nodes and materials whose type it defines
  };
  std::vector<CustomUse> custom_uses_;
  std::vector<const MaterialType*> procsdf_materials_;
  std::vector<MaterialCalls> material_calls_;
  std::vector<Light> lights_;
  std::map<std::pair<int, int>, std::string> memo_;
  struct InstanceValue {
    FieldType type;
    glm::dvec4 value;
  };
  struct ObjectGroup {
    std::string signature;  // the code with placeholders, and the value types
    std::vector<Statement> statements;
    std::string distance;
    std::size_t stride;     // values per object
    std::vector<std::vector<InstanceValue>> rows;  // until laid out
    std::vector<FieldType> types;
    std::uint32_t texel = 0;  // the first texel of its array in the block
  };
  std::vector<ObjectGroup> object_groups_;
  std::uint32_t object_group_texel_ = 0, bvh_node_texel_ = 0;
  std::size_t bvh_size_ = 0;
  std::vector<InstanceValue>* instance_ = nullptr;  // while an instanced object is flattened
  bool scene_bounds_ = false;  // every object is bounded: rays march only inside the scene's sphere and box
  struct AnalyticPlane {
    int object;
    std::string field;  // vec4: the unit normal and the offset, in frame coordinates
  };
  std::vector<AnalyticPlane> planes_;
  bool object_loop_ = false;   // no culling and many objects: scene_map loops over all of them
  bool hierarchy_ = false;     // culling and many bounded objects: a hierarchy over them (bvh.glsl)
  bool normal_of_hit_object_ = false;  // culling: a normal is the hit object's gradient alone
  std::map<int, std::vector<std::string>> node_params_;
  std::map<std::pair<int, bool>, std::array<std::string, 4>> chain_fields_;
  int next_value_ = 0;
  int next_point_ = kWorldPoint + 1;
  // The generic program: its texels, where they start in the block, the stacks' depths while an
  // object is written, and the causes already reported.
  std::vector<Texel> generic_;
  std::size_t generic_texel_ = 0;
  // A chain of transforms carried down to the primitives below it (generic_carries), and whether
  // it is at the top of its object.
  const TransformChain* generic_carried_ = nullptr;
  bool generic_carried_world_ = false;
  int generic_distances_ = 0, generic_chains_ = 0;
  std::set<std::string> generic_errors_;
  glm::dvec3 frame_origin_{0.0};
  Diagnostics errors_;
};

}  // namespace

Result<CompiledScene> compile_scene(const Scene& scene, const GeneratorOptions& options) {
  Diagnostics problems = validate_scene(scene);
  if (!problems.empty()) return problems;
  return Generator(scene, options).run();
}

Result<ParamBlock> pack_parameters(const Scene& scene, const CompiledScene& compiled) {
  // Generating is cheap (microseconds for hundreds of nodes); the point is that equal structure
  // gives equal source, which the hash check confirms, so only the values move.
  Result<CompiledScene> fresh = compile_scene(scene, GeneratorOptions{compiled.kind, compiled.generic});
  if (!fresh) return fresh.errors();
  if (fresh->source_hash != compiled.source_hash)
    return make_error("the scene's structure changed; it needs a new program, not a parameter update",
                      scene.source_file);
  return std::move(fresh->params);
}

}  // namespace procsdf
