// The scene's own kernel (GeneratorOptions::generic false): the graph flattened into straight-line
// GLSL (generator_flattening.h), the objects met as the object plan says (inline blocks culled by
// bounding spheres, a hierarchy, or a loop), each material's calls, the sphere lights, and the
// kernel template.
#include "generator_scene_kernel.h"

#include <algorithm>
#include <map>
#include <numeric>

#include "generator_flattening.h"

namespace procsdf {
namespace {

class SceneKernelWriter : public GraphFlattener {
 public:
  using GraphFlattener::GraphFlattener;

  Result<CompiledScene> run() {
    add_frame_fields();
    flatten_objects();
    if (!errors_.empty()) return errors_;
    if (options_.kind != KernelKind::Probe) add_material_fields();
    if (!errors_.empty()) return errors_;
    add_fold_lists();
    return write();
  }

 private:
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

  void flatten_objects() {
    statements_.push_back({"vec3 p" + std::to_string(kWorldPoint) + " = p0 + g_frame_origin;", -1});
    if (!objects_known()) return;
    const ObjectPlan plan = plan_objects();
    const std::vector<std::optional<Bounds>>& bounds = plan.bounds;
    // With culling, planes are met by intersection rather than marched (analytic_plane).
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      if (!plan.planes[i]) continue;
      use_template("bounds.glsl");
      planes_.push_back({int(i), field("plane" + std::to_string(planes_.size()), FieldType::Vec4, *plan.planes[i])});
    }
    const std::vector<int> bounded(plan.bounded.begin(), plan.bounded.end());
    const bool use_bvh = bounded.size() >= kBvhMinObjects;
    object_loop_ = !plan.culled && scene_.objects.size() >= kBvhMinObjects;
    hierarchy_ = use_bvh;
    // The objects that are cases of scene_object_distance: the hierarchy's, or the loop's.
    std::vector<int> instanced = use_bvh ? bounded : std::vector<int>();
    if (object_loop_) {
      instanced.resize(scene_.objects.size());
      std::iota(instanced.begin(), instanced.end(), 0);
    }
    int guards = 0;
    // With culling each object is a block of its own, entered when `only` (the object whose
    // normal is wanted, see sphere_trace) is it or none, and for a bounded one when its sphere is
    // nearer than the nearest distance so far; planes met by intersection only when asked.
    // Nothing computed inside a block is shared with what follows.
    for (std::size_t i : plan.order) {
      if (object_loop_ || (bounds[i] && use_bvh)) continue;  // a case of scene_object_distance
      const int index = index_of(scene_.objects[i]);
      std::vector<std::string> conditions;
      if (plan.culled) conditions.push_back("(only < 0 || only == " + std::to_string(i) + ")");
      if (plan.planes[i]) conditions.push_back("planes");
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
    normal_of_hit_object_ = plan.culled;
    if (plan.scene_bounds) {
      scene_bounds_ = true;
      use_template("bounds.glsl");
      sphere_field("scene_sphere", plan.scene_bounds->sphere);
      const BoundingBox box = frame_box(plan.scene_bounds->box);
      field("scene_box_center", FieldType::Vec4, glm::dvec4(box.center(), 0));
      field("scene_box_half", FieldType::Vec4, glm::dvec4(box.half_size(), 0));
    }
    if (instanced.empty()) return;
    // Each object of the hierarchy or the loop is a case of scene_object_distance, in its
    // structure's group (add_instance).
    std::vector<std::pair<int, int>> group_and_row(scene_.objects.size(), {-1, -1});
    for (int i : instanced)
      group_and_row[std::size_t(i)] = add_instance(object_groups_, index_of(scene_.objects[std::size_t(i)]), kWorldPoint);
    memo_.clear();
    node_params_.clear();
    chain_fields_.clear();
    lay_out_groups(object_groups_, "group");
    const std::uint32_t ids = layout_.add_vec4_array("object_group", std::uint32_t(scene_.objects.size()));
    object_group_texel_ = ids / 16;
    for (std::size_t i = 0; i < scene_.objects.size(); ++i)
      values_.push_back({ids + 16 * std::uint32_t(i), FieldType::Vec4,
                         glm::dvec4(group_and_row[i].first, group_and_row[i].second, 0, 0)});
    if (use_bvh) add_bvh_fields(bounds, bounded);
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

  // ---- materials and lights ----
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
    write_data_folds(w);

    if (!object_groups_.empty()) write_instanced_objects(w, written);
    w.line("SceneHit scene_field(vec3 p0, bool planes, int only) {");
    w.line("    SceneHit hit = SceneHit(INFINITY, -1);");
    write_statements(w, statements_, "    ");
    if (object_loop_) {
      // Several objects an iteration: lavapipe ends every loop of an invocation once its loops
      // have run 65,535 iterations in all (kernels/render_kernel.glsl), and an object an
      // iteration spent that on 65 evaluations of a thousand objects, a path or two. Each copy
      // compiles every structure's case, so scenes of many structures take fewer.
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
    write_plane_crossing(w, planes_);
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
      write_template(w,
                     options_.kind == KernelKind::Render    ? "kernels/render_kernel.glsl"
                     : options_.kind == KernelKind::Minimal ? "kernels/minimal_kernel.glsl"
                                                            : "kernels/material_test_kernel.glsl",
                     written);
    } else {
      write_template(w, "kernels/probe_kernel.glsl", written);
    }
    return finish(w);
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
      const InstanceGroup& g = object_groups_[gi];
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

  struct MaterialCalls {
    std::string scatter, evaluate, albedo;
  };
  struct Light {
    int object;
    std::string center, radius, radiance;
  };
  std::vector<const MaterialType*> procsdf_materials_;
  std::vector<MaterialCalls> material_calls_;
  std::vector<Light> lights_;
  std::vector<InstanceGroup> object_groups_;
  std::uint32_t object_group_texel_ = 0, bvh_node_texel_ = 0;
  std::size_t bvh_size_ = 0;
  bool scene_bounds_ = false;  // every object is bounded: rays march only inside the scene's sphere and box
  std::vector<AnalyticPlane> planes_;
  bool object_loop_ = false;   // no culling and many objects: scene_map loops over all of them
  bool hierarchy_ = false;     // culling and many bounded objects: a hierarchy over them (bvh.glsl)
  bool normal_of_hit_object_ = false;  // culling: a normal is the hit object's gradient alone
};

}  // namespace

Result<CompiledScene> write_scene_kernel(const Scene& scene, const GeneratorOptions& options) {
  return SceneKernelWriter(scene, options).run();
}

}  // namespace procsdf
