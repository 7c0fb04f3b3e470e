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

#include <algorithm>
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
// Custom code stays in its box (docs/ROBUSTNESS.md, "What a shader can do"): an accepted file passes
// the containment scan on its own, with the macros its type carries; its generated shader #undefs
// each of them after the file's last #define of it; and, checked here independently of the scan
// where the text has no comment or continuation to read around, every directive that starts one of
// its lines is one a custom file may hold.
inline void check_containment(const std::string& text, const std::string& file, const Scene& scene, Findings& out) {
  const CustomCodeScan scan = scan_custom_code(text, file);
  if (!scan.errors.empty()) out.push_back("an accepted custom file fails the containment scan: " + format_diagnostics(scan.errors));
  const CustomGlsl* code = nullptr;
  for (const NodeType& t : scene.registry().node_types())
    if (t.custom && t.custom->file == file) code = &*t.custom;
  for (const MaterialType& m : scene.registry().material_types())
    if (m.custom && m.custom->file == file) code = &*m.custom;
  if (!code) return;
  if (code->macros != scan.macros) out.push_back("the type's macros are not those the scan found");
  Result<CompiledScene> compiled = compile_scene(scene);
  if (!compiled) return;
  const std::string& source = compiled->source;
  for (const std::string& m : code->macros) {
    const std::size_t defined = source.rfind("#define " + m);
    const std::size_t undefined = source.rfind("\n#undef " + m + "\n");
    if (undefined == std::string::npos || (defined != std::string::npos && defined > undefined))
      out.push_back("the generated shader leaves the custom macro " + m + " defined after the file");
  }
  if (text.find("/*") != std::string::npos || text.find('\\') != std::string::npos) return;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const std::size_t hash = line.find_first_not_of(" \t\r");
    if (hash == std::string::npos || line[hash] != '#') continue;
    std::size_t word = line.find_first_not_of(" \t", hash + 1);
    if (word == std::string::npos) continue;
    const std::size_t word_end = line.find_first_of(" \t\r(", word);
    const std::string d = line.substr(word, word_end == std::string::npos ? std::string::npos : word_end - word);
    if (d == "line" || d == "version" || d == "include" || d == "pragma")
      out.push_back("an accepted custom file holds #" + d);
    if (d == "extension") {
      const std::size_t n = line.find_first_not_of(" \t", word + 9);
      const std::string name = n == std::string::npos ? "" : line.substr(n, line.find_first_of(" \t:\r", n) - n);
      const std::vector<std::string>& allowed = allowed_custom_extensions();
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
        out.push_back("an accepted custom file enables #extension " + name);
    }
  }
}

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
  check_containment(text, file, *scene, out);
  return out;
}

}  // namespace procsdf::fuzz
