// The rows of the node and material table, with each type's CPU function in double precision.
// Each CPU function mirrors the GLSL function in the row's template line for line, so the every-node
// test can hold the GPU to the CPU at random points.
#include "procsdf/node_table.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace procsdf {
namespace {

using glm::dvec2;
using glm::dvec3;

constexpr double kPi = 3.14159265358979323846;
double radians(double degrees) { return degrees * (kPi / 180.0); }

ParamSpec float_param(std::string name, double def, double min, double max, std::string doc) {
  return ParamSpec{std::move(name), ParamKind::Float, dvec3(def, 0, 0), min, max, std::move(doc)};
}
// A parameter with the range of values scenes typically give it, which the tests sample.
ParamSpec typically(ParamSpec spec, double lo, double hi) {
  spec.typical_min = lo;
  spec.typical_max = hi;
  return spec;
}
ParamSpec vec3_param(std::string name, dvec3 def, double min, double max, std::string doc,
                     bool nonzero = false) {
  return ParamSpec{std::move(name), ParamKind::Vec3, def, min, max, std::move(doc), nonzero};
}

constexpr double kBig = 1e6;  // lengths beyond this are not meaningful in float on the device

double sd_sphere(const dvec3& p, const ParamValues& v) { return glm::length(p) - v[0].v.x; }

double sd_box(const dvec3& p, const ParamValues& v) {
  const dvec3 q = glm::abs(p) - 0.5 * v[0].v;
  return glm::length(glm::max(q, 0.0)) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
}

double sd_round_box(const dvec3& p, const ParamValues& v) {
  const dvec3 b = 0.5 * v[0].v;
  const double r = std::min(v[1].v.x, std::min(b.x, std::min(b.y, b.z)));
  const dvec3 q = glm::abs(p) - b + r;
  return glm::length(glm::max(q, 0.0)) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0) - r;
}

double sd_box_frame(const dvec3& p0, const ParamValues& v) {
  const dvec3 b = 0.5 * v[0].v;
  const double e = std::min(v[1].v.x, std::min(b.x, std::min(b.y, b.z)));
  const dvec3 p = glm::abs(p0) - b;
  const dvec3 q = glm::abs(p + e) - e;
  auto part = [](const dvec3& a) {
    return glm::length(glm::max(a, 0.0)) + std::min(std::max(a.x, std::max(a.y, a.z)), 0.0);
  };
  return std::min(std::min(part(dvec3(p.x, q.y, q.z)), part(dvec3(q.x, p.y, q.z))),
                  part(dvec3(q.x, q.y, p.z)));
}

double sd_torus(const dvec3& p, const ParamValues& v) {
  const dvec2 q(glm::length(dvec2(p.x, p.z)) - v[0].v.x, p.y);
  return glm::length(q) - v[1].v.x;
}

// Cone with its base disc on y = 0 and its apex at y = height (exact distance).
double sd_cone(const dvec3& p0, const ParamValues& v) {
  const double angle = radians(v[0].v.x), h = v[1].v.x;
  const dvec3 p(p0.x, p0.y - h, p0.z);
  const dvec2 q = h * dvec2(std::tan(angle), -1.0);
  const dvec2 w(glm::length(dvec2(p.x, p.z)), p.y);
  const dvec2 a = w - q * std::clamp(glm::dot(w, q) / glm::dot(q, q), 0.0, 1.0);
  const dvec2 b = w - q * dvec2(std::clamp(w.x / q.x, 0.0, 1.0), 1.0);
  const double k = q.y < 0 ? -1.0 : 1.0;
  const double d = std::min(glm::dot(a, a), glm::dot(b, b));
  const double s = std::max(k * (w.x * q.y - w.y * q.x), k * (w.y - q.y));
  return std::sqrt(d) * (s < 0 ? -1.0 : 1.0);
}

double sd_capsule(const dvec3& p, const ParamValues& v) {
  const dvec3 pa = p - v[0].v, ba = v[1].v - v[0].v;
  const double bb = glm::dot(ba, ba);
  const double h = bb > 0 ? std::clamp(glm::dot(pa, ba) / bb, 0.0, 1.0) : 0.0;
  return glm::length(pa - ba * h) - v[2].v.x;
}

double sd_cylinder(const dvec3& p, const ParamValues& v) {
  const dvec3 a = v[0].v, b = v[1].v;
  const double r = v[2].v.x;
  const dvec3 ba = b - a, pa = p - a;
  const double baba = glm::dot(ba, ba), paba = glm::dot(pa, ba);
  const double x = glm::length(pa * baba - ba * paba) - r * baba;
  const double y = std::abs(paba - baba * 0.5) - baba * 0.5;
  const double x2 = x * x, y2 = y * y * baba;
  const double d =
      std::max(x, y) < 0.0 ? -std::min(x2, y2) : ((x > 0.0 ? x2 : 0.0) + (y > 0.0 ? y2 : 0.0));
  return (d < 0 ? -1.0 : 1.0) * std::sqrt(std::abs(d)) / baba;
}

double sd_plane(const dvec3& p, const ParamValues& v) {
  return glm::dot(p, glm::normalize(v[0].v)) - v[1].v.x;
}

double smooth_min(double a, double b, double k) {
  if (k <= 0.0) return std::min(a, b);
  const double h = std::clamp(0.5 + 0.5 * (b - a) / k, 0.0, 1.0);
  return b + (a - b) * h - k * h * (1.0 - h);
}

// n-ary operations fold left over their inputs, exactly as the generated GLSL does.
template <class F>
CpuOperation fold(F f) {
  return [f](std::span<const double> in, const ParamValues& v) {
    double acc = in[0];
    for (std::size_t i = 1; i < in.size(); ++i) acc = f(acc, in[i], v);
    return acc;
  };
}

Similarity rotation_about(const dvec3& axis, double degrees) {
  Similarity s;
  s.rotation = glm::dmat3(glm::rotate(glm::dmat4(1.0), radians(degrees), glm::normalize(axis)));
  return s;
}

std::vector<NodeType> build_node_types() {
  std::vector<NodeType> t;
  // Each builder takes everything its category needs: the CPU twin and how the type is bounded.
  auto primitive = [&](std::uint32_t id, std::string name, std::vector<ParamSpec> params, CpuPrimitive f,
                       PrimitiveBounds bounds, std::string doc, bool exact = true) {
    NodeType n;
    n.id = id;
    n.name = name;
    n.category = NodeCategory::Primitive;
    n.params = std::move(params);
    n.glsl_template = "nodes/" + name + ".glsl";
    n.glsl_function = "sdf_" + name;
    n.cpu_primitive = std::move(f);
    n.primitive_bounds = std::move(bounds);
    n.exact_distance = exact;
    n.doc = std::move(doc);
    t.push_back(std::move(n));
  };
  auto operation = [&](std::uint32_t id, std::string name, int min_in, int max_in, std::vector<ParamSpec> params,
                       CpuOperation f, OperationBounds bounds, bool commutes_with_scale, std::string doc, bool exact) {
    NodeType n;
    n.id = id;
    n.name = name;
    n.category = NodeCategory::Operation;
    n.min_inputs = min_in;
    n.max_inputs = max_in;
    n.params = std::move(params);
    n.glsl_template = "nodes/" + name + ".glsl";
    n.glsl_function = "op_" + name;
    n.cpu_operation = std::move(f);
    n.operation_bounds = std::move(bounds);
    n.commutes_with_scale = commutes_with_scale;
    n.exact_distance = exact;
    n.doc = std::move(doc);
    t.push_back(std::move(n));
  };
  auto transform = [&](std::uint32_t id, std::string name, TransformKind kind, std::vector<ParamSpec> params,
                       CpuTransform f, std::string doc) {
    NodeType n;
    n.id = id;
    n.name = name;
    n.transform_kind = kind;
    n.category = NodeCategory::Transform;
    n.min_inputs = n.max_inputs = 1;
    n.params = std::move(params);
    // Built-in transforms are similarities: the generator composes each chain of them on the CPU
    // into one matrix, applied by a single function.
    n.glsl_template = "nodes/similarity.glsl";
    n.glsl_function = "apply_similarity";
    n.cpu_transform = std::move(f);
    n.doc = std::move(doc);
    t.push_back(std::move(n));
  };

  const auto length = [](std::string name, double def, std::string doc) {
    return float_param(std::move(name), def, 0.0, kBig, std::move(doc));
  };
  const auto point = [](std::string name, dvec3 def, std::string doc) {
    return vec3_param(std::move(name), def, -kBig, kBig, std::move(doc));
  };

  // A sphere, and the box around it: for shapes whose box is no tighter.
  const auto ball = [](const dvec3& center, double radius) {
    return Bounds{BoundingSphere{center, radius}, BoundingBox{center - radius, center + radius}};
  };
  // A box's shapes: the half-size of `size` (parameter 0) bounds them all.
  const PrimitiveBounds box_bounds = [](const ParamValues& v) -> std::optional<Bounds> {
    const dvec3 half = 0.5 * v[0].v;
    return Bounds{BoundingSphere{dvec3(0), glm::length(half)}, BoundingBox{-half, half}};
  };

  primitive(0, "sphere", {length("radius", 1, "radius")}, sd_sphere,
            [ball](const ParamValues& v) -> std::optional<Bounds> { return ball(dvec3(0), v[0].v.x); },
            "A sphere at the origin.");
  primitive(1, "box", {typically(vec3_param("size", dvec3(1), 0.0, kBig, "full edge lengths"), 0.3, 1.5)}, sd_box, box_bounds,
            "An axis-aligned box centred at the origin.");
  primitive(2, "round_box",
            {typically(vec3_param("size", dvec3(1), 0.0, kBig, "full edge lengths, rounding included"), 0.3, 1.5),
             length("radius", 0.1, "edge rounding radius, at most half the smallest edge")},
            sd_round_box, box_bounds, "A box with rounded edges; its outer size is `size`.");
  primitive(3, "box_frame",
            {typically(vec3_param("size", dvec3(1), 0.0, kBig, "full edge lengths"), 0.3, 1.5),
             length("thickness", 0.05, "edge bar thickness, at most half the smallest edge")},
            sd_box_frame, box_bounds, "The edges of a box.");
  primitive(4, "torus",
            {float_param("major_radius", 1, -kBig, kBig,
                         "radius of the ring's centre line; below 0 a lens about the y axis, as ProcSDF's torus drew it"),
             length("minor_radius", 0.25, "radius of the tube")},
            sd_torus,
            [](const ParamValues& v) -> std::optional<Bounds> {
              const double r = v[1].v.x, outer = std::abs(v[0].v.x) + r;
              return Bounds{BoundingSphere{dvec3(0), outer}, BoundingBox{dvec3(-outer, -r, -outer), dvec3(outer, r, outer)}};
            },
            "A ring around the y axis, in the xz plane.");
  primitive(5, "cone",
            {typically(float_param("angle", 30, 0.01, 89.9, "half-angle at the apex, degrees"), 10, 80),
             typically(float_param("height", 1, 1e-6, kBig, "apex height above the base"), 0.3, 1.5)},
            sd_cone,
            [](const ParamValues& v) -> std::optional<Bounds> {
              // apex at (0, height, 0), base of radius height * tan(angle) at y = 0
              const double h = v[1].v.x;
              const double base = h * std::tan(v[0].v.x * 3.14159265358979323846 / 180.0);
              return Bounds{BoundingSphere{dvec3(0, 0.5 * h, 0), std::sqrt(base * base + 0.25 * h * h)},
                            BoundingBox{dvec3(-base, 0, -base), dvec3(base, h, base)}};
            },
            "A solid cone: base disc on y = 0, apex at y = height.");
  // A segment from a to b (parameters 0 and 1) thickened by the radius (parameter 2): the sphere
  // about its middle reaches the ends' caps (a capsule) or the caps' rims (a cylinder).
  const auto segment_bounds = [](bool round_ends) {
    return [round_ends](const ParamValues& v) -> std::optional<Bounds> {
      const dvec3 a = v[0].v, b = v[1].v;
      const double half = 0.5 * glm::length(b - a), r = v[2].v.x;
      const double radius = round_ends ? half + r : std::sqrt(half * half + r * r);
      return Bounds{BoundingSphere{0.5 * (a + b), radius}, BoundingBox{glm::min(a, b) - r, glm::max(a, b) + r}};
    };
  };
  primitive(6, "capsule",
            {point("a", dvec3(0, -0.5, 0), "first end"), point("b", dvec3(0, 0.5, 0), "second end"),
             length("radius", 0.25, "radius")},
            sd_capsule, segment_bounds(true), "A segment from a to b, thickened by radius.");
  primitive(7, "cylinder",
            {point("a", dvec3(0, -0.5, 0), "centre of the first cap"),
             point("b", dvec3(0, 0.5, 0), "centre of the second cap; must differ from a"),
             length("radius", 0.5, "radius")},
            sd_cylinder, segment_bounds(false), "A capped cylinder from a to b.");
  t.back().check_params = [](const ParamValues& v) {
    return glm::length(v[1].v - v[0].v) > 0.0 ? std::string()
                                              : std::string("a cylinder's ends a and b must differ");
  };
  primitive(24, "hex_prism",
            {length("radius", 0.5, "distance from the axis to the flat sides"),
             typically(length("height", 1, "full length along the z axis"), 0.3, 1.5)},
            [](const dvec3& p0, const ParamValues& v) {  // sdHexPrism, after Inigo Quilez
              const double r = v[0].v.x, half = 0.5 * v[1].v.x;
              const dvec3 k(-0.8660254037844386, 0.5, 0.5773502691896258);  // -cos 30, sin 30, tan 30
              dvec3 p = glm::abs(p0);
              const double fold = 2.0 * std::min(k.x * p.x + k.y * p.y, 0.0);
              p.x -= fold * k.x;
              p.y -= fold * k.y;
              const double side = p.y - r;
              const glm::dvec2 d(glm::length(glm::dvec2(p.x - std::clamp(p.x, -k.z * r, k.z * r), side)) *
                                     (side > 0.0 ? 1.0 : side < 0.0 ? -1.0 : 0.0),
                                 p.z - half);
              return std::min(std::max(d.x, d.y), 0.0) + glm::length(glm::max(d, 0.0));
            },
            [](const ParamValues& v) -> std::optional<Bounds> {
              const double r = v[0].v.x, corner = r / 0.8660254037844386, half = 0.5 * v[1].v.x;
              return Bounds{BoundingSphere{dvec3(0), std::sqrt(corner * corner + half * half)},
                            BoundingBox{dvec3(-corner, -r, -half), dvec3(corner, r, half)}};
            },
            "A hexagonal prism along the z axis, its corners on the x axis.");
  primitive(8, "plane",
            {vec3_param("normal", dvec3(0, 1, 0), -kBig, kBig, "normal (normalised on use)", true),
             float_param("offset", 0, -kBig, kBig, "signed distance of the plane from the origin")},
            sd_plane, [](const ParamValues&) -> std::optional<Bounds> { return std::nullopt; },  // unbounded
            "The half-space below a plane: dot(p, normal) <= offset.");

  const double kMaxK = kBig;
  using Kind = OperationBounds::Kind;
  const auto k_over_4 = [](const ParamValues& v) { return 0.25 * v[0].v.x; };  // the smooth minimum's reach
  const auto first_param = [](const ParamValues& v) { return v[0].v.x; };
  operation(9, "union", 2, -1, {}, fold([](double a, double b, const ParamValues&) {
              return std::min(a, b);
            }), {Kind::Enclose, nullptr}, true, "The union of its inputs.", true);
  operation(10, "intersection", 2, -1, {}, fold([](double a, double b, const ParamValues&) {
              return std::max(a, b);
            }), {Kind::Common, nullptr}, true, "The intersection of its inputs (a bound).", false);
  operation(11, "subtraction", 2, 2, {}, fold([](double a, double b, const ParamValues&) {
              return std::max(a, -b);
            }), {Kind::FirstInput, nullptr}, true, "inputs [a, b]: a minus b (a bound).", false);
  const ParamSpec k = float_param("k", 0.25, 0.0, kMaxK, "blend radius; 0 is the sharp operation");
  // The polynomial smooth minimum lies at most k/4 below the minimum: a smooth union's surface
  // moves out by at most that. A smooth intersection or subtraction lies at or above the maximum.
  operation(12, "smooth_union", 2, -1, {k}, fold([](double a, double b, const ParamValues& v) {
              return smooth_min(a, b, v[0].v.x);
            }), {Kind::Enclose, k_over_4}, false, "A union whose seams are blended over k.", false);
  operation(13, "smooth_intersection", 2, -1, {k}, fold([](double a, double b, const ParamValues& v) {
              return -smooth_min(-a, -b, v[0].v.x);
            }), {Kind::Common, nullptr}, false, "An intersection whose seams are blended over k.", false);
  operation(14, "smooth_subtraction", 2, 2, {k}, fold([](double a, double b, const ParamValues& v) {
              return -smooth_min(-a, b, v[0].v.x);
            }), {Kind::FirstInput, nullptr}, false, "inputs [a, b]: a minus b, blended over k.", false);
  // Both move the surface out by their one parameter.
  operation(15, "round", 1, 1, {length("radius", 0.1, "how far the surface grows")},
            [](std::span<const double> in, const ParamValues& v) { return in[0] - v[0].v.x; },
            {Kind::FirstInput, first_param}, false, "Grows its input by radius, rounding its edges.", false);
  operation(16, "onion", 1, 1, {length("thickness", 0.05, "half the shell's thickness")},
            [](std::span<const double> in, const ParamValues& v) {
              return std::abs(in[0]) - v[0].v.x;
            },
            {Kind::FirstInput, first_param}, false, "A shell around its input's surface.", false);

  transform(17, "translate", TransformKind::Translation, {point("offset", dvec3(0), "displacement")},
            [](const ParamValues& v) {
              Similarity s;
              s.translation = v[0].v;
              return s;
            },
            "Moves its input by offset.");
  transform(18, "rotate_x", TransformKind::Rotation, {typically(float_param("degrees", 0, -1e6, 1e6, "angle about +x, right-handed"), -80, 80)},
            [](const ParamValues& v) { return rotation_about(dvec3(1, 0, 0), v[0].v.x); },
            "Rotates its input about the x axis.");
  transform(19, "rotate_y", TransformKind::Rotation, {typically(float_param("degrees", 0, -1e6, 1e6, "angle about +y, right-handed"), -80, 80)},
            [](const ParamValues& v) { return rotation_about(dvec3(0, 1, 0), v[0].v.x); },
            "Rotates its input about the y axis.");
  transform(20, "rotate_z", TransformKind::Rotation, {typically(float_param("degrees", 0, -1e6, 1e6, "angle about +z, right-handed"), -80, 80)},
            [](const ParamValues& v) { return rotation_about(dvec3(0, 0, 1), v[0].v.x); },
            "Rotates its input about the z axis.");
  transform(21, "rotate", TransformKind::Rotation,
            {vec3_param("axis", dvec3(0, 1, 0), -kBig, kBig, "rotation axis (normalised)", true),
             typically(float_param("degrees", 0, -1e6, 1e6, "angle, right-handed about axis"), -80, 80)},
            [](const ParamValues& v) { return rotation_about(v[0].v, v[1].v.x); },
            "Rotates its input about an axis through the origin.");
  transform(22, "scale", TransformKind::Scale, {typically(float_param("factor", 1, 1e-6, 1e6, "uniform scale factor"), 0.3, 1.5)},
            [](const ParamValues& v) {
              Similarity s;
              s.scale = v[0].v.x;
              return s;
            },
            "Scales its input uniformly about the origin.");

  NodeType object;
  object.id = 23;
  object.name = "object";
  object.category = NodeCategory::Object;
  object.min_inputs = object.max_inputs = 1;
  object.params = {ParamSpec{"material", ParamKind::Name, dvec3(0), 0, 0, "name of a material"}};
  object.doc = "Gives its input shape a material; `objects` lists the object nodes of the scene.";
  t.push_back(std::move(object));
  return t;
}

std::vector<MaterialType> build_material_types() {
  std::vector<MaterialType> t;
  auto material = [&](std::uint32_t id, std::string name, std::vector<ParamSpec> params, std::string doc) {
    MaterialType m;
    m.id = id;
    m.name = name;
    m.params = std::move(params);
    m.glsl_template = "materials/" + name + ".glsl";
    m.glsl_function = name + "_scatter";
    m.doc = std::move(doc);
    t.push_back(std::move(m));
  };
  const auto color = [](dvec3 def) {
    return vec3_param("color", def, 0.0, 1.0, "linear RGB in [0, 1]");
  };
  material(0, "diffuse", {color(dvec3(0.8))}, "Lambertian reflection, cosine-weighted sampling.");
  material(1, "metal",
           {color(dvec3(0.9)), float_param("roughness", 0, 0.0, 1.0, "0 is a perfect mirror")},
           "A conductor: a mirror at roughness 0.");
  material(2, "dielectric",
           {color(dvec3(1)), float_param("ior", 1.5, 1.0, 10.0, "index of refraction"),
            float_param("roughness", 0, 0.0, 1.0, "0 is smooth glass")},
           "Glass-like: refraction and Fresnel reflection; color tints transmission.");
  material(3, "emissive",
           {color(dvec3(1)), float_param("strength", 1, 0.0, 1e6, "multiplies color")},
           "A light: emits color x strength and reflects nothing.");
  return t;
}

template <class Row>
int index_of(const std::vector<ParamSpec>& params, std::string_view name) {
  for (std::size_t i = 0; i < params.size(); ++i)
    if (params[i].name == name) return int(i);
  return -1;
}

}  // namespace

const char* category_name(NodeCategory category) {
  switch (category) {
    case NodeCategory::Primitive: return "primitive";
    case NodeCategory::Operation: return "operation";
    case NodeCategory::Transform: return "transform";
    case NodeCategory::Object: return "object";
  }
  return "?";
}

Similarity Similarity::then(const Similarity& outer) const {
  Similarity r;
  r.rotation = outer.rotation * rotation;
  r.scale = outer.scale * scale;
  r.translation = outer.apply(translation);
  return r;
}

Similarity Similarity::inverse() const {
  Similarity r;
  r.rotation = glm::transpose(rotation);
  r.scale = 1.0 / scale;
  r.translation = -(r.scale * (r.rotation * translation));
  return r;
}

const ParamSpec* NodeType::find_param(std::string_view p) const {
  const int i = param_index(p);
  return i < 0 ? nullptr : &params[i];
}
int NodeType::param_index(std::string_view p) const { return index_of<NodeType>(params, p); }
const ParamSpec* MaterialType::find_param(std::string_view p) const {
  const int i = param_index(p);
  return i < 0 ? nullptr : &params[i];
}
int MaterialType::param_index(std::string_view p) const { return index_of<MaterialType>(params, p); }

const std::vector<NodeType>& node_types() {
  static const std::vector<NodeType> table = build_node_types();
  return table;
}

const NodeType* find_node_type(std::string_view name) {
  for (const NodeType& t : node_types())
    if (t.name == name) return &t;
  return nullptr;
}

const std::vector<MaterialType>& material_types() {
  static const std::vector<MaterialType> table = build_material_types();
  return table;
}

const MaterialType* find_material_type(std::string_view name) {
  for (const MaterialType& t : material_types())
    if (t.name == name) return &t;
  return nullptr;
}

std::string known_node_type_names() {
  std::string out;
  for (const NodeType& t : node_types()) out += (out.empty() ? "" : ", ") + t.name;
  return out;
}

std::string known_material_type_names() {
  std::string out;
  for (const MaterialType& t : material_types()) out += (out.empty() ? "" : ", ") + t.name;
  return out;
}

}  // namespace procsdf
