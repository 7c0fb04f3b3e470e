// See generic_program.h: the generic program's writer, its data (build) and its kernel (write).
#include "generic_program.h"

#include <algorithm>
#include <cstring>
#include <functional>
#include <map>

#include "generator_base.h"

namespace procsdf {
namespace {

std::uint32_t float_bits(double v) {
  const float f = float(v);
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

Texel float_texel(const glm::dvec4& v) { return {float_bits(v.x), float_bits(v.y), float_bits(v.z), float_bits(v.w)}; }

// A type's code in the generic program: its row's stable id (NodeType::id), so adding a row moves
// no other type's code.
std::uint32_t node_row(const NodeType& type) { return type.id; }
std::uint32_t material_row(const MaterialType& type) { return type.id; }

// A constant of generic_program.h as the GLSL reads it.
std::string code(std::uint32_t c) { return std::to_string(c) + "u"; }

class GenericProgramWriter : public GeneratorBase {
 public:
  using GeneratorBase::GeneratorBase;

  Result<CompiledScene> run() {
    add_frame_fields();
    if (options_.kind == KernelKind::MaterialTest || options_.kind == KernelKind::Minimal)
      return make_error("the generic program has render and probe kernels only", scene_.source_file);
    build();
    if (!errors_.empty()) return errors_;
    generic_texel_ = layout_.add_runtime_vec4_array("generic", std::uint32_t(generic_.size())) / 16;
    return write();
  }

 private:
  void generic_error(const std::string& what, const Node* node) {
    if (!generic_errors_.insert(what).second) return;  // once per cause
    errors_.push_back(node ? make_error(what, scene_.source_file, node->line, node->name)
                           : make_error(what, scene_.source_file));
  }

  // The program's data (generic_program.h), in the order of the object plan.
  void build() {
    if (!objects_known()) return;
    const std::size_t n = scene_.objects.size();
    generic_.assign(5, Texel{});
    const ObjectPlan plan = plan_objects();
    std::uint32_t flags = plan.culled ? kGenericFlagHitObjectNormals : 0u;
    if (plan.scene_bounds) {
      flags |= kGenericFlagSceneBounds;
      const BoundingSphere sphere = frame_sphere(plan.scene_bounds->sphere);
      const BoundingBox box = frame_box(plan.scene_bounds->box);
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
      if (!plan.planes[i]) continue;
      generic_.push_back(float_texel(*plan.planes[i]));
      generic_.push_back({std::uint32_t(i), 0, 0, 0});
    }
    generic_[4] = {objects_at, lights_at, planes_at, std::uint32_t(plan.plane_count())};
    const std::uint32_t program_at = std::uint32_t(generic_.size());
    std::size_t iterations = 1;  // the end
    for (std::size_t i : plan.order) {
      const std::size_t first = generic_.size();
      Texel sphere = float_texel(glm::dvec4(0, 0, 0, plan.planes[i] ? kGenericPlane : kGenericUnbounded));
      if (plan.bounds[i]) {
        const BoundingSphere s = frame_sphere(plan.bounds[i]->sphere);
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
      case NodeCategory::Operation: {
        if (!is_fold_link(&type, node)) {
          generic_node(index_of(node.inputs[0]), world);
          generic_values(node, type, kReplace);
          return;
        }
        // A chain of fold links (graph_folds.h) in a loop, from the innermost out.
        const FoldChain chain = fold_chain_below(node_index);
        generic_node(chain.first, world);
        for (int link : chain.links) {
          const Node& link_node = scene_.nodes[std::size_t(link)];
          const NodeType& link_type = *types_.find_node_type(link_node.type);
          for (std::size_t i = 1; i < link_node.inputs.size(); ++i) {
            if (generic_placed_primitive(index_of(link_node.inputs[i]), world, kCombineWith, &link_node)) continue;
            generic_node(index_of(link_node.inputs[i]), world);
            generic_values(link_node, link_type, kCombine);
          }
        }
        return;
      }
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
  // A search with a stack of its own: a chain of thousands of unions takes no call stack.
  bool generic_carries(int node_index, bool unit_scale) const {
    std::vector<int> pending{node_index};
    while (!pending.empty()) {
      const Node& node = scene_.nodes[std::size_t(pending.back())];
      pending.pop_back();
      const NodeType& type = *types_.find_node_type(node.type);
      if (type.custom) return false;
      if (type.category == NodeCategory::Primitive) continue;
      if (type.category != NodeCategory::Operation) return false;
      if (!unit_scale && !type.commutes_with_scale) return false;
      for (const std::string& input : node.inputs) pending.push_back(index_of(input));
    }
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

  // The constants of generic_program.h, for the templates.
  void write_defines(CodeWriter& w) const {
    auto define = [&](const char* name, const std::string& value) { w.line(std::string("#define ") + name + " " + value); };
    define("GENERIC_BASE", std::to_string(generic_texel_));
    define("GENERIC_END_OF_OBJECTS", code(kGenericEndOfObjects));
    define("GENERIC_PLANE", float_literal(kGenericPlane));
    define("GENERIC_FLAG_HIT_OBJECT_NORMALS", code(kGenericFlagHitObjectNormals));
    define("GENERIC_FLAG_SCENE_BOUNDS", code(kGenericFlagSceneBounds));
    define("GENERIC_PUSH_POINT", code(kGenericPushPoint));
    define("GENERIC_POP_POINT", code(kGenericPopPoint));
    define("GENERIC_FIRST_NODE", code(kGenericFirstNode));
    define("GENERIC_MOVE_SHIFT", code(kGenericShift));
    define("GENERIC_MOVE_MATRIX", code(kGenericMatrix));
    define("GENERIC_MOVE_FROM_FRAME", code(kGenericFromFrame));
    define("GENERIC_EFFECT_PUSH", code(kPush));
    define("GENERIC_EFFECT_REPLACE", code(kReplace));
    define("GENERIC_EFFECT_COMBINE", code(kCombine));
    define("GENERIC_EFFECT_COMBINE_WITH", code(kCombineWith));
    define("GENERIC_DISTANCES", std::to_string(kGenericDistances));
    define("GENERIC_NESTED_CHAINS", std::to_string(kGenericNestedChains));
  }

  // What the interpreter (generic_interpreter.glsl) takes from the node table: each node type's
  // value, by its code, and each binary operation's, taking a placed primitive's distance d at
  // once; then scene_field, the interpreter at the frame's point.
  static void write_node_functions(CodeWriter& w) {
    const std::vector<NodeType>& rows = node_types();
    w.line("float generic_node_value(uint code, vec3 point, vec4 t1, vec4 t2, float s0, float s1, float value) {");
    w.line("    switch (code) {");
    for (const NodeType& t : rows) {
      std::string call;
      if (t.category == NodeCategory::Primitive)
        call = t.glsl_function + "(point" + generic_packed_arguments(t.params) + ")";
      else if (t.category == NodeCategory::Operation)
        call = t.glsl_function + (t.max_inputs == 1 ? "(s0" : "(s1, s0") + (t.params.empty() ? "" : ", value") + ")";
      else
        continue;
      w.line("    case " + code(kGenericFirstNode + node_row(t)) + ": return " + call + ";  // " + t.name);
    }
    w.line("    }");
    w.line("    return 0.0;");
    w.line("}");
    w.line("float generic_combine_value(uint code, float s0, float d, float value) {");
    w.line("    switch (code) {");
    for (const NodeType& t : rows) {
      if (t.category != NodeCategory::Operation || t.max_inputs == 1) continue;
      w.line("    case " + code(kGenericFirstNode + node_row(t)) + ": return " + t.glsl_function + "(s0, d" +
             (t.params.empty() ? "" : ", value") + ");  // " + t.name);
    }
    w.line("    }");
    w.line("    return d;");
    w.line("}");
    w.line("SceneHit scene_field(vec3 p0, bool planes, int only) {");
    w.line("    return generic_scene_field(p0, p0 + g_frame_origin, planes, only);");
    w.line("}");
  }

  void write_materials(CodeWriter& w) {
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

  Result<CompiledScene> write() {
    CodeWriter w(kGeneratedName);
    std::set<std::string> written;
    write_head(w, written, "// The generic program of procsdf: the scene is data, in the block's array generic.",
               {"GL_KHR_shader_subgroup_vote"});
    write_defines(w);
    write_template(w, "generic_scene.glsl", written);
    write_template(w, "nodes/similarity.glsl", written);
    for (const NodeType& t : node_types())
      if (t.category == NodeCategory::Primitive || t.category == NodeCategory::Operation)
        write_template(w, t.glsl_template, written);
    if (options_.kind != KernelKind::Probe)
      for (const MaterialType& m : material_types()) write_template(w, m.glsl_template, written);
    write_frame_accessors(w);
    write_template(w, "generic_interpreter.glsl", written);
    write_node_functions(w);
    w.line("SceneHit scene_map(vec3 p0) {");
    w.line("    return scene_field(p0, true, -1);");
    w.line("}");
    w.line("int scene_normal_object(int hit_object) {");
    w.line("    return generic_normal_object(hit_object);");
    w.line("}");
    write_plane_crossing(w, {});  // the planes are the program's table
    w.line(kRayWindowSignature + std::string(" {"));
    w.line("    return INFINITY;");
    w.line("}");
    w.line("void scene_ray_interval(vec3 origin, vec3 direction, out float t_enter, out float t_exit) {");
    w.line("    generic_ray_interval(origin, direction, t_enter, t_exit);");
    w.line("}");
    if (options_.kind != KernelKind::Probe) {
      write_materials(w);
      write_template(w, "kernels/render_kernel.glsl", written);
    } else {
      write_template(w, "kernels/probe_kernel.glsl", written);
    }
    return finish(w, generic_, generic_texel_);
  }

  // The program's texels, where they start in the block, the stacks' depths while an object is
  // written, and the causes already reported.
  std::vector<Texel> generic_;
  std::size_t generic_texel_ = 0;
  // A chain of transforms carried down to the primitives below it (generic_carries), and whether
  // it is at the top of its object.
  const TransformChain* generic_carried_ = nullptr;
  bool generic_carried_world_ = false;
  int generic_distances_ = 0, generic_chains_ = 0;
  std::set<std::string> generic_errors_;
};

}  // namespace

Result<CompiledScene> write_generic_program(const Scene& scene, const GeneratorOptions& options) {
  return GenericProgramWriter(scene, options).run();
}

}  // namespace procsdf
