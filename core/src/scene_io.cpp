// Scene files: JSON (docs/SCENE_FORMAT.md) to a validated Scene and back. Unknown keys are errors that
// list the valid names; each message names the file, the line, the node and what was expected.
#include "procsdf/scene_io.h"

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>
#include <type_traits>
#include <variant>

#include "located_json.h"
#include "procsdf/compiled_scene.h"
#include "procsdf/custom_types.h"
#include "procsdf/file_output.h"
#include "procsdf/limits.h"
#include "procsdf/procsdf_import.h"
#include "scene_checks.h"
#include "scene_fields.h"

namespace procsdf {
namespace {

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

namespace fs = std::filesystem;

std::string limit_text() { return " (docs/ROBUSTNESS.md, \"Limits\")"; }

// How read_limited says a file could not be opened: this, then the system's reason.
constexpr std::string_view kCannotOpen = "cannot be opened: ";

// The system's reason when read_limited's `problem` is that the file could not be opened.
std::optional<std::string> open_failure(const std::string& problem) {
  if (problem.rfind(kCannotOpen, 0) != 0) return std::nullopt;
  return problem.substr(kCannotOpen.size());
}

// Reads a whole file of at most `limit` bytes. A larger one is refused by its size before any of
// it is read, and one that has no size (a pipe, a device) stops being read once it passes the
// limit. Returns "" or what went wrong, worded to follow the file's name.
std::string read_limited(const fs::path& path, std::size_t limit, std::string& out) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return "is a folder, not a file";
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > limit)
    return "is " + std::to_string(size) + " bytes; expected at most " + std::to_string(limit) + limit_text();
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::string(kCannotOpen) + std::strerror(errno);
  out.clear();
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    out.append(buffer, std::size_t(in.gcount()));
    if (out.size() > limit) return "is more than " + std::to_string(limit) + " bytes; expected at most that" + limit_text();
  }
  if (in.bad()) return "could not be read";
  return {};
}

// Why a custom entry may not be used from a scene in `folder` (symbolic links resolved), or ""
// when it lies in that folder or below it. `resolved` is where it leads.
std::string outside_problem(const fs::path& folder, const std::string& entry, fs::path& resolved) {
  std::error_code ec;
  const fs::path base_abs = fs::absolute(folder.empty() ? fs::path(".") : folder, ec);
  fs::path base = fs::weakly_canonical(base_abs, ec);
  if (ec) base = base_abs.lexically_normal();
  const fs::path target_abs = base_abs / entry;  // an absolute entry replaces the folder
  resolved = fs::weakly_canonical(target_abs, ec);
  if (ec) resolved = target_abs.lexically_normal();
  auto inside = [](const fs::path& dir, const fs::path& p) {
    auto d = dir.begin(), q = p.begin();
    for (; d != dir.end(); ++d, ++q) {
      if (d->empty() && std::next(d) == dir.end()) break;  // a trailing separator
      if (q == p.end() || *d != *q) return false;
    }
    return q != p.end();
  };
  if (inside(base, resolved)) return {};
  std::string why;
  if (fs::path(entry).is_absolute()) why = "it is an absolute path";
  else if (!inside(base_abs.lexically_normal(), target_abs.lexically_normal())) why = "its '..' leads out of the folder";
  else why = "a symbolic link on the way leads out of the folder";
  return why + ": it resolves to " + resolved.string() + ", which is not inside the scene's folder " + base.string();
}

std::string type_name_of(const Json& v) {
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_boolean()) return "a boolean";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}

// Reads one scene from a located document, collecting every error it meets rather than stopping
// at the first, so a user fixes a file in one pass.
class SceneReader {
 public:
  SceneReader(const LocatedJson& doc, std::string file, const std::vector<CustomSource>& extra_custom,
              const LoadOptions& options)
      : doc_(doc), file_(std::move(file)), extra_custom_(extra_custom), options_(options) {}

  Result<Scene> read() {
    const Json& root = doc_.root;
    scene_.source_file = file_;
    if (!root.is_object()) {
      error("", "", "a scene file must hold one JSON object, got " + type_name_of(root));
      return errors_;
    }
    std::vector<std::string> keys;
    for (const SceneKey& k : scene_keys()) keys.push_back(k.name);
    check_keys(root, "", "", "the scene", keys);
    if (root.contains("procsdf")) {
      const Json& v = root["procsdf"];
      if (!v.is_number())
        value_error("/procsdf", "", "the format version must be a number (\"procsdf\": 1), got " + type_name_of(v));
      else if (v.get<double>() != 1.0)
        value_error("/procsdf", "", "format version " + v.dump() +
                                        " is not supported; this procsdf reads \"procsdf\": 1");
    }
    // For editors (docs/SCENE_FORMAT.md, "Checking a scene as you type"): nothing else reads it.
    if (root.contains("$schema") && !root["$schema"].is_string())
      value_error("/$schema", "", "\"$schema\" must be the address of the scene's JSON Schema (a string), got " +
                                      type_name_of(root["$schema"]));
    if (root.contains("camera")) read_camera(root["camera"]);
    if (root.contains("world")) read_world(root["world"]);
    if (root.contains("render")) read_render(root["render"]);
    if (root.contains("custom")) read_custom(root["custom"]);
    // Refused custom code: its entries alone, not the nodes of types it would have defined.
    if (custom_refused_) return errors_;
    build_types();
    if (root.contains("materials")) read_materials(root["materials"]);
    if (!root.contains("nodes"))
      error("", "", "missing \"nodes\": the scene's node graph, an object of named nodes");
    else
      read_nodes(root["nodes"]);
    if (!root.contains("objects"))
      error("", "", "missing \"objects\": the list of object nodes that make the scene");
    else
      read_objects(root["objects"]);

    if (!errors_.empty()) return errors_;
    if (types_->has_custom_types()) scene_.types = types_;
    Diagnostics graph = validate_scene(scene_, FileLines(*this));
    if (!graph.empty()) return graph;
    return std::move(scene_);
  }

 private:
  int line(const std::string& ptr) const {
    // A value without its own entry (never the case for parsed values) falls back to its parent.
    std::string p = ptr;
    for (;;) {
      if (int l = doc_.line_of(p)) return l;
      if (p.empty()) return 0;
      p = p.substr(0, p.rfind('/'));
    }
  }
  // The line where a value starts, which differs from its key's when it sits on the next line.
  int value_line(const std::string& ptr) const {
    if (doc_.value_lines.count(ptr)) return doc_.value_line_of(ptr);
    return line(ptr);
  }
  // An error about a key or about an object as a whole: at the key's line.
  void error(const std::string& ptr, const std::string& node, const std::string& message) {
    errors_.push_back(make_error(message, file_, line(ptr), node));
    if (ptr.rfind("/materials/", 0) == 0) errors_.back().subject = "material";
  }
  // An error about a value (its type, its range): at the value's own line.
  void value_error(const std::string& ptr, const std::string& node, const std::string& message) {
    errors_.push_back(make_error(message, file_, value_line(ptr), node));
    if (ptr.rfind("/materials/", 0) == 0) errors_.back().subject = "material";
  }

  // The lines validate_scene points at: each input, parameter and "objects" entry where it is.
  class FileLines : public SceneLines {
   public:
    explicit FileLines(const SceneReader& r) : r_(r) {}
    int inputs(const Node& n) const override {
      const std::string ptr = node_ptr(n);
      if (r_.doc_.lines.count(ptr + "/inputs")) return r_.line(ptr + "/inputs");
      if (r_.doc_.lines.count(ptr + "/input")) return r_.line(ptr + "/input");
      return n.line;
    }
    int input(const Node& n, std::size_t i) const override {
      const std::string ptr = node_ptr(n);
      if (r_.doc_.lines.count(ptr + "/input")) return r_.value_line(ptr + "/input");
      const std::string element = ptr + "/inputs/" + std::to_string(i);
      return r_.doc_.lines.count(element) ? r_.value_line(element) : n.line;
    }
    int param(const Node& n, std::size_t i) const override {
      const NodeType* t = r_.types_->find_node_type(n.type);
      if (!t || i >= t->params.size()) return n.line;
      const std::string ptr = node_ptr(n) + "/" + json_pointer_token(t->params[i].name);
      return r_.doc_.lines.count(ptr) ? r_.value_line(ptr) : n.line;
    }
    int material(const Material& m, std::size_t i) const override {
      const MaterialType* t = r_.types_->find_material_type(m.type);
      if (!t || i >= t->params.size()) return m.line;
      const std::string ptr =
          "/materials/" + json_pointer_token(m.name) + "/" + json_pointer_token(t->params[i].name);
      return r_.doc_.lines.count(ptr) ? r_.value_line(ptr) : m.line;
    }
    int objects() const override { return r_.line("/objects"); }
    int object(std::size_t i) const override {
      const std::string ptr = "/objects/" + std::to_string(i);
      return r_.doc_.lines.count(ptr) ? r_.value_line(ptr) : r_.line("/objects");
    }

   private:
    static std::string node_ptr(const Node& n) { return "/nodes/" + json_pointer_token(n.name); }
    const SceneReader& r_;
  };

  void check_keys(const Json& obj, const std::string& ptr, const std::string& node,
                  const std::string& what, const std::vector<std::string>& allowed) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end())
        error(ptr + "/" + json_pointer_token(it.key()), node,
              "unknown key '" + it.key() + "' in " + what + "; expected one of: " + join(allowed));
    }
  }

  bool read_number(const Json& v, const std::string& ptr, const std::string& node,
                   const std::string& what, double min, double max, double& out) {
    if (!v.is_number()) {
      value_error(ptr, node, what + " must be a number, got " + type_name_of(v));
      return false;
    }
    const double d = v.get<double>();
    if (!std::isfinite(d)) {
      value_error(ptr, node, what + " must be a finite number");
      return false;
    }
    if (d < min || d > max) {
      value_error(ptr, node, what + " is " + number_text(d) + "; expected a value in [" +
                                 number_text(min) + ", " + number_text(max) + "]");
      return false;
    }
    out = d;
    return true;
  }

  bool read_vec3(const Json& v, const std::string& ptr, const std::string& node,
                 const std::string& what, double min, double max, glm::dvec3& out) {
    if (!v.is_array() || v.size() != 3) {
      value_error(ptr, node, what + " must be an array of 3 numbers [x, y, z], got " + type_name_of(v) +
                                 (v.is_array() ? " of " + std::to_string(v.size()) : std::string()));
      return false;
    }
    glm::dvec3 r;
    for (int i = 0; i < 3; ++i)
      if (!read_number(v[i], ptr + "/" + std::to_string(i), node, what + "[" + std::to_string(i) + "]",
                       min, max, r[i]))
        return false;
    out = r;
    return true;
  }

  // An integer; a number with a zero fraction ("640.0", as some writers emit) counts as one.
  bool read_int(const Json& v, const std::string& ptr, const std::string& what, long long min,
                long long max, long long& out) {
    const bool integral = v.is_number_integer() ||
                          (v.is_number_float() && std::isfinite(v.get<double>()) &&
                           v.get<double>() == std::floor(v.get<double>()));
    if (!integral) {
      value_error(ptr, "", what + " must be an integer, got " +
                               (v.is_number() ? number_text(v.get<double>()) : type_name_of(v)));
      return false;
    }
    // Range-check in the number's own representation, so nothing out of range is converted (that
    // would wrap or be undefined), and print it as the file wrote it.
    long long value = 0;
    bool in_range;
    if (v.is_number_float()) {
      const double d = v.get<double>();
      in_range = d >= double(min) && d <= double(max);
      if (in_range) value = static_cast<long long>(d);
    } else if (v.is_number_unsigned()) {
      const unsigned long long u = v.get<unsigned long long>();
      in_range = u <= static_cast<unsigned long long>(max) && static_cast<long long>(u) >= min;
      if (in_range) value = static_cast<long long>(u);
    } else {
      value = v.get<long long>();
      in_range = value >= min && value <= max;
    }
    if (!in_range) {
      value_error(ptr, "", what + " is " + (v.is_number_float() ? number_text(v.get<double>()) : v.dump()) +
                               "; expected an integer in [" + std::to_string(min) + ", " +
                               std::to_string(max) + "]");
      return false;
    }
    out = value;
    return true;
  }

  bool expect_object(const Json& v, const std::string& ptr, const std::string& node,
                     const std::string& what) {
    if (v.is_object()) return true;
    value_error(ptr, node, what + " must be a JSON object, got " + type_name_of(v));
    return false;
  }

  // Reads the fields of one block (camera, world, render) through its table: each key given is
  // checked against its row's type and range and, when it passes, fills the row's member. Returns
  // whether every vector given was read (the camera's checks need them all).
  template <class Block>
  bool read_fields(const Json& obj, const std::string& block, const std::vector<BlockField<Block>>& fields,
                   Block& out) {
    bool vectors_read = true;
    for (const BlockField<Block>& f : fields) {
      if (!obj.contains(f.key)) continue;
      const Json& v = obj[f.key];
      const std::string ptr = "/" + block + "/" + f.key;
      std::visit(
          [&](auto member) {
            using T = std::remove_reference_t<decltype(out.*member)>;
            T& slot = out.*member;
            long long i = 0;
            if constexpr (std::is_same_v<T, double>) {
              read_number(v, ptr, "", f.what, f.min, f.max, slot);
            } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint32_t>) {
              if (read_int(v, ptr, f.what, static_cast<long long>(f.min), static_cast<long long>(f.max), i))
                slot = T(i);
            } else if constexpr (std::is_same_v<T, bool>) {
              read_bool(v, ptr, f.what, slot);
            } else if constexpr (std::is_same_v<T, glm::dvec3>) {
              vectors_read &= read_vec3(v, ptr, "", f.what, f.min, f.max, slot);
            } else if constexpr (std::is_same_v<T, std::optional<glm::dvec3>>) {
              // Off when absent or null; given, a colour.
              glm::dvec3 color;
              if (!v.is_null() && read_vec3(v, ptr, "", f.what, f.min, f.max, color)) slot = color;
            } else {
              static_assert(std::is_same_v<T, std::string>);
              read_choice(v, ptr, f.what, f.choices, slot);
            }
          },
          f.member);
    }
    return vectors_read;
  }

  void read_camera(const Json& c) {
    if (!expect_object(c, "/camera", "", "\"camera\"")) return;
    check_keys(c, "/camera", "", "\"camera\"", field_keys(camera_fields()));
    Camera& cam = scene_.camera;
    // The vectors are not all known when one was refused; its error is reported already.
    if (!read_fields(c, "camera", camera_fields(), cam)) return;
    // Point at the key that made the camera degenerate: target (or position), then up.
    const std::string view_key = c.contains("target") ? "/camera/target" : c.contains("position") ? "/camera/position" : "/camera";
    const glm::dvec3 forward = cam.target - cam.position;
    if (glm::length(forward) == 0.0)
      error(view_key, "", "camera position and target are the same point; expected distinct points");
    else if (glm::length(glm::cross(forward, cam.up)) <= 1e-9 * glm::length(forward) * glm::length(cam.up))
      error(c.contains("up") ? "/camera/up" : view_key, "",
            "camera up is parallel to the view direction (or zero); expected an up "
            "vector that is not along target - position");
  }

  void read_world(const Json& w) {
    if (!expect_object(w, "/world", "", "\"world\"")) return;
    check_keys(w, "/world", "", "\"world\"", field_keys(world_fields()));
    read_fields(w, "world", world_fields(), scene_.world);
  }

  void read_render(const Json& r) {
    if (!expect_object(r, "/render", "", "\"render\"")) return;
    check_keys(r, "/render", "", "\"render\"", field_keys(render_fields()));
    read_fields(r, "render", render_fields(), scene_.render);
  }

  // One of a few strings: "tonemap must be \"clamp\" or \"filmic\", got ...".
  bool read_choice(const Json& v, const std::string& ptr, const std::string& what,
                   const std::vector<std::string>& choices, std::string& out) {
    if (!v.is_string() || std::find(choices.begin(), choices.end(), v.get<std::string>()) == choices.end()) {
      std::string listed;
      for (std::size_t i = 0; i < choices.size(); ++i)
        listed += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + ("\"" + choices[i] + "\"");
      value_error(ptr, "", what + " must be " + listed + ", got " + v.dump());
      return false;
    }
    out = v.get<std::string>();
    return true;
  }

  bool read_bool(const Json& v, const std::string& ptr, const std::string& what, bool& out) {
    if (!v.is_boolean()) {
      value_error(ptr, "", what + " must be true or false, got " + type_name_of(v));
      return false;
    }
    out = v.get<bool>();
    return true;
  }

  void read_custom(const Json& c) {
    if (!c.is_array()) {
      value_error("/custom", "", "\"custom\" must be an array of file paths, got " + type_name_of(c));
      return;
    }
    if (c.size() > limits::kMaxCustomFiles) {
      value_error("/custom", "", "\"custom\" lists " + std::to_string(c.size()) + " files; expected at most " +
                                     std::to_string(limits::kMaxCustomFiles) + limit_text());
      return;
    }
    std::size_t total_bytes = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const std::string ptr = "/custom/" + std::to_string(i);
      if (!c[i].is_string()) {
        value_error(ptr, "", "each entry of \"custom\" must be a file path string, got " + type_name_of(c[i]));
        continue;
      }
      const std::string entry = c[i].get<std::string>();
      if (entry.empty()) {
        value_error(ptr, "", "a custom file path must not be empty; expected the path of a .glsl file, relative to the scene's folder");
        continue;
      }
      if (entry.size() > limits::kMaxCustomPathBytes) {
        value_error(ptr, "", "a custom file path of " + std::to_string(entry.size()) + " bytes; expected at most " +
                                 std::to_string(limits::kMaxCustomPathBytes) + limit_text());
        continue;
      }
      scene_.custom.push_back(entry);
      if (!options_.allow_custom_code) {
        // Refused unread: the option is for scenes whose code nobody has looked at.
        value_error(ptr, "", "custom file '" + entry + "' is refused: custom nodes and materials are GLSL that "
                             "runs on the device, and custom code is not allowed here (--no-custom-code; "
                             "LoadOptions::allow_custom_code); load the scene without that option only if you trust it");
        custom_refused_ = true;
        continue;
      }
      // Paths are relative to the scene file; the file is named as the scene names it, so
      // messages and #line directives show what the user wrote.
      const fs::path folder = fs::path(file_).parent_path();
      fs::path resolved = folder / entry;
      if (!options_.allow_custom_outside) {
        if (std::string problem = outside_problem(folder, entry, resolved); !problem.empty()) {
          value_error(ptr, "", "custom file '" + entry + "' is refused: " + problem +
                                   "; a scene may only use custom files in its own folder or below it, since they "
                                   "are code. If you trust this scene, allow it with --allow-custom-outside "
                                   "(LoadOptions::allow_custom_outside)");
          custom_refused_ = true;
          continue;
        }
      }
      std::string text;
      if (std::string problem = read_limited(resolved, limits::kMaxCustomFileBytes, text); !problem.empty()) {
        value_error(ptr, "", "cannot read custom file '" + entry + "' (looked for " + resolved.string() + ")" +
                                 (open_failure(problem) ? ": " + *open_failure(problem) : ": it " + problem));
        continue;
      }
      total_bytes += text.size();
      if (total_bytes > limits::kMaxCustomBytesTotal) {
        value_error(ptr, "", "the custom files up to '" + entry + "' hold more than " +
                                 std::to_string(limits::kMaxCustomBytesTotal) + " bytes together; expected at most that" +
                                 limit_text());
        return;
      }
      custom_sources_.push_back({entry, std::move(text)});
    }
  }

  // The scene's types: the built-in ones and those of its custom files (and of any given in code).
  void build_types() {
    std::vector<CustomSource> sources = custom_sources_;
    sources.insert(sources.end(), extra_custom_.begin(), extra_custom_.end());
    if (sources.empty()) return;
    CustomTypes custom = make_type_registry(sources);
    errors_.insert(errors_.end(), custom.errors.begin(), custom.errors.end());
    broken_types_ = std::move(custom.broken_types);
    types_ = std::move(custom.registry);
  }

  // "unknown node type" for a name nothing defines; for a custom type whose file failed, which
  // file that was, so a bad custom file never just makes its nodes vanish.
  std::string unknown_type_message(const std::string& kind, const std::string& type, const std::string& known) const {
    if (auto it = broken_types_.find(type); it != broken_types_.end())
      return kind + " type '" + type + "' is defined by custom file '" + it->second +
             "', which has errors (reported at that file)";
    return "unknown " + kind + " type '" + type + "'; known types: " + known;
  }

  // Reads the parameters of a node or material: every key but the structural ones ("type",
  // "input", ...) must be a parameter of its type; missing ones take their defaults. `what_owner`
  // names the owner's kind in messages ("a sphere node", "a metal material").
  ParamValues read_params(const Json& obj, const std::string& ptr, const std::string& owner,
                          const std::string& what_owner, const std::vector<ParamSpec>& specs,
                          const std::vector<std::string>& structural) {
    ParamValues values(specs.size());
    for (std::size_t i = 0; i < specs.size(); ++i) values[i].v = specs[i].default_value;
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      const std::string& key = it.key();
      if (std::find(structural.begin(), structural.end(), key) != structural.end()) continue;
      const std::string kptr = ptr + "/" + json_pointer_token(key);
      auto spec = std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& p) { return p.name == key; });
      if (spec == specs.end()) {
        std::vector<std::string> params;
        for (const ParamSpec& p : specs) params.push_back(p.name);
        error(kptr, owner, "unknown parameter '" + key + "' for " + what_owner + "; " +
                               (params.empty() ? "it takes no parameters (its keys are: " + join(structural) + ")"
                                               : "its parameters are: " + join(params)));
        continue;
      }
      ParamValue& out = values[std::size_t(spec - specs.begin())];
      const std::string what = "parameter '" + key + "'";
      switch (spec->kind) {
        case ParamKind::Float: {
          double d;
          if (read_number(it.value(), kptr, owner, what, spec->min, spec->max, d)) out.v = glm::dvec3(d, 0, 0);
          break;
        }
        case ParamKind::Vec3:
          if (read_vec3(it.value(), kptr, owner, what, spec->min, spec->max, out.v) &&
              spec->nonzero_length && glm::length(out.v) == 0.0)
            value_error(kptr, owner, what + " must not be the zero vector");
          break;
        case ParamKind::Name:
          if (!it.value().is_string() || it.value().get<std::string>().empty())
            value_error(kptr, owner, what + " must be a name (a non-empty string), got " +
                                         (it.value().is_string() ? std::string("\"\"") : type_name_of(it.value())));
          else
            out.text = it.value().get<std::string>();
          break;
      }
    }
    return values;
  }

  void read_materials(const Json& ms) {
    if (!expect_object(ms, "/materials", "", "\"materials\"")) return;
    if (ms.size() > limits::kMaxMaterials) {
      error("/materials", "", "\"materials\" holds " + std::to_string(ms.size()) + " materials; expected at most " +
                                  std::to_string(limits::kMaxMaterials) + limit_text());
      return;
    }
    for (auto it = ms.begin(); it != ms.end(); ++it) {
      const std::string ptr = "/materials/" + json_pointer_token(it.key());
      const std::string& name = it.key();
      const Json& m = it.value();
      if (name.empty()) {
        error(ptr, name, "a material name must not be empty");
        continue;
      }
      if (!expect_object(m, ptr, name, "a material")) continue;
      Material mat;
      mat.name = name;
      mat.line = line(ptr);
      if (!m.contains("type") || !m["type"].is_string()) {
        error(m.contains("type") ? ptr + "/type" : ptr, name,
              "a material needs \"type\": one of " + types_->known_material_type_names());
        continue;
      }
      mat.type = m["type"].get<std::string>();
      const MaterialType* type = types_->find_material_type(mat.type);
      if (!type) {
        error(ptr + "/type", name, unknown_type_message("material", mat.type, types_->known_material_type_names()));
        continue;
      }
      mat.params = read_params(m, ptr, name, "a " + mat.type + " material", type->params, {"type"});
      scene_.materials.push_back(std::move(mat));
    }
  }

  void read_nodes(const Json& ns) {
    if (!expect_object(ns, "/nodes", "", "\"nodes\"")) return;
    if (ns.size() > limits::kMaxNodes) {
      error("/nodes", "", "\"nodes\" holds " + std::to_string(ns.size()) + " nodes; expected at most " +
                              std::to_string(limits::kMaxNodes) + limit_text());
      return;
    }
    for (auto it = ns.begin(); it != ns.end(); ++it) {
      const std::string ptr = "/nodes/" + json_pointer_token(it.key());
      const std::string& name = it.key();
      const Json& n = it.value();
      if (name.empty()) {
        error(ptr, name, "a node name must not be empty");
        continue;
      }
      if (!expect_object(n, ptr, name, "a node")) continue;
      Node node;
      node.name = name;
      node.line = line(ptr);
      if (!n.contains("type") || !n["type"].is_string()) {
        error(n.contains("type") ? ptr + "/type" : ptr, name,
              "a node needs \"type\": one of " + types_->known_node_type_names());
        continue;
      }
      node.type = n["type"].get<std::string>();
      const NodeType* type = types_->find_node_type(node.type);
      if (!type) {
        error(ptr + "/type", name, unknown_type_message("node", node.type, types_->known_node_type_names()));
        continue;
      }
      if (n.contains("input") && n.contains("inputs")) {
        // At whichever of the two comes second: that is where the user added the conflict.
        const std::string second = line(ptr + "/input") > line(ptr + "/inputs") ? "/input" : "/inputs";
        error(ptr + second, name, "give either \"input\" (one name) or \"inputs\" (a list), not both");
        continue;
      }
      if (type->max_inputs == 0 && (n.contains("input") || n.contains("inputs"))) {
        error(ptr + (n.contains("input") ? "/input" : "/inputs"), name,
              "a " + node.type + " is a primitive and takes no inputs");
        continue;
      }
      if (n.contains("input")) {
        const Json& in = n["input"];
        if (!in.is_string()) {
          value_error(ptr + "/input", name, "\"input\" must be the name of a node (a string), got " + type_name_of(in));
          continue;
        }
        node.inputs.push_back(in.get<std::string>());
      } else if (n.contains("inputs")) {
        const Json& in = n["inputs"];
        if (!in.is_array()) {
          value_error(ptr + "/inputs", name, "\"inputs\" must be a list of node names, got " + type_name_of(in));
          continue;
        }
        bool ok = true;
        for (std::size_t i = 0; i < in.size(); ++i) {
          if (!in[i].is_string()) {
            value_error(ptr + "/inputs/" + std::to_string(i), name,
                        "each input must be a node name (a string), got " + type_name_of(in[i]));
            ok = false;
          } else {
            node.inputs.push_back(in[i].get<std::string>());
          }
        }
        if (!ok) continue;
      } else if (type->min_inputs > 0) {
        error(ptr, name, "a " + node.type + " node needs " +
                             (type->min_inputs == 1 && type->max_inputs == 1
                                  ? std::string("\"input\": the name of the node it applies to")
                                  : "\"inputs\": a list of " + std::to_string(type->min_inputs) +
                                        (type->max_inputs < 0 ? " or more" : "") + " node names"));
        continue;
      }
      // Primitives with an input were refused above; any other type may name its inputs either way.
      const std::vector<std::string> structural = type->max_inputs == 0
                                                      ? std::vector<std::string>{"type"}
                                                      : std::vector<std::string>{"type", "input", "inputs"};
      node.params = read_params(n, ptr, name, "a " + node.type + " node", type->params, structural);
      if (type->category == NodeCategory::Object && !n.contains("material")) {
        // "materials" is read before "nodes", so the names a user can pick from are known here.
        std::string known;
        for (const Material& m : scene_.materials) known += (known.empty() ? "" : ", ") + m.name;
        error(ptr, name, "an object node needs a material; expected \"material\": the name of one of "
                         "\"materials\"" + (known.empty() ? std::string(" (there are none)") : " (" + known + ")"));
      }
      scene_.nodes.push_back(std::move(node));
    }
  }

  void read_objects(const Json& os) {
    if (!os.is_array()) {
      value_error("/objects", "", "\"objects\" must be a list of object node names, got " + type_name_of(os));
      return;
    }
    for (std::size_t i = 0; i < os.size(); ++i) {
      if (!os[i].is_string())
        value_error("/objects/" + std::to_string(i), "",
                    "each entry of \"objects\" must be the name of an object node, got " + type_name_of(os[i]));
      else
        scene_.objects.push_back(os[i].get<std::string>());
    }
    if (os.empty()) error("/objects", "", "the scene has no objects; \"objects\" must list at least one object node");
  }

  const LocatedJson& doc_;
  std::string file_;
  const std::vector<CustomSource>& extra_custom_;
  const LoadOptions options_;
  bool custom_refused_ = false;
  std::vector<CustomSource> custom_sources_;
  std::shared_ptr<const TypeRegistry> types_ = TypeRegistry::builtin();
  std::map<std::string, std::string> broken_types_;
  Scene scene_;
  Diagnostics errors_;
};

Json vec3_json(const glm::dvec3& v) { return Json::array({v.x, v.y, v.z}); }

// A block's fields as its table lists them; an unset optional one is left out rather than written
// as null.
template <class Block>
Json fields_json(const std::vector<BlockField<Block>>& fields, const Block& block) {
  Json out = Json::object();
  for (const BlockField<Block>& f : fields)
    std::visit(
        [&](auto member) {
          const auto& value = block.*member;
          using T = std::remove_cvref_t<decltype(value)>;
          if constexpr (std::is_same_v<T, glm::dvec3>) out[f.key] = vec3_json(value);
          else if constexpr (std::is_same_v<T, std::optional<glm::dvec3>>) {
            if (value) out[f.key] = vec3_json(*value);
          } else out[f.key] = value;
        },
        f.member);
  return out;
}

Json camera_json(const Camera& c) { return fields_json(camera_fields(), c); }

void write_params(Json& out, const std::vector<ParamSpec>& specs, const ParamValues& values) {
  for (std::size_t i = 0; i < specs.size() && i < values.size(); ++i) {
    switch (specs[i].kind) {
      case ParamKind::Float: out[specs[i].name] = values[i].v.x; break;
      case ParamKind::Vec3: out[specs[i].name] = vec3_json(values[i].v); break;
      case ParamKind::Name: out[specs[i].name] = values[i].text; break;
    }
  }
}

}  // namespace

Result<Scene> load_scene_from_string(const std::string& text, const std::string& file_name) {
  return load_scene_from_string(text, file_name, std::vector<CustomSource>{}, LoadOptions{});
}

Result<Scene> load_scene_from_string(const std::string& text, const std::string& file_name,
                                     const std::vector<CustomSource>& custom_sources) {
  return load_scene_from_string(text, file_name, custom_sources, LoadOptions{});
}

Result<Scene> load_scene_from_string(const std::string& text, const std::string& file_name,
                                     const std::vector<CustomSource>& custom_sources,
                                     const LoadOptions& options) {
  if (text.size() > limits::kMaxSceneFileBytes)
    return make_error("the scene is " + std::to_string(text.size()) + " bytes; expected at most " +
                          std::to_string(limits::kMaxSceneFileBytes) + limit_text(),
                      file_name);
  JsonFailure failure;
  Result<LocatedJson> doc = parse_located_json(text, file_name, &failure);
  if (!doc) {
    // Name the node or material the parse stopped in; a key repeated in "nodes" or "materials" is
    // a repeated name, and says so.
    Diagnostic d = doc.errors().front();
    const std::vector<std::string>& path = failure.path;
    const bool in_named = !path.empty() && (path[0] == "nodes" || path[0] == "materials");
    if (in_named && path.size() >= 2) d.node = path[1];
    if (in_named && path.size() == 1 && !failure.duplicate_key.empty()) {
      const std::string kind = path[0] == "nodes" ? "node" : "material";
      d.node = failure.duplicate_key;
      d.message = "a second " + kind + " named '" + failure.duplicate_key + "' (the first is on line " +
                  std::to_string(failure.first_line) + "); " + kind + " names must be unique";
    }
    return d;
  }
  return SceneReader(*doc, file_name, custom_sources, options).read();
}

Result<Scene> load_scene_file(const std::string& path, const LoadOptions& options) {
  std::string text;
  if (std::string problem = read_limited(path, limits::kMaxSceneFileBytes, text); !problem.empty())
    return make_error(open_failure(problem) ? "cannot open the scene file: " + *open_failure(problem)
                                            : "the scene file " + problem,
                      path);
  if (is_procsdf_project(path, text)) return import_procsdf(text, path, options);
  return load_scene_from_string(text, path, {}, options);
}

std::string camera_to_json(const Camera& camera) {
  return "\"camera\": " + camera_json(camera).dump();
}

std::string save_scene_to_string(const Scene& scene) {
  Json root;
  root["procsdf"] = scene.format_version;
  root["camera"] = camera_json(scene.camera);
  root["world"] = fields_json(world_fields(), scene.world);
  root["render"] = fields_json(render_fields(), scene.render);
  if (!scene.custom.empty()) root["custom"] = scene.custom;
  Json materials = Json::object();
  for (const Material& m : scene.materials) {
    Json mj;
    mj["type"] = m.type;
    if (const MaterialType* t = scene.registry().find_material_type(m.type)) write_params(mj, t->params, m.params);
    materials[m.name] = std::move(mj);
  }
  root["materials"] = std::move(materials);
  Json nodes = Json::object();
  for (const Node& n : scene.nodes) {
    Json nj;
    nj["type"] = n.type;
    const NodeType* t = scene.registry().find_node_type(n.type);
    if (n.inputs.size() == 1 && t && t->max_inputs == 1) nj["input"] = n.inputs[0];
    else if (!n.inputs.empty()) nj["inputs"] = n.inputs;
    if (t) write_params(nj, t->params, n.params);
    nodes[n.name] = std::move(nj);
  }
  root["nodes"] = std::move(nodes);
  root["objects"] = scene.objects;
  return root.dump(2) + "\n";
}

Status save_scene_file(const Scene& scene, const std::string& path) {
  return write_file_atomically(path, save_scene_to_string(scene), "the scene file");
}

std::string scene_hash(const Scene& scene) {
  std::string text = save_scene_to_string(scene);
  for (const NodeType& t : scene.registry().node_types())
    if (t.custom) text += "\ncustom node " + t.name + "\n" + t.custom->text;
  for (const MaterialType& t : scene.registry().material_types())
    if (t.custom) text += "\ncustom material " + t.name + "\n" + t.custom->text;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a_64(text)));
  return hex;
}

std::vector<NamedPath> scene_input_files(const Scene& scene) {
  std::vector<NamedPath> inputs;
  if (scene.source_file.empty()) return inputs;
  inputs.push_back({scene.source_file, "the scene"});
  const std::filesystem::path folder = std::filesystem::path(scene.source_file).parent_path();
  for (const std::string& entry : scene.custom)
    inputs.push_back({(folder / entry).string(), "the custom file"});
  return inputs;
}

Result<std::vector<std::string>> save_scene_with_custom_code(const Scene& scene, const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path json_path(path);
  const std::string folder = json_path.stem().string() + "_custom";
  std::vector<const CustomGlsl*> codes;
  std::vector<std::string> names;
  for (const NodeType& t : scene.registry().node_types())
    if (t.custom) codes.push_back(&*t.custom), names.push_back(t.name);
  for (const MaterialType& t : scene.registry().material_types())
    if (t.custom) codes.push_back(&*t.custom), names.push_back(t.name);
  Scene out = scene;
  out.custom.clear();
  // Every file this writes, checked against the files the scene was read from before any is written.
  std::vector<NamedPath> planned;
  for (const std::string& name : names) {
    const std::string relative = folder + "/" + name + ".glsl";
    out.custom.push_back(relative);
    planned.push_back({(json_path.parent_path() / relative).string(), "the custom code of '" + name + "'"});
  }
  planned.push_back({path, "the converted scene"});
  if (Status apart = check_outputs_apart(planned, scene_input_files(scene)); !apart) return apart.errors();
  if (!codes.empty()) {
    std::error_code ec;
    fs::create_directories(json_path.parent_path() / folder, ec);
    if (ec) return make_error("cannot create the folder for custom code: " + ec.message(), (json_path.parent_path() / folder).string());
  }
  std::vector<std::string> written;
  for (std::size_t i = 0; i < codes.size(); ++i) {
    if (Status s = write_file_atomically(planned[i].path, codes[i]->text, "custom code"); !s) return s.errors();
    written.push_back(planned[i].path);
  }
  if (Status s = save_scene_file(out, path); !s) return s.errors();
  written.push_back(path);
  return written;
}

}  // namespace procsdf
