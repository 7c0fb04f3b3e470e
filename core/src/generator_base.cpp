// See generator_base.h.
#include "generator_base.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "procsdf/glsl_templates.h"

namespace procsdf {

std::string identifier_part(const std::string& name) {
  std::string out;
  for (char c : name) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  return out;
}

std::string float_literal(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string split_argument(const ParamSpec& spec, const std::string& expression) {
  if (!spec.glsl_as_three_floats) return expression;
  return expression + ".x, " + expression + ".y, " + expression + ".z";
}

std::string argument_list(const std::vector<ParamSpec>& specs, const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) out += ", " + split_argument(specs[i], fields[i]);
  return out;
}

std::string texel_fetch(std::uint32_t texel, const std::string& index) {
  return "uintBitsToFloat(" + texel_words(std::to_string(texel) + " + " + index) + ")";
}

std::string texel_words(const std::string& index) { return "texelFetch(param_texels, " + index + ")"; }

namespace {

// A single value of the block, read through the texel view: its words of its texel.
std::string block_value(const ParamField& f) {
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

// An extent (a radius, a box's half-size) about a frame-relative centre, grown by room for
// float rounding of the centre and of the object's own evaluation.
template <typename Extent>
Extent with_rounding_room(const Extent& extent, const glm::dvec3& center) {
  return extent * (1 + 1e-5) + Extent(1e-6 * glm::length(center));
}

}  // namespace

std::size_t ObjectPlan::plane_count() const {
  return std::size_t(std::count_if(planes.begin(), planes.end(), [](const auto& p) { return p.has_value(); }));
}

GeneratorBase::GeneratorBase(const Scene& scene, const GeneratorOptions& options)
    : scene_(scene), types_(scene.registry()), options_(options) {
  // Names to indices once: Scene::node_index scans, which made 100,000 nodes quadratic.
  for (std::size_t i = 0; i < scene.nodes.size(); ++i) node_indices_.emplace(scene.nodes[i].name, int(i));
  for (std::size_t i = 0; i < scene.materials.size(); ++i) material_indices_.emplace(scene.materials[i].name, int(i));
}

int GeneratorBase::index_of(const std::string& name) const {
  const auto it = node_indices_.find(name);
  return it == node_indices_.end() ? -1 : it->second;
}

const Node* GeneratorBase::node_named(const std::string& name) const {
  const int i = index_of(name);
  return i < 0 ? nullptr : &scene_.nodes[std::size_t(i)];
}

// ---- the parameter block ----

// The expression is the private copy g_<name>, which scene_load_params fills once per invocation
// from the block's texel view (see write_head, and interface.glsl). A private copy is a register:
// reading the block where the values are used, at every step of the march, is several times
// slower on lavapipe, which reads memory lane by lane (docs/PERFORMANCE.md). Arrays (the
// hierarchy, instanced objects) are read where used, by index (texel_fetch).
std::string GeneratorBase::field(const std::string& name, FieldType type, glm::dvec4 value) {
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

std::string GeneratorBase::field(const std::string& name, const glm::dvec3& v) {
  return field(name, FieldType::Vec3, glm::dvec4(v, 0));
}

std::string GeneratorBase::field(const std::string& name, double v) {
  return field(name, FieldType::Float, glm::dvec4(v, 0, 0, 0));
}

std::string GeneratorBase::param_expression(const std::string& prefix, const ParamSpec& spec, const ParamValue& v) {
  const std::string name = prefix + "_" + identifier_part(spec.name);
  return spec.kind == ParamKind::Vec3 ? field(name, v.v) : field(name, v.v.x);
}

void GeneratorBase::add_frame_fields() {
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

// A bounding sphere as a block value: its centre relative to frame_origin, its radius with room
// for float rounding of the centre and of the object's own evaluation.
BoundingSphere GeneratorBase::frame_sphere(BoundingSphere s) const {
  s.center -= frame_origin_;
  s.radius = with_rounding_room(s.radius, s.center);
  return s;
}

// A bounding box relative to frame_origin, with the room for rounding a sphere's radius has.
BoundingBox GeneratorBase::frame_box(const BoundingBox& world) const {
  const glm::dvec3 center = world.center() - frame_origin_;
  const glm::dvec3 half = with_rounding_room(world.half_size(), center);
  return {center - half, center + half};
}

std::string GeneratorBase::sphere_field(const std::string& name, const BoundingSphere& world) {
  const BoundingSphere s = frame_sphere(world);
  return field(name, FieldType::Vec4, glm::dvec4(s.center, s.radius));
}

// ---- reading the graph ----

std::array<glm::dvec4, 3> GeneratorBase::TransformChain::rows() const {
  const glm::dmat3 m = to_local.scale * to_local.rotation;
  std::array<glm::dvec4, 3> out;
  for (int r = 0; r < 3; ++r) out[std::size_t(r)] = glm::dvec4(m[0][r], m[1][r], m[2][r], to_local.translation[r]);
  return out;
}

FoldChain GeneratorBase::fold_chain_below(int top, const std::function<bool(int)>& ends) const {
  return fold_chain(
      top,
      [&](int i) {
        const Node& n = scene_.nodes[std::size_t(i)];
        return is_fold_link(types_.find_node_type(n.type), n) && !(ends && ends(i));
      },
      [&](int i) { return index_of(scene_.nodes[std::size_t(i)].inputs[0]); });
}

GeneratorBase::TransformChain GeneratorBase::transform_chain(int top, bool from_frame) {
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

// The node under an object's chain of built-in transforms (similarities), and the chain's motion
// from that node's space to the world; nullptr where the chain is broken.
const Node* GeneratorBase::under_similarities(const Node& object, Similarity& motion) const {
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
std::optional<glm::dvec4> GeneratorBase::analytic_plane(const Node& object) const {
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
// similarities) is a sphere light the integrator can sample directly: its frame-relative centre,
// radius and radiance, or none.
std::optional<GeneratorBase::SphereLightValues> GeneratorBase::sphere_light(const Node& object,
                                                                            const Material& material) const {
  if (material.type != "emissive") return std::nullopt;
  Similarity motion;
  const Node* cursor = under_similarities(object, motion);
  if (!cursor || cursor->type != "sphere") return std::nullopt;
  const MaterialType& emissive = *types_.find_material_type("emissive");
  const glm::dvec3 radiance = material.params[std::size_t(emissive.param_index("color"))].v *
                              material.params[std::size_t(emissive.param_index("strength"))].v.x;
  return SphereLightValues{motion.apply(glm::dvec3(0)) - frame_origin_, motion.scale * cursor->params[0].v.x, radiance};
}

// The index of an object's material, or -1, reported.
int GeneratorBase::material_of(const Node& object) {
  const auto found = material_indices_.find(object.params[0].text);
  if (found != material_indices_.end()) return found->second;
  errors_.push_back(make_error("unknown material '" + object.params[0].text + "'", scene_.source_file, object.line,
                               object.name));
  return -1;
}

bool GeneratorBase::objects_known() {
  bool known = true;
  for (const std::string& name : scene_.objects)
    if (index_of(name) < 0) {
      errors_.push_back(make_error("objects names an unknown node", scene_.source_file, 0, name));
      known = false;
    }
  return known;
}

ObjectPlan GeneratorBase::plan_objects() const {
  const std::size_t n = scene_.objects.size();
  ObjectPlan plan;
  plan.culled = options_.kind == KernelKind::Render && scene_.render.culling;
  if (plan.culled) plan.bounds = object_bounds(scene_);
  plan.bounds.resize(n);
  plan.planes.resize(n);
  if (plan.culled)
    for (std::size_t i = 0; i < n; ++i) plan.planes[i] = analytic_plane(scene_.nodes[std::size_t(index_of(scene_.objects[i]))]);
  for (std::size_t i = 0; i < n; ++i)
    if (!plan.bounds[i] && plan.planes[i]) plan.order.push_back(i);
  for (std::size_t i = 0; i < n; ++i)
    if (!plan.bounds[i] && !plan.planes[i]) plan.order.push_back(i);
  for (std::size_t i = 0; i < n; ++i)
    if (plan.bounds[i]) {
      plan.order.push_back(i);
      plan.bounded.push_back(i);
    }
  if (!plan.bounded.empty() && plan.bounded.size() + plan.plane_count() == n) {
    Bounds all = *plan.bounds[plan.bounded[0]];
    for (std::size_t i : plan.bounded) all = enclose(all, *plan.bounds[i]);
    plan.scene_bounds = all;
  }
  return plan;
}

// ---- writing ----

void GeneratorBase::write_template(CodeWriter& w, const std::string& name, std::set<std::string>& written) {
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
void GeneratorBase::write_head(CodeWriter& w, std::set<std::string>& written, const std::string& comment,
                               const std::vector<std::string>& extensions) {
  w.line("#version 460");
  w.line("#extension GL_GOOGLE_cpp_style_line_directive : require");
  w.line("#extension GL_KHR_shader_subgroup_arithmetic : require");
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
void GeneratorBase::write_frame_accessors(CodeWriter& w) {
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

// Where a ray first comes within the hit threshold of an analytic plane (see analytic_plane),
// where it crosses that plane, and whether it starts outside every such plane's half-space:
// meet_plane (bounds.glsl) for each plane, or the generic program's table of them.
void GeneratorBase::write_plane_crossing(CodeWriter& w, const std::vector<AnalyticPlane>& planes) {
  w.line("bool scene_plane_crossing(vec3 origin, vec3 direction, float footprint, float min_distance, out float t_near,");
  w.line("                          out float t_surface, out int object) {");
  w.line("    t_near = INFINITY;");
  w.line("    t_surface = INFINITY;");
  w.line("    object = -1;");
  w.line("    bool outside = true;");
  if (options_.generic) {
    w.line("    generic_meet_planes(origin, direction, footprint, min_distance, t_near, t_surface, object, outside);");
  }
  for (const AnalyticPlane& plane : planes) {
    w.line("    meet_plane(" + plane.field + ", " + std::to_string(plane.object) +
           ", origin, direction, footprint, min_distance, t_near, t_surface, object, outside);");
  }
  w.line("    return outside;");
  w.line("}");
}

Result<CompiledScene> GeneratorBase::finish(CodeWriter& w, const std::vector<Texel>& texels, std::size_t texel_at) {
  if (!errors_.empty()) return errors_;
  CompiledScene out;
  out.kind = options_.kind;
  out.generic = options_.generic;
  out.source_name = kGeneratedName;
  out.source = w.take_source();
  out.line_origins = w.take_origins();
  out.layout = layout_;
  out.params = pack(texels, texel_at);
  out.source_hash = structure_hash(out.source);  // without the #line markers
  return out;
}

ParamBlock GeneratorBase::pack(const std::vector<Texel>& texels, std::size_t texel_at) const {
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
  for (std::size_t t = 0; t < texels.size(); ++t)
    for (std::size_t k = 0; k < 4; ++k) block.set_uint(16 * std::uint32_t(texel_at + t) + 4 * std::uint32_t(k), texels[t][k]);
  for (const auto& [offset, words] : words_)
    for (std::size_t k = 0; k < words.size(); ++k) block.set_uint(offset + 4 * std::uint32_t(k), words[k]);
  return block;
}

}  // namespace procsdf
