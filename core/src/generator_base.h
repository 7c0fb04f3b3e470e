// What both back-ends of the generator share (see generator.h): the scene's names to indices,
// the parameter block and its values, the frame's fields, the reading of the graph that does not
// flatten it (transform chains, analytic planes, sphere lights, materials), the object plan, and
// the shader's head and end. The per-scene kernel (generator_scene_kernel.cpp, over
// generator_flattening.h) and the generic program (generic_program.cpp) each build on it.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "code_writer.h"
#include "graph_folds.h"
#include "procsdf/bounds.h"
#include "procsdf/generator.h"

namespace procsdf {

// The source name glslang reports for the generator's own lines.
inline constexpr const char* kGeneratedName = "generated";

// A node or material name as part of a GLSL identifier.
std::string identifier_part(const std::string& name);
// A double as a GLSL float literal ("1.0", "2.5e-07").
std::string float_literal(double v);
// A parameter as the function's signature takes it: one vec3, or its three components for
// functions written for ProcSDF; and a node's or material's whole argument list.
std::string split_argument(const ParamSpec& spec, const std::string& expression);
std::string argument_list(const std::vector<ParamSpec>& specs, const std::vector<std::string>& fields);

// Element `index` (GLSL) of the block's vec4 array whose first texel is `texel`: arrays are read
// through the block's texel view (param_texels, interface.glsl), by index.
std::string texel_fetch(std::uint32_t texel, const std::string& index);
// The four words of texel `index` (GLSL) of the block's texel view.
std::string texel_words(const std::string& index);

// One texel of the block written as four words (the generic program's array).
using Texel = std::array<std::uint32_t, 4>;

// One line of a scene function's body, and the scene node it comes from (or -1).
struct Statement {
  std::string text;
  int node = -1;
};

// How the objects are met, the same for both back-ends. With culling (render kernels): each
// object's bounds, the planes met by intersection rather than marched, and the scene's bounds
// when every object is bounded or such a plane. `order` is the order objects are evaluated in:
// planes first (a plane under the scene gives a tight distance to cull against), then the other
// unbounded objects, then the bounded ones.
struct ObjectPlan {
  bool culled = false;
  std::vector<std::optional<Bounds>> bounds;      // per object; all empty without culling
  std::vector<std::optional<glm::dvec4>> planes;  // per object: its plane (analytic_plane)
  std::vector<std::size_t> bounded;               // the objects with bounds, in index order
  std::vector<std::size_t> order;
  std::optional<Bounds> scene_bounds;
  std::size_t plane_count() const;
};

class GeneratorBase {
 public:
  GeneratorBase(const Scene& scene, const GeneratorOptions& options);

 protected:
  // An instanced object's value (see field).
  struct InstanceValue {
    FieldType type;
    glm::dvec4 value;
  };
  // An emissive sphere's values as a sphere light: frame-relative centre, radius, radiance.
  struct SphereLightValues {
    glm::dvec3 center;
    double radius;
    glm::dvec3 radiance;
  };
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
    std::array<glm::dvec4, 3> rows() const;
  };
  // A plane met by intersection: its object and its block value (vec4: the unit normal and the
  // offset, in frame coordinates).
  struct AnalyticPlane {
    int object;
    std::string field;
  };

  int index_of(const std::string& name) const;
  const Node* node_named(const std::string& name) const;

  // ---- the parameter block ----
  // A value of the block, and the expression the code reads it by.
  std::string field(const std::string& name, FieldType type, glm::dvec4 value);
  std::string field(const std::string& name, const glm::dvec3& v);
  std::string field(const std::string& name, double v);
  std::string param_expression(const std::string& prefix, const ParamSpec& spec, const ParamValue& v);
  void add_frame_fields();
  // A bounding sphere (or box) as the block holds it: frame-relative, with room for rounding.
  BoundingSphere frame_sphere(BoundingSphere s) const;
  BoundingBox frame_box(const BoundingBox& world) const;
  std::string sphere_field(const std::string& name, const BoundingSphere& world);

  // ---- reading the graph ----
  TransformChain transform_chain(int top, bool from_frame);
  // The chain of fold links below `top` (graph_folds.h), ending also where `ends(node)` says.
  FoldChain fold_chain_below(int top, const std::function<bool(int)>& ends = nullptr) const;
  const Node* under_similarities(const Node& object, Similarity& motion) const;
  std::optional<glm::dvec4> analytic_plane(const Node& object) const;
  std::optional<SphereLightValues> sphere_light(const Node& object, const Material& material) const;
  int material_of(const Node& object);
  // False, with each unknown name reported, when `objects` names a node the scene lacks.
  bool objects_known();
  ObjectPlan plan_objects() const;

  // ---- writing ----
  void write_template(CodeWriter& w, const std::string& name, std::set<std::string>& written);
  void write_head(CodeWriter& w, std::set<std::string>& written, const std::string& comment,
                  const std::vector<std::string>& extensions = {});
  static void write_frame_accessors(CodeWriter& w);
  void write_plane_crossing(CodeWriter& w, const std::vector<AnalyticPlane>& planes);
  // The compiled scene: the source, its origins, the layout and the packed values, with
  // `texels` (the generic program) written from texel `texel_at` of the block on.
  Result<CompiledScene> finish(CodeWriter& w, const std::vector<Texel>& texels = {}, std::size_t texel_at = 0);

  static constexpr const char* kRayWindowSignature =
      "float scene_ray_window(vec3 origin, vec3 direction, float t_start, float t_end, float margin_min, float margin_slope)";
  static constexpr double kMinChainScale = 1e-12, kMaxChainScale = 1e12;

  const Scene& scene_;
  const TypeRegistry& types_;
  GeneratorOptions options_;
  ParamLayout layout_;
  // Parameter values waiting for the layout to be complete.
  struct PendingValue {
    std::uint32_t offset;
    FieldType type;
    glm::dvec4 value;
  };
  std::vector<PendingValue> values_;
  // Words written as they are from a byte offset on (the pruned folds' cells and lists).
  std::vector<std::pair<std::uint32_t, std::vector<std::uint32_t>>> words_;
  std::vector<InstanceValue>* instance_ = nullptr;  // while an instanced object is flattened
  glm::dvec3 frame_origin_{0.0};
  Diagnostics errors_;

 private:
  ParamBlock pack(const std::vector<Texel>& texels, std::size_t texel_at) const;

  std::unordered_map<std::string_view, int> node_indices_, material_indices_;
};

}  // namespace procsdf
