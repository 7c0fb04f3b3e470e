// The scene file's JSON Schema, built from the tables the loader reads (scene_schema.h). What the
// loader refuses, the schema refuses where JSON Schema can say it: unknown keys (the loader's are
// errors, not warnings), a parameter's type and range, input counts, a missing material. Checks
// across values (a camera looking along its up vector, a graph's references and cycles) stay the
// loader's alone, and the descriptions say so where a user would meet them.
#include "procsdf/scene_schema.h"

#include <nlohmann/json.hpp>

#include <type_traits>
#include <variant>

#include "procsdf/limits.h"
#include "procsdf/node_table.h"
#include "scene_fields.h"

namespace procsdf {
namespace {

// Keys keep the order they are written in, so the schema reads like the format's page.
using Json = nlohmann::ordered_json;

Json vec3_value(const glm::dvec3& v) { return Json::array({v.x, v.y, v.z}); }

// An array of three numbers, each within [min, max].
Json vec3_schema(double min, double max) {
  return Json{{"type", "array"},
              {"items", Json{{"type", "number"}, {"minimum", min}, {"maximum", max}}},
              {"minItems", 3},
              {"maxItems", 3}};
}

Json names(const std::vector<std::string>& list) { return Json(list); }

// A node's or material's parameter, from its row.
Json param_schema(const ParamSpec& p) {
  Json s;
  switch (p.kind) {
    case ParamKind::Float:
      s = Json{{"description", p.doc}, {"type", "number"}, {"minimum", p.min}, {"maximum", p.max},
               {"default", p.default_value.x}};
      break;
    case ParamKind::Vec3:
      s = vec3_schema(p.min, p.max);
      s["description"] = p.doc + (p.nonzero_length ? "; not the zero vector" : "");
      s["default"] = vec3_value(p.default_value);
      if (p.nonzero_length) s["not"] = Json{{"const", Json::array({0, 0, 0})}};
      break;
    case ParamKind::Name:
      s = Json{{"description", p.doc}, {"type", "string"}, {"minLength", 1}};
      break;
  }
  return s;
}

// One block's field, from its row; its default is the member's in a default-constructed block.
template <class Block>
Json field_schema(const BlockField<Block>& f) {
  static const Block defaults{};
  Json s{{"description", f.doc}};
  std::visit(
      [&](auto member) {
        const auto& def = defaults.*member;
        using T = std::remove_cvref_t<decltype(def)>;
        if constexpr (std::is_same_v<T, double>) {
          s.update(Json{{"type", "number"}, {"minimum", f.min}, {"maximum", f.max}, {"default", def}});
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint32_t>) {
          // JSON Schema's integers, like the loader's, include numbers with a zero fraction (640.0).
          s.update(Json{{"type", "integer"},
                        {"minimum", static_cast<long long>(f.min)},
                        {"maximum", static_cast<long long>(f.max)},
                        {"default", def}});
        } else if constexpr (std::is_same_v<T, bool>) {
          s.update(Json{{"type", "boolean"}, {"default", def}});
        } else if constexpr (std::is_same_v<T, glm::dvec3>) {
          s.update(vec3_schema(f.min, f.max));
          s["default"] = vec3_value(def);
        } else if constexpr (std::is_same_v<T, std::optional<glm::dvec3>>) {
          s["anyOf"] = Json::array({vec3_schema(f.min, f.max), Json{{"type", "null"}}});
        } else {
          static_assert(std::is_same_v<T, std::string>);
          s.update(Json{{"type", "string"}, {"enum", names(f.choices)}, {"default", def}});
        }
      },
      f.member);
  return s;
}

template <class Block>
Json block_schema(const std::string& doc, const std::vector<BlockField<Block>>& fields) {
  Json properties = Json::object();
  for (const BlockField<Block>& f : fields) properties[f.key] = field_schema(f);
  return Json{{"description", doc},
              {"type", "object"},
              {"properties", std::move(properties)},
              {"additionalProperties", false}};
}

std::vector<std::string> node_type_names() {
  std::vector<std::string> out;
  for (const NodeType& t : node_types()) out.push_back(t.name);
  return out;
}

std::vector<std::string> material_type_names() {
  std::vector<std::string> out;
  for (const MaterialType& t : material_types()) out.push_back(t.name);
  return out;
}

const char* kInputDoc = "The name of the node it applies to.";
const char* kInputsDoc = "The names of its input nodes, in pin order.";

// A built-in node type: exactly its row's parameters and the inputs its row allows. A single
// "input" is one input, so a type that needs two or more takes "inputs" only.
Json node_type_schema(const NodeType& t) {
  Json properties{{"type", Json{{"const", t.name}}}};
  if (t.max_inputs != 0) {
    if (t.min_inputs <= 1) properties["input"] = Json{{"description", kInputDoc}, {"type", "string"}};
    Json inputs{{"description", kInputsDoc}, {"type", "array"}, {"items", Json{{"type", "string"}}}};
    if (t.min_inputs > 0) inputs["minItems"] = t.min_inputs;
    if (t.max_inputs > 0) inputs["maxItems"] = t.max_inputs;
    properties["inputs"] = std::move(inputs);
  }
  for (const ParamSpec& p : t.params) properties[p.name] = param_schema(p);
  Json s{{"description", t.doc}, {"properties", std::move(properties)}};
  Json required = Json::array({"type"});
  if (t.category == NodeCategory::Object) required.push_back("material");
  s["required"] = std::move(required);
  if (t.min_inputs == 1)
    s["oneOf"] = Json::array({Json{{"required", {"input"}}}, Json{{"required", {"inputs"}}}});
  else if (t.min_inputs > 1)
    s["required"].push_back("inputs");
  else if (t.max_inputs != 0)
    s["not"] = Json{{"required", {"input", "inputs"}}};
  s["additionalProperties"] = false;
  return s;
}

Json material_type_schema(const MaterialType& t) {
  Json properties{{"type", Json{{"const", t.name}}}};
  for (const ParamSpec& p : t.params) properties[p.name] = param_schema(p);
  return Json{{"description", t.doc},
              {"properties", std::move(properties)},
              {"required", {"type"}},
              {"additionalProperties", false}};
}

// Any value a custom type's parameter may take: a float parameter's number or a vec3's array.
Json custom_param_schema() {
  return Json{{"anyOf", Json::array({Json{{"type", "number"}}, Json{{"$ref", "#/definitions/vec3"}}})}};
}

// "type" chooses the schema: each built-in type its own, any other name the custom one.
Json dispatch_on_type(const std::vector<std::string>& builtin, const std::string& prefix,
                      const std::string& custom) {
  Json cases = Json::array();
  for (const std::string& name : builtin)
    cases.push_back(Json{{"if", Json{{"required", {"type"}}, {"properties", {{"type", Json{{"const", name}}}}}}},
                         {"then", Json{{"$ref", "#/definitions/" + prefix + name}}}});
  cases.push_back(
      Json{{"if", Json{{"required", {"type"}}, {"properties", {{"type", Json{{"not", {{"enum", names(builtin)}}}}}}}}},
           {"then", Json{{"$ref", "#/definitions/" + custom}}}});
  return cases;
}

// A node or a material: an object whose "type" is required and chooses its schema
// (dispatch_on_type).
Json typed_entry(const std::string& doc, const std::string& type_doc, const std::vector<std::string>& builtin,
                 const std::string& prefix, const std::string& custom) {
  return Json{{"description", doc},
              {"type", "object"},
              {"required", {"type"}},
              {"properties", {{"type", Json{{"description", type_doc}, {"type", "string"}, {"examples", names(builtin)}}}}},
              {"allOf", dispatch_on_type(builtin, prefix, custom)}};
}

// A map of named entries (nodes, materials): non-empty names, at most `limit` of them.
Json named_entries(const std::string& doc, std::size_t limit, const std::string& entry) {
  return Json{{"description", doc},
              {"type", "object"},
              {"maxProperties", limit},
              {"propertyNames", Json{{"minLength", 1}}},
              {"additionalProperties", Json{{"$ref", "#/definitions/" + entry}}}};
}

}  // namespace

std::string scene_schema_json() {
  const std::vector<std::string> node_names = node_type_names();
  const std::vector<std::string> material_names = material_type_names();

  Json properties = Json::object();
  for (const SceneKey& k : scene_keys()) {
    const std::string& key = k.name;
    if (key == "procsdf") properties[key] = Json{{"description", k.doc}, {"type", "number"}, {"const", 1}};
    else if (key == "camera") properties[key] = block_schema(k.doc, camera_fields());
    else if (key == "world") properties[key] = block_schema(k.doc, world_fields());
    else if (key == "render") properties[key] = block_schema(k.doc, render_fields());
    else if (key == "custom")
      properties[key] = Json{{"description", k.doc},
                             {"type", "array"},
                             {"maxItems", limits::kMaxCustomFiles},
                             {"items", Json{{"type", "string"}, {"minLength", 1}}}};
    else if (key == "materials") properties[key] = named_entries(k.doc, limits::kMaxMaterials, "material");
    else if (key == "nodes") properties[key] = named_entries(k.doc, limits::kMaxNodes, "node");
    else if (key == "objects")
      properties[key] = Json{{"description", k.doc}, {"type", "array"}, {"minItems", 1},
                             {"items", Json{{"description", "The name of an object node."}, {"type", "string"}}}};
    else if (key == "$schema") properties[key] = Json{{"description", k.doc}, {"type", "string"}};
  }

  Json definitions = Json::object();
  definitions["vec3"] = Json{{"type", "array"}, {"items", Json{{"type", "number"}}}, {"minItems", 3}, {"maxItems", 3}};
  definitions["node"] = typed_entry("A node of the graph: its type, its inputs and its parameters, by name.",
                                    "A built-in node type (docs/NODES.md) or the name of a custom type in one of "
                                    "the \"custom\" files.",
                                    node_names, "node.", "custom_node");
  for (const NodeType& t : node_types()) definitions["node." + t.name] = node_type_schema(t);
  definitions["custom_node"] = Json{
      {"description", "A node of a custom type: its parameters are those its GLSL file declares, numbers "
                      "(float_params) or arrays of 3 numbers (vec3_params), which only the loader checks."},
      {"properties", Json{{"type", Json{{"type", "string"}}},
                          {"input", Json{{"description", kInputDoc}, {"type", "string"}}},
                          {"inputs", Json{{"description", kInputsDoc}, {"type", "array"}, {"items", Json{{"type", "string"}}}}}}},
      {"not", Json{{"required", {"input", "inputs"}}}},
      {"additionalProperties", custom_param_schema()}};
  definitions["material"] = typed_entry("A material: its type and its parameters, by name.",
                                        "A built-in material (docs/NODES.md) or the name of a custom material in one "
                                        "of the \"custom\" files.",
                                        material_names, "material.", "custom_material");
  for (const MaterialType& t : material_types()) definitions["material." + t.name] = material_type_schema(t);
  definitions["custom_material"] = Json{
      {"description", "A material of a custom type: its parameters are those its GLSL file declares, which only "
                      "the loader checks."},
      {"properties", Json{{"type", Json{{"type", "string"}}}}},
      {"additionalProperties", custom_param_schema()}};

  // Without "custom" files a scene can only use the built-in types, so a misspelt type is caught
  // here too. (A program may hand the loader custom types in code; scene files it writes for them
  // have no "custom" list and are checked by that program's loader alone.)
  Json builtin_only{
      {"properties",
       {{"nodes", Json{{"additionalProperties", Json{{"properties", {{"type", Json{{"enum", names(node_names)}}}}}}}}},
        {"materials",
         Json{{"additionalProperties", Json{{"properties", {{"type", Json{{"enum", names(material_names)}}}}}}}}}}}};

  Json schema{
      {"$schema", "http://json-schema.org/draft-07/schema#"},
      {"$comment", "Generated from procsdf's node table and scene fields by `procsdf schema > "
                   "docs/scene.schema.json`; a test fails when it is out of date."},
      {"title", "procsdf scene"},
      {"description", "A procsdf scene file, format version 1 (docs/SCENE_FORMAT.md). Unknown keys are errors "
                      "to the loader, as they are here. The loader also checks what a schema cannot: that "
                      "names refer to nodes and materials that exist, that the graph has no cycles, that the "
                      "camera's up is not along its view, and a custom type's parameters."},
      {"type", "object"},
      {"required", {"nodes", "objects"}},
      {"properties", std::move(properties)},
      {"additionalProperties", false},
      {"if", Json{{"not", {{"required", {"custom"}}}}}},
      {"then", std::move(builtin_only)},
      {"definitions", std::move(definitions)}};
  return schema.dump(2) + "\n";
}

}  // namespace procsdf
