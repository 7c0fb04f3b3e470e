// See procsdf_import.h. The steps: world and render settings, embedded custom code (parsed into the
// scene's type registry), materials, then the node graph rebuilt from its pins and links, walking
// from the Final node so that only what ProcSDF would render is imported.
#include "procsdf/procsdf_import.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <unordered_map>

#include "located_json.h"
#include "procsdf/custom_types.h"
#include "procsdf/limits.h"
#include "scene_checks.h"

namespace procsdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string snake(const std::string& name) {
  std::string out;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c))) out += char(std::tolower(static_cast<unsigned char>(c)));
    else if (!out.empty() && out.back() != '_') out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  return out.empty() ? "node" : out;
}

// How a built-in ProcSDF node maps to ours: the type and how its stored values become our
// parameters (in our row's order).
struct BuiltinMapping {
  std::string type;
  int floats = 0, vec3s = 0;  // how many values ProcSDF stores
  std::function<ParamValues(const std::vector<double>& f, const std::vector<glm::dvec3>& v)> params;
};

ParamValue fv(double x) { return ParamValue{glm::dvec3(x, 0, 0), {}}; }
ParamValue vv(const glm::dvec3& x) { return ParamValue{x, {}}; }

const std::map<std::string, BuiltinMapping>& builtin_mappings() {
  using F = std::vector<double>;
  using V = std::vector<glm::dvec3>;
  static const std::map<std::string, BuiltinMapping> m = {
      {"Sphere", {"sphere", 1, 0, [](const F& f, const V&) { return ParamValues{fv(f[0])}; }}},
      {"Box", {"box", 0, 1, [](const F&, const V& v) { return ParamValues{vv(v[0])}; }}},
      // ProcSDF's round box and box frame take half extents; the round box's rounding lies
      // outside them (Quilez's formula), ours inside `size`.
      {"RoundBox", {"round_box", 1, 1, [](const F& f, const V& v) {
         return ParamValues{vv(2.0 * (v[0] + glm::dvec3(std::max(f[0], 0.0)))), fv(f[0])};
       }}},
      {"BoxFrame", {"box_frame", 1, 1, [](const F& f, const V& v) { return ParamValues{vv(2.0 * v[0]), fv(f[0])}; }}},
      {"Torus", {"torus", 2, 0, [](const F& f, const V&) { return ParamValues{fv(f[0]), fv(f[1])}; }}},
      {"Cone", {"cone", 3, 0, [](const F& f, const V&) {
         return ParamValues{fv(std::atan2(f[0], f[1]) * 180.0 / kPi), fv(f[2])};
       }}},
      {"Capsule", {"capsule", 1, 2, [](const F& f, const V& v) { return ParamValues{vv(v[0]), vv(v[1]), fv(f[0])}; }}},
      {"Cylinder", {"cylinder", 1, 2, [](const F& f, const V& v) { return ParamValues{vv(v[0]), vv(v[1]), fv(f[0])}; }}},
      {"Union", {"union", 0, 0, [](const F&, const V&) { return ParamValues{}; }}},
      {"Intersection", {"intersection", 0, 0, [](const F&, const V&) { return ParamValues{}; }}},
      {"Subtraction", {"subtraction", 0, 0, [](const F&, const V&) { return ParamValues{}; }}},
      {"Round", {"round", 1, 0, [](const F& f, const V&) { return ParamValues{fv(f[0])}; }}},
      {"Onion", {"onion", 1, 0, [](const F& f, const V&) { return ParamValues{fv(f[0])}; }}},
      {"Translation", {"translate", 0, 1, [](const F&, const V& v) { return ParamValues{vv(v[0])}; }}},
      {"Rotation_X", {"rotate_x", 1, 0, [](const F& f, const V&) { return ParamValues{fv(f[0])}; }}},
      {"Rotation_Y", {"rotate_y", 1, 0, [](const F& f, const V&) { return ParamValues{fv(f[0])}; }}},
      {"Rotation_Z", {"rotate_z", 1, 0, [](const F& f, const V&) { return ParamValues{fv(f[0])}; }}},
      {"Scale", {"scale", 1, 0, [](const F& f, const V&) { return ParamValues{fv(f[0])}; }}},
  };
  return m;
}

class ProcsdfImporter {
 public:
  ProcsdfImporter(const LocatedJson& doc, std::string file, const LoadOptions& options)
      : doc_(doc), root_(doc.root), file_(std::move(file)), options_(options) {}

  Result<Scene> run() {
    scene_.source_file = file_;
    if (!root_.is_object()) return make_error("a .procsdf file holds one JSON object", file_, 1);
    for (const char* section : {"worldSettings", "renderSettings", "nodeGraphSettings", "materialSettings"})
      if (!root_.contains(section) || !root_[section].is_object())
        error("", "", std::string("missing the \"") + section + "\" section (a .procsdf file has worldSettings, "
                      "renderSettings, nodeGraphSettings and materialSettings)");
    if (!errors_.empty()) return errors_;
    graph_members_ = members_of(root_["nodeGraphSettings"]);
    material_members_ = members_of(root_["materialSettings"]);
    read_world(root_["worldSettings"]);
    read_render(root_["renderSettings"]);
    read_custom_code();
    if (!errors_.empty() && !options_.allow_custom_code) return errors_;  // the refusals alone
    read_materials(root_["materialSettings"]);
    read_graph(root_["nodeGraphSettings"]);
    if (!errors_.empty()) return errors_;
    if (types_->has_custom_types()) scene_.types = types_;
    Diagnostics problems = validate_scene(scene_);
    if (!problems.empty()) return problems;
    scene_.warnings = warnings_;
    return std::move(scene_);
  }

 private:
  // A section's members by key. ProcSDF's sections hold one member per node or material id, and
  // the ordered JSON object's own look-up scans every member: quadratic over a large project
  // (half a minute for 40,000 nodes), where this index is not.
  using Members = std::unordered_map<std::string, const Json*>;
  static Members members_of(const Json& section) {
    Members out;
    for (auto it = section.begin(); it != section.end(); ++it) out.emplace(it.key(), &it.value());
    return out;
  }
  static const Json* find(const Members& members, const std::string& key) {
    auto it = members.find(key);
    return it == members.end() ? nullptr : it->second;
  }

  int line(std::string ptr) const {
    for (;;) {
      if (int l = doc_.line_of(ptr)) return l;
      if (ptr.empty()) return 0;
      ptr = ptr.substr(0, ptr.rfind('/'));
    }
  }
  void error(const std::string& ptr, const std::string& node, const std::string& message) {
    errors_.push_back(make_error(message, file_, line(ptr), node));
  }
  void warning(const std::string& ptr, const std::string& node, const std::string& message, const char* subject = "node") {
    Diagnostic d = make_error(message, file_, line(ptr), node);
    d.severity = Severity::Warning;
    d.subject = subject;
    warnings_.push_back(std::move(d));
  }

  double number(const Json& obj, const char* key, double fallback) {
    return obj.contains(key) && obj[key].is_number() ? obj[key].get<double>() : fallback;
  }
  static bool as_vec3(const Json& v, glm::dvec3& out) {
    if (!v.is_array() || v.size() != 3) return false;
    for (int i = 0; i < 3; ++i) {
      if (!v[std::size_t(i)].is_number()) return false;
      out[i] = v[std::size_t(i)].get<double>();
    }
    return std::isfinite(out.x) && std::isfinite(out.y) && std::isfinite(out.z);
  }
  // A colour as the renderer takes it, in [0, 1e6] per channel, with a warning when that changes it.
  glm::dvec3 colour(const glm::dvec3& stored, const std::string& ptr, const std::string& what) {
    const glm::dvec3 taken = glm::clamp(stored, 0.0, 1e6);
    if (taken != stored)
      warning(ptr, "", what + " [" + number_text(stored.x) + ", " + number_text(stored.y) + ", " + number_text(stored.z) +
                           "] is outside [0, 1e+06]; clamped to [" + number_text(taken.x) + ", " + number_text(taken.y) +
                           ", " + number_text(taken.z) + "]");
    return taken;
  }
  glm::dvec3 vec3(const Json& obj, const char* key, glm::dvec3 fallback, const std::string& ptr) {
    if (!obj.contains(key)) return fallback;
    glm::dvec3 v;
    if (!as_vec3(obj[key], v)) {
      error(ptr + "/" + key, "", std::string("\"") + key + "\" must be an array of 3 numbers");
      return fallback;
    }
    return v;
  }

  // ProcSDF's camera has no look-at: it sits at cameraOrigin and looks down -Z with +Y up, through
  // an image plane 2 high at distance focalLength, so tan(fov_y / 2) = 1 / focalLength.
  void read_world(const Json& w) {
    Camera& c = scene_.camera;
    c.position = vec3(w, "cameraOrigin", glm::dvec3(0, 0, 5), "/worldSettings");
    // Within the range our scene files allow (so a converted project loads back), where the
    // target one unit ahead is still a different point.
    constexpr double kFar = 1e12;
    if (glm::any(glm::greaterThan(glm::abs(c.position), glm::dvec3(kFar)))) {
      const glm::dvec3 clamped = glm::clamp(c.position, -kFar, kFar);
      warning("/worldSettings/cameraOrigin", "", "cameraOrigin [" + number_text(c.position.x) + ", " +
                  number_text(c.position.y) + ", " + number_text(c.position.z) + "] is farther out than " +
                  number_text(kFar) + "; clamped to [" + number_text(clamped.x) + ", " + number_text(clamped.y) +
                  ", " + number_text(clamped.z) + "]");
      c.position = clamped;
    }
    c.target = c.position - glm::dvec3(0, 0, 1);
    c.up = glm::dvec3(0, 1, 0);
    double focal = number(w, "focalLength", 1.0);
    if (!(focal > 0) || !std::isfinite(focal)) {
      warning("/worldSettings/focalLength", "", "focalLength " + number_text(focal) + " is not positive; using 1");
      focal = 1.0;
    }
    c.fov_y = 2.0 * std::atan(1.0 / focal) * 180.0 / kPi;
    if (c.fov_y > 179.0) {
      warning("/worldSettings/focalLength", "", "focalLength " + number_text(focal) + " gives a field of view over 179 degrees; using 179");
      c.fov_y = 179.0;
    } else if (c.fov_y < 0.01) {
      warning("/worldSettings/focalLength", "", "focalLength " + number_text(focal) + " gives a field of view under 0.01 degrees; using 0.01");
      c.fov_y = 0.01;
    }
    // ProcSDF's sky: lerp(bottom, top, 0.5 (dir.y + 1)), which is ours.
    scene_.world.sky_top = colour(vec3(w, "horizonTopColor", glm::dvec3(1), "/worldSettings"), "/worldSettings/horizonTopColor", "horizonTopColor");
    scene_.world.sky_bottom = colour(vec3(w, "horizonBottomColor", glm::dvec3(0.5, 0.7, 1.0), "/worldSettings"),
                                     "/worldSettings/horizonBottomColor", "horizonBottomColor");
    scene_.world.sky_strength = 1;
  }

  void read_render(const Json& r) {
    RenderSettings& s = scene_.render;
    const std::string ptr = "/renderSettings/renderValues";
    if (r.contains("renderValues")) {
      const Json& v = r["renderValues"];
      const char* names[4] = {"Max Depth", "Samples", "Number of steps", "Maximum Trace Distance"};
      // Each value as stored, or an error where it is not a finite number; then clamped to what
      // the renderer takes (rounded where it counts), with a warning whenever that changes it.
      auto value = [&](std::size_t i, double fallback, double lo, double hi, bool whole) {
        if (!v.is_array() || i >= v.size()) return fallback;
        if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) {
          error(ptr, "", std::string("renderValues[") + std::to_string(i) + "] (" + names[i] + ") is " + v[i].dump() +
                             "; expected a finite number");
          return fallback;
        }
        const double stored = v[i].get<double>();
        const double taken = std::clamp(whole ? std::round(stored) : stored, lo, hi);
        if (taken != stored)
          warning(ptr, "", std::string("renderValues[") + std::to_string(i) + "] (" + names[i] + ") " + number_text(stored) +
                               (whole && std::round(stored) != stored && std::round(stored) >= lo && std::round(stored) <= hi
                                    ? " is not a whole number; rounded to "
                                    : " is outside [" + number_text(lo) + ", " + number_text(hi) + "]; clamped to ") +
                               number_text(taken));
        return taken;
      };
      if (!v.is_array() || v.size() != 4) error(ptr, "", "renderValues must be 4 numbers: Max Depth, Samples, Number of steps, Maximum Trace Distance");
      const double depth = value(0, 25, 1.0, 1025.0, true);
      const double samples = value(1, 10, 1.0, double(1 << 24), true);
      const double steps = value(2, 256, 1.0, double(1 << 20), true);
      // Max Depth counts the segments of a path: ProcSDF traced `depth` rays, so depth - 1 bounces.
      s.max_bounces = int(depth) - 1;
      s.samples = int(samples);
      // ProcSDF's march, out of steps, went on along the same ray with one depth less, so a ray
      // could take up to steps x depth steps in all; that is the budget a ray gets here.
      s.max_steps = int(std::clamp(steps * depth, steps, std::max(steps, 4096.0)));
      s.max_distance = value(3, 1000, 1e-3, 1e12, false);
    }
    if (r.contains("renderDebugValues") && r["renderDebugValues"].is_array()) {
      const Json& flags = r["renderDebugValues"];
      auto flag = [&](std::size_t i) { return i < flags.size() && flags[i].is_boolean() && flags[i].get<bool>(); };
      glm::dvec3 colors[3] = {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)};
      if (r.contains("renderDebugColor") && r["renderDebugColor"].is_array())
        for (std::size_t i = 0; i < 3 && i < r["renderDebugColor"].size(); ++i)
          if (!as_vec3(r["renderDebugColor"][i], colors[i]))
            error("/renderSettings/renderDebugColor", "", "renderDebugColor must be 3 colours [r, g, b]");
      if (flag(0)) {  // DEBUG is the master switch of the other three
        const std::string at = "/renderSettings/renderDebugColor";
        if (flag(1)) s.debug_bounces_color = colour(colors[0], at, "renderDebugColor[0]");
        if (flag(2)) s.debug_distance_color = colour(colors[1], at, "renderDebugColor[1]");
        if (flag(3)) s.debug_steps_color = colour(colors[2], at, "renderDebugColor[2]");
      }
    }
  }

  // Embedded GLSL, from either section, by file name. Each file is parsed as a custom type of the
  // scene; its diagnostics name "<project>[<file>]".
  void read_custom_code() {
    std::vector<CustomSource> sources;
    for (const char* section : {"nodeGraphSettings", "materialSettings"}) {
      const Json& s = root_[section];
      if (!s.contains("customFileContent")) continue;
      const Json& files = s["customFileContent"];
      if (!files.is_object()) {
        error(std::string("/") + section + "/customFileContent", "", "customFileContent must map file names to GLSL text");
        continue;
      }
      for (auto it = files.begin(); it != files.end(); ++it) {
        if (!it.value().is_string()) {
          error(std::string("/") + section + "/customFileContent/" + json_pointer_token(it.key()), "",
                "embedded custom code '" + it.key() + "' must be a string of GLSL");
          continue;
        }
        if (!options_.allow_custom_code) {
          error(std::string("/") + section + "/customFileContent/" + json_pointer_token(it.key()), "",
                "embedded custom code '" + it.key() + "' is refused: custom code is GLSL that runs on the "
                "device, and custom code is not allowed here (--no-custom-code; LoadOptions::allow_custom_code); "
                "load the project without that option only if you trust it");
          continue;
        }
        embedded_.insert(it.key());
        sources.push_back({embedded_name(it.key()), it.value().get<std::string>()});
      }
    }
    if (sources.empty()) return;
    CustomTypes custom = make_type_registry(sources);
    errors_.insert(errors_.end(), custom.errors.begin(), custom.errors.end());
    types_ = std::move(custom.registry);
  }

  std::string embedded_name(const std::string& file) const { return file_ + "[" + file + "]"; }

  // A custom type named by a node or material, with an error naming the missing file when the
  // project refers to code it does not embed.
  bool custom_code_present(const Json& obj, const std::string& ptr, const std::string& who, const std::string& section) {
    const std::string file = obj.contains("fileName") && obj["fileName"].is_string() ? obj["fileName"].get<std::string>() : "";
    if (!file.empty() && !embedded_.count(file)) {
      error(ptr, who, "uses custom code '" + file + "', which this file does not embed (" + section +
                          ".customFileContent has no '" + file + "'); add the file's text there, or convert the "
                          "project with the file beside it and list it in \"custom\"");
      return false;
    }
    return true;
  }

  // Parameter values outside what our types allow are clamped, with a warning that says so.
  void clamp_params(const std::vector<ParamSpec>& specs, ParamValues& values, const std::string& ptr,
                    const std::string& who, const char* subject) {
    for (std::size_t i = 0; i < specs.size() && i < values.size(); ++i) {
      const ParamSpec& spec = specs[i];
      if (spec.kind == ParamKind::Name) continue;
      std::string problem = param_value_problem(spec, values[i].v);
      if (problem.empty()) continue;
      glm::dvec3 v = values[i].v;
      for (int c = 0; c < 3; ++c) v[c] = std::isfinite(v[c]) ? std::clamp(v[c], spec.min, spec.max) : spec.default_value[c];
      if (spec.nonzero_length && glm::length(v) == 0.0) v = spec.default_value;
      values[i].v = v;
      warning(ptr, who, problem + "; clamped to " +
                            (spec.kind == ParamKind::Vec3 ? "[" + number_text(v.x) + ", " + number_text(v.y) + ", " + number_text(v.z) + "]"
                                                          : number_text(v.x)),
              subject);
    }
  }

  // A stored value that is not a finite number ("NaN" as text, null, a huge exponent) is an error
  // at its place: taking it as 0 would turn a damaged radius into a silently missing shape.
  std::vector<double> floats_of(const Json& obj, const std::string& ptr, const std::string& who, const char* subject) {
    std::vector<double> out;
    if (obj.contains("inputFloat") && obj["inputFloat"].is_array())
      for (std::size_t i = 0; i < obj["inputFloat"].size(); ++i) {
        const Json& x = obj["inputFloat"][i];
        if (!x.is_number() || !std::isfinite(x.get<double>())) {
          error(ptr + "/inputFloat/" + std::to_string(i), who,
                std::string(subject) + " value inputFloat[" + std::to_string(i) + "] is " + x.dump() +
                    "; expected a finite number");
          out.push_back(0.0);
          continue;
        }
        out.push_back(x.get<double>());
      }
    return out;
  }
  std::vector<glm::dvec3> vec3s_of(const Json& obj, const std::string& ptr, const std::string& who, const char* subject) {
    std::vector<glm::dvec3> out;
    if (obj.contains("inputFloat3") && obj["inputFloat3"].is_array())
      for (std::size_t i = 0; i < obj["inputFloat3"].size(); ++i) {
        glm::dvec3 v(0.0);
        if (!as_vec3(obj["inputFloat3"][i], v))
          error(ptr + "/inputFloat3/" + std::to_string(i), who,
                std::string(subject) + " value inputFloat3[" + std::to_string(i) + "] is " +
                    obj["inputFloat3"][i].dump() + "; expected 3 finite numbers");
        out.push_back(v);
      }
    return out;
  }

  // Pads or trims stored values to the count a type expects, warning when they differ.
  template <class T>
  void fit_count(std::vector<T>& values, std::size_t want, T fill, const std::string& ptr, const std::string& who,
                 const char* what, const char* subject) {
    if (values.size() == want) return;
    warning(ptr, who, std::string("has ") + std::to_string(values.size()) + " " + what + " values where " +
                          std::to_string(want) + " are expected; " + (values.size() < want ? "the missing ones are taken as defaults" : "the extra ones are ignored"),
            subject);
    values.resize(want, fill);
  }

  void read_materials(const Json& ms) {
    if (!ms.contains("materialID") || !ms["materialID"].is_array()) {
      error("/materialSettings", "", "materialSettings needs \"materialID\", the list of material ids");
      return;
    }
    for (const Json& id_json : ms["materialID"]) {
      const std::string id = id_json.is_number_integer() ? std::to_string(id_json.get<long long>())
                                                          : (id_json.is_string() ? id_json.get<std::string>() : "?");
      const std::string ptr = "/materialSettings/" + json_pointer_token(id);
      const std::string name = "material_" + id;
      const Json* entry = find(material_members_, id);
      if (!entry || !entry->is_object()) {
        error("/materialSettings/materialID", name, "materialID lists " + id + ", but materialSettings has no entry \"" + id + "\"");
        continue;
      }
      const Json& m = *entry;
      const std::string kind = m.contains("materialType") && m["materialType"].is_string() ? m["materialType"].get<std::string>() : "";
      glm::dvec3 color = glm::dvec3(0.8);
      if (m.contains("color") && !as_vec3(m["color"], color)) error(ptr + "/color", name, "color must be 3 numbers");
      std::vector<double> f = floats_of(m, ptr, name, "material");
      Material mat;
      mat.name = name;
      mat.line = line(ptr);
      auto material_warning = [&](const std::string& message) { warning(ptr, name, message, "material"); };
      if (kind == "Diffuse") {
        mat.type = "diffuse";
        mat.params = {vv(color)};
      } else if (kind == "Metal") {
        fit_count(f, 1, 0.0, ptr, name, "float", "material");
        mat.type = "metal";
        mat.params = {vv(color), fv(f[0])};
      } else if (kind == "Dielectric") {
        fit_count(f, 2, 0.0, ptr, name, "float", "material");
        double ior = f[0];
        // ProcSDF's slider stopped at 1, so its users picked IORs below 1. An IOR in (0, 1) bends
        // light as its reciprocal does with the sides swapped, so it is read as 1 / IOR (0.81 ->
        // 1.23); 0 or less means nothing and becomes glass (1.5).
        if (!(ior > 0) || !std::isfinite(ior)) {
          material_warning("IOR " + number_text(ior) + " cannot be an index of refraction; using 1.5 (glass)");
          ior = 1.5;
        } else if (ior < 1.0) {
          const double inverse = std::min(1.0 / ior, 10.0);
          material_warning("IOR " + number_text(ior) + " is below 1 (ProcSDF's slider stopped at 1); read as its reciprocal " +
                           number_text(std::round(inverse * 1000) / 1000));
          ior = inverse;
        }
        mat.type = "dielectric";
        mat.params = {vv(color), fv(ior), fv(f[1])};
      } else if (kind == "Light") {
        // ProcSDF stored an energy but showed a light as its colour: strength is the energy when
        // it is positive, else 1.
        mat.type = "emissive";
        mat.params = {vv(color), fv(!f.empty() && f[0] > 0 ? f[0] : 1.0)};
      } else if (kind == "Custom") {
        const std::string custom = m.contains("customName") && m["customName"].is_string() ? m["customName"].get<std::string>() : "";
        if (!custom_code_present(m, ptr, name, "materialSettings")) continue;
        const MaterialType* t = types_->find_material_type(custom);
        if (!t || !t->custom) {
          error(ptr, name, "custom material '" + custom + "' is not defined by the embedded custom code");
          continue;
        }
        mat.type = custom;
        std::size_t vec3_count = 0, float_count = 0;
        for (std::size_t i = 1; i < t->params.size(); ++i) (t->params[i].kind == ParamKind::Vec3 ? vec3_count : float_count)++;
        std::vector<glm::dvec3> v = vec3s_of(m, ptr, name, "material");
        fit_count(v, vec3_count, glm::dvec3(0), ptr, name, "vec3", "material");
        fit_count(f, float_count, 0.0, ptr, name, "float", "material");
        mat.params = {vv(color)};
        for (const glm::dvec3& x : v) mat.params.push_back(vv(x));
        for (double x : f) mat.params.push_back(fv(x));
      } else {
        error(ptr + "/materialType", name, "unknown materialType '" + kind + "'; ProcSDF's are Diffuse, Metal, Dielectric, Light and Custom");
        continue;
      }
      const MaterialType* type = types_->find_material_type(mat.type);
      clamp_params(type->params, mat.params, ptr, name, "material");
      scene_.materials.push_back(std::move(mat));
    }
  }

  struct Pin {
    std::string node_id;
    std::size_t index;
  };

  void read_graph(const Json& g) {
    if (!g.contains("nodeID") || !g["nodeID"].is_array()) {
      error("/nodeGraphSettings", "", "nodeGraphSettings needs \"nodeID\", the list of node ids");
      return;
    }
    std::vector<std::string> ids;
    for (const Json& id : g["nodeID"])
      ids.push_back(id.is_number_integer() ? std::to_string(id.get<long long>()) : (id.is_string() ? id.get<std::string>() : "?"));
    std::map<long long, Pin> input_pins, output_pins;
    std::string final_id;
    for (const std::string& id : ids) {
      const Json* entry = find(graph_members_, id);
      if (!entry || !entry->is_object()) {
        error("/nodeGraphSettings/nodeID", "", "nodeID lists " + id + ", but nodeGraphSettings has no entry \"" + id + "\"");
        continue;
      }
      const Json& n = *entry;
      auto pins = [&](const char* key, std::map<long long, Pin>& into) {
        if (!n.contains(key) || !n[key].is_array()) return;
        for (std::size_t i = 0; i < n[key].size(); ++i)
          if (n[key][i].is_number_integer()) into[n[key][i].get<long long>()] = Pin{id, i};
      };
      pins("inputIDs", input_pins);
      pins("outputIDS", output_pins);
      if (name_of(n) == "Final node") final_id = id;
    }
    if (final_id.empty()) {
      error("/nodeGraphSettings", "", "the graph has no Final node, so nothing would be rendered");
      return;
    }
    // links: for each input pin, the node whose output feeds it (the Final node's pin takes many)
    std::map<std::string, std::map<std::size_t, std::vector<std::string>>> sources;
    if (const Json* links = find(graph_members_, "nodeLink"); links && links->is_array()) {
      for (std::size_t i = 0; i < links->size(); ++i) {
        const Json& l = (*links)[i];
        const std::string ptr = "/nodeGraphSettings/nodeLink/" + std::to_string(i);
        if (!l.is_array() || l.size() != 2 || !l[0].is_number_integer() || !l[1].is_number_integer()) {
          error(ptr, "", "each nodeLink entry must be [output pin id, input pin id]");
          continue;
        }
        auto out = output_pins.find(l[0].get<long long>());
        auto in = input_pins.find(l[1].get<long long>());
        if (out == output_pins.end() || in == input_pins.end()) {
          error(ptr, "", "nodeLink " + l.dump() + " names a pin that no node has (" +
                             (out == output_pins.end() ? "output " + l[0].dump() : "input " + l[1].dump()) + ")");
          continue;
        }
        sources[in->second.node_id][in->second.index].push_back(out->second.node_id);
      }
    }
    // The objects, in the order nodeID numbers them.
    std::set<std::string> final_inputs;
    for (const std::string& s : sources[final_id][0]) final_inputs.insert(s);
    if (final_inputs.empty())
      error(node_ptr(final_id), who(final_id), "no node is linked to the Final node, so nothing would be rendered; "
                                               "link an Object node to it");
    for (const std::string& id : ids) {
      if (!final_inputs.count(id)) continue;
      if (name_of(*find(graph_members_, id)) != "Object node") {
        error(node_ptr(id), who(id), "is linked to the Final node, which takes Object nodes only");
        continue;
      }
      scene_.objects.push_back(import_node(g, id, sources));
    }
    for (const std::string& id : ids)
      if (id != final_id && !imported_.count(id) && find(graph_members_, id) && find(graph_members_, id)->is_object())
        warning(node_ptr(id), who(id), "is not connected to the Final node; it is left out");
  }

  static std::string name_of(const Json& n) {
    return n.contains("nodeName") && n["nodeName"].is_string() ? n["nodeName"].get<std::string>() : "";
  }
  std::string node_ptr(const std::string& id) const { return "/nodeGraphSettings/" + json_pointer_token(id); }
  std::string who(const std::string& id) const {
    const Json* n = find(graph_members_, id);
    return id + " (" + (n ? name_of(*n) : std::string("?")) + ")";
  }

  // Imports node `id` and what feeds it (depth first, each node once); returns its scene name.
  // `depth` counts the nodes above it, so a chain too deep for the recursion is an error here.
  std::string import_node(const Json& g, const std::string& id,
                          std::map<std::string, std::map<std::size_t, std::vector<std::string>>>& sources,
                          int depth = 1) {
    if (auto it = imported_.find(id); it != imported_.end()) return it->second;
    const Json& n = *find(graph_members_, id);
    const std::string ptr = node_ptr(id);
    const std::string proc_name = name_of(n);
    Node node;
    node.name = snake(proc_name) + "_" + id;
    node.line = line(ptr);
    imported_[id] = node.name;  // before the inputs: a cycle then ends here and validate_scene reports it
    if (depth > limits::kMaxGraphDepth) {
      if (!too_deep_) error(ptr, who(id), "the graph is more than " + std::to_string(limits::kMaxGraphDepth) +
                                              " nodes deep here, counted from the Final node; expected at most " +
                                              std::to_string(limits::kMaxGraphDepth) +
                                              " nodes along any chain of links (docs/ROBUSTNESS.md, \"Limits\")");
      too_deep_ = true;
      return node.name;
    }
    const std::size_t pin_count = n.contains("inputIDs") && n["inputIDs"].is_array() ? n["inputIDs"].size() : 0;
    for (std::size_t pin = 0; pin < pin_count; ++pin) {
      const std::vector<std::string>& from = sources[id][pin];
      if (from.empty()) {
        error(ptr, who(id), "input pin " + std::to_string(pin + 1) + " is not linked to any node");
        continue;
      }
      if (from.size() > 1) error(ptr, who(id), "input pin " + std::to_string(pin + 1) + " has " + std::to_string(from.size()) + " links; it takes one");
      if (const Json* input = find(graph_members_, from[0]); !input || !input->is_object()) continue;
      node.inputs.push_back(import_node(g, from[0], sources, depth + 1));
    }
    std::vector<double> f = floats_of(n, ptr, who(id), "node");
    std::vector<glm::dvec3> v = vec3s_of(n, ptr, who(id), "node");
    if (proc_name == "Object node") {
      node.type = "object";
      const std::string material = n.contains("materialID") && n["materialID"].is_string() ? n["materialID"].get<std::string>()
                                   : n.contains("materialID") && n["materialID"].is_number_integer() ? std::to_string(n["materialID"].get<long long>())
                                                                                                     : "";
      if (material.empty()) error(ptr, who(id), "an Object node needs a materialID");
      node.params = {ParamValue{glm::dvec3(0), "material_" + material}};
      if (!material.empty() && !scene_.find_material("material_" + material))
        error(ptr, who(id), "materialID " + material + " is not a material of materialSettings");
    } else if (auto m = builtin_mappings().find(proc_name); m != builtin_mappings().end()) {
      node.type = m->second.type;
      fit_count(f, std::size_t(m->second.floats), 0.0, ptr, who(id), "float", "node");
      fit_count(v, std::size_t(m->second.vec3s), glm::dvec3(0), ptr, who(id), "vec3", "node");
      node.params = m->second.params(f, v);
    } else {
      if (!custom_code_present(n, ptr, who(id), "nodeGraphSettings")) return node.name;
      const NodeType* t = types_->find_node_type(proc_name);
      if (!t || !t->custom) {
        error(ptr, who(id), "node type '" + proc_name + "' is neither one of ProcSDF's nor defined by the embedded custom code");
        return node.name;
      }
      node.type = proc_name;
      std::size_t vec3_count = 0, float_count = 0;
      for (const ParamSpec& p : t->params) (p.kind == ParamKind::Vec3 ? vec3_count : float_count)++;
      fit_count(v, vec3_count, glm::dvec3(0), ptr, who(id), "vec3", "node");
      fit_count(f, float_count, 0.0, ptr, who(id), "float", "node");
      for (const glm::dvec3& x : v) node.params.push_back(vv(x));
      for (double x : f) node.params.push_back(fv(x));
    }
    const NodeType* type = types_->find_node_type(node.type);
    clamp_params(type->params, node.params, ptr, who(id), "node");
    if (node.type == "cone") {
      // ProcSDF's cone (Quilez's) has its apex at the origin and its base at y = -height; ours
      // stands on y = 0, so it moves down by its height.
      Node shape = node;
      shape.name = node.name + "_shape";
      node.type = "translate";
      node.params = {vv(glm::dvec3(0, -shape.params[1].v.x, 0))};
      node.inputs = {shape.name};
      scene_.nodes.push_back(std::move(shape));
    }
    scene_.nodes.push_back(std::move(node));
    return imported_[id];
  }

  const LocatedJson& doc_;
  const Json& root_;
  std::string file_;
  Scene scene_;
  std::shared_ptr<const TypeRegistry> types_ = TypeRegistry::builtin();
  LoadOptions options_;
  bool too_deep_ = false;
  std::set<std::string> embedded_;
  std::map<std::string, std::string> imported_;  // ProcSDF node id -> scene node name
  Members graph_members_, material_members_;
  Diagnostics errors_, warnings_;
};

}  // namespace

bool is_procsdf_project(const std::string& path, const std::string& text) {
  const std::string ext = ".procsdf";
  if (path.size() >= ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0) return true;
  return text.find("\"nodeGraphSettings\"") != std::string::npos && text.find("\"nodes\"") == std::string::npos;
}

Result<Scene> import_procsdf(const std::string& text, const std::string& file_name, const LoadOptions& options) {
  if (text.size() > limits::kMaxSceneFileBytes)
    return make_error("the project is " + std::to_string(text.size()) + " bytes; expected at most " +
                          std::to_string(limits::kMaxSceneFileBytes) + " (docs/ROBUSTNESS.md, \"Limits\")",
                      file_name);
  Result<LocatedJson> doc = parse_located_json(text, file_name);
  if (!doc) return doc.errors();
  return ProcsdfImporter(*doc, file_name, options).run();
}

}  // namespace procsdf
