// What "handled correctly" means for bad input, shared by the libFuzzer targets (which abort on a
// finding, so libFuzzer keeps the input) and by tests/test_fuzz_regressions.cpp (which asserts there
// are none for every input a fuzzer once broke us with). Each check returns findings: sentences
// describing a broken promise of the library; none means the input was handled.
//
// The promises checked, beyond "no crash, hang, sanitizer report or escaping exception":
// - every error is a Diagnostic with a file, a line (1 or more) and a message;
// - a scene the loader or importer accepts validates, generates all three kernels, packs its
//   parameters, evaluates on the CPU, and saves to JSON that loads back as the same scene.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "procsdf/cpu_field.h"
#include "procsdf/custom_types.h"
#include "procsdf/generator.h"
#include "procsdf/procsdf_import.h"
#include "procsdf/scene.h"
#include "procsdf/scene_io.h"

namespace procsdf::fuzz {

using Findings = std::vector<std::string>;

// Every diagnostic names a file and a line and says something. `stage` says who produced them.
inline void check_diagnostics(const Diagnostics& diagnostics, const std::string& stage, Findings& out) {
  for (const Diagnostic& d : diagnostics) {
    if (d.file.empty()) out.push_back(stage + ": a diagnostic without a file: " + d.format());
    if (d.line < 1) out.push_back(stage + ": a diagnostic without a line: " + d.format());
    if (d.message.empty()) out.push_back(stage + ": a diagnostic without a message: " + d.format());
  }
}

// The custom sources a scene's registry was built from, to load its saved text back with.
inline std::vector<CustomSource> custom_sources_of(const Scene& scene) {
  std::vector<CustomSource> sources;
  if (!scene.types) return sources;
  for (const NodeType& t : scene.types->node_types())
    if (t.custom) sources.push_back({t.custom->file, t.custom->text});
  for (const MaterialType& t : scene.types->material_types())
    if (t.custom) sources.push_back({t.custom->file, t.custom->text});
  return sources;
}

inline std::string values_text(const ParamValues& values) {
  std::string out;
  for (const ParamValue& v : values)
    out += "(" + std::to_string(v.v.x) + " " + std::to_string(v.v.y) + " " + std::to_string(v.v.z) +
           (v.text.empty() ? "" : " '" + v.text + "'") + ")";
  return out;
}

// Where two scenes differ first, in words, to make a round-trip finding readable.
inline std::string first_difference(const Scene& a, const Scene& b) {
  if (a.format_version != b.format_version) return "format version";
  if (!(a.camera == b.camera)) return "camera";
  if (!(a.world == b.world)) return "world";
  if (!(a.render == b.render)) return "render settings";
  if (a.custom != b.custom) return "custom list";
  if (a.materials.size() != b.materials.size()) return "material count";
  for (std::size_t i = 0; i < a.materials.size(); ++i)
    if (!(a.materials[i] == b.materials[i]))
      return "material '" + a.materials[i].name + "' (" + a.materials[i].type + " " + values_text(a.materials[i].params) +
             " -> " + b.materials[i].type + " " + values_text(b.materials[i].params) + ")";
  if (a.nodes.size() != b.nodes.size()) return "node count";
  for (std::size_t i = 0; i < a.nodes.size(); ++i)
    if (!(a.nodes[i] == b.nodes[i]))
      return "node '" + a.nodes[i].name + "' (" + a.nodes[i].type + " " + values_text(a.nodes[i].params) + " -> " +
             b.nodes[i].name + " " + b.nodes[i].type + " " + values_text(b.nodes[i].params) + ")";
  if (a.objects != b.objects) return "objects";
  return "nothing compared";
}

// What follows a successful load, where it is cheap and needs no device.
inline void exercise_scene(const Scene& scene, Findings& out) {
  check_diagnostics(scene.warnings, "warnings", out);
  const Diagnostics invalid = validate_scene(scene);
  if (!invalid.empty()) {
    out.push_back("an accepted scene does not validate: " + format_diagnostics(invalid));
    return;
  }
  for (KernelKind kind : {KernelKind::Render, KernelKind::Probe, KernelKind::MaterialTest}) {
    GeneratorOptions options;
    options.kind = kind;
    Result<CompiledScene> compiled = compile_scene(scene, options);
    if (!compiled) {
      check_diagnostics(compiled.errors(), "generator", out);
      if (compiled.errors().empty()) out.push_back("the generator failed without a diagnostic");
      continue;
    }
    if (compiled->source.empty()) out.push_back("the generator returned no source");
    Result<ParamBlock> packed = pack_parameters(scene, *compiled);
    if (!packed) out.push_back("pack_parameters refused the scene it was compiled from: " + packed.error_text());
  }

  // A parameter edit that sets a value the scene already holds is always allowed.
  Scene edited = scene;
  for (const Node& n : scene.nodes) {
    const NodeType* t = scene.registry().find_node_type(n.type);
    for (std::size_t i = 0; t && i < t->params.size() && i < n.params.size(); ++i) {
      if (t->params[i].kind == ParamKind::Name || n.name.empty()) continue;
      if (Status s = set_parameter(edited, n.name, t->params[i].name, n.params[i].v); !s)
        out.push_back("set_parameter refused a node's own value: " + s.error_text());
    }
  }

  if (CpuField::missing_cpu_functions(scene)) {
    const CpuField field(scene);
    const glm::dvec3 points[] = {glm::dvec3(0.0), scene.camera.position, scene.camera.target,
                                 glm::dvec3(0.5, -1.25, 2.0)};
    for (const glm::dvec3& p : points) (void)field.evaluate(p);
  }

  // A scene with custom files listed in "custom" reads them again; one whose custom code came
  // embedded (an import) or in code gets it passed in.
  const std::string saved = save_scene_to_string(scene);
  const std::vector<CustomSource> extra = scene.custom.empty() ? custom_sources_of(scene) : std::vector<CustomSource>{};
  Result<Scene> reloaded = load_scene_from_string(saved, scene.source_file, extra);
  if (!reloaded)
    out.push_back("the saved scene does not load back: " + reloaded.error_text() + "\n--- saved:\n" + saved);
  else if (!(*reloaded == scene))
    out.push_back("the saved scene loads back different: " + first_difference(scene, *reloaded) + "\n--- saved:\n" + saved);
}

// The JSON scene loader. `file` is the name the scene is loaded under; its "custom" entries are
// read relative to its folder.
inline Findings check_scene_text(const std::string& text, const std::string& file) {
  Findings out;
  Result<Scene> scene = load_scene_from_string(text, file);
  if (!scene) {
    if (scene.errors().empty()) out.push_back("the loader failed without a diagnostic");
    check_diagnostics(scene.errors(), "loader", out);
    return out;
  }
  exercise_scene(*scene, out);
  return out;
}

// The .procsdf importer.
inline Findings check_procsdf_text(const std::string& text, const std::string& file) {
  Findings out;
  Result<Scene> scene = import_procsdf(text, file);
  if (!scene) {
    if (scene.errors().empty()) out.push_back("the importer failed without a diagnostic");
    check_diagnostics(scene.errors(), "importer", out);
    return out;
  }
  exercise_scene(*scene, out);
  return out;
}

// The annotated GLSL parser; a type that parses is then used in a small scene (one node of it
// on built-in spheres, or a sphere of the material) that goes through the loader and beyond.
inline Findings check_custom_text(const std::string& text, const std::string& file) {
  Findings out;
  ParsedCustomType parsed = parse_custom_glsl(text, file);
  check_diagnostics(parsed.errors, "custom parser", out);
  const bool defined = parsed.node.has_value() || parsed.material.has_value();
  if (defined == !parsed.errors.empty())
    out.push_back("the custom parser returned " + std::string(defined ? "a type and errors" : "neither a type nor errors"));
  if (!defined) return out;

  const std::vector<CustomSource> sources = {{file, text}};
  CustomTypes types = make_type_registry(sources);
  check_diagnostics(types.errors, "custom registry", out);
  if (!types.errors.empty()) return out;  // a name taken by a built-in type

  // The type name is a GLSL identifier, so it needs no escaping in JSON.
  std::string nodes = R"("s": {"type": "sphere"}, )";
  std::string material = R"({"type": "diffuse"})";
  std::string shape = "s";
  if (parsed.material) {
    material = "{\"type\": \"" + parsed.name + "\"}";
  } else if (parsed.node->category == NodeCategory::Primitive) {
    nodes += "\"x\": {\"type\": \"" + parsed.name + "\"}, ";
    shape = "x";
  } else {
    std::string inputs;
    for (int i = 0; i < parsed.node->min_inputs; ++i) inputs += std::string(i ? ", " : "") + "\"s\"";
    nodes += "\"x\": {\"type\": \"" + parsed.name + "\", \"inputs\": [" + inputs + "]}, ";
    shape = "x";
  }
  const std::string scene_text = "{\"materials\": {\"m\": " + material + "}, \"nodes\": {" + nodes +
                                 "\"o\": {\"type\": \"object\", \"input\": \"" + shape +
                                 "\", \"material\": \"m\"}}, \"objects\": [\"o\"]}";
  Result<Scene> scene = load_scene_from_string(scene_text, file + ".json", sources);
  if (!scene) {
    out.push_back("a custom type that parses cannot be used in a scene: " + scene.error_text());
    return out;
  }
  exercise_scene(*scene, out);
  return out;
}

}  // namespace procsdf::fuzz
