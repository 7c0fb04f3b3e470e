// See custom_types.h. The parse in three steps: the header's annotations (comment lines before the
// first line of code), the function definitions of the code with comments blanked out, then the
// check that the function the name annotation points at has the signature the annotations imply.
#include "procsdf/custom_types.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include "scene_checks.h"

namespace procsdf {
namespace {

const std::vector<std::string>& annotation_keys() {
  static const std::vector<std::string> keys = {
      "type", "name", "input_pins", "float_params", "vec3_params",                     // ProcSDF's
      "default", "range", "lipschitz", "bounding_sphere", "bounding_box", "exact", "doc",  // ours
      "scattered_ray"};
  return keys;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The known key `word` is most likely a misspelling of, or "" when it reads as prose. Files
// written for ProcSDF may open with ordinary comments ("// torus with ..."), which must keep
// loading; a word with an underscore, or one edit from a short key (two from a long one), is taken
// as a mistyped annotation.
std::string misspelt_key(const std::string& word) {
  std::string best;
  std::size_t best_distance = 99;
  for (const std::string& k : annotation_keys()) {
    const std::size_t d = edit_distance(word, k);
    if (d < best_distance) best_distance = d, best = k;
  }
  const std::size_t allowed = best.size() <= 5 ? 1 : 2;
  if (best_distance <= allowed) return best;
  return word.find('_') != std::string::npos ? "?" : "";
}

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

bool is_annotation_word(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return (c >= 'a' && c <= 'z') || c == '_' || (c >= '0' && c <= '9'); }) &&
         s[0] >= 'a' && s[0] <= 'z';
}

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::string join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

bool parse_number(const std::string& s, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && std::isfinite(out);
}

// The code with comments replaced by spaces, newlines kept, so positions and lines still match.
std::string blank_comments(const std::string& text) {
  std::string out = text;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out.compare(i, 2, "//") == 0) {
      while (i < out.size() && out[i] != '\n') out[i++] = ' ';
    } else if (out.compare(i, 2, "/*") == 0) {
      out[i] = out[i + 1] = ' ';
      i += 2;
      while (i < out.size() && out.compare(i, 2, "*/") != 0) {
        if (out[i] != '\n') out[i] = ' ';
        ++i;
      }
      if (i < out.size()) out[i] = out[i + 1] = ' ', ++i;
    }
  }
  return out;
}

struct GlslParam {
  std::string type, name;
  bool writes = false;  // out or inout
};

struct GlslFunction {
  std::string return_type, name;
  std::vector<GlslParam> params;
  int line = 0;
};

bool is_keyword(const std::string& w) {
  static const std::set<std::string> k = {"if", "for", "while", "switch", "return", "else", "do", "case"};
  return k.count(w) > 0;
}

// Function definitions: `type name ( params ) {`, scanned on the comment-free text.
std::vector<GlslFunction> find_functions(const std::string& code) {
  std::vector<GlslFunction> out;
  // Linear in the text however it is written: a definition's line by binary search over the
  // newlines, and the ')' after a '(' (with the first non-blank after it) kept for the next '('
  // that shares it. Counting and searching afresh for each '(' was quadratic, minutes for a
  // megabyte of "f(){}" or of "((((...)".
  std::vector<std::size_t> newlines;
  for (std::size_t k = 0; k < code.size(); ++k)
    if (code[k] == '\n') newlines.push_back(k);
  auto line_at = [&](std::size_t pos) {
    return 1 + int(std::lower_bound(newlines.begin(), newlines.end(), pos) - newlines.begin());
  };
  std::size_t close = std::string::npos, after = 0;
  std::size_t i = 0;
  while ((i = code.find('(', i)) != std::string::npos) {
    const std::size_t open = i++;
    if (close == std::string::npos || close < open) {
      close = code.find(')', open);
      if (close == std::string::npos) break;
      after = close + 1;
      while (after < code.size() && std::isspace(static_cast<unsigned char>(code[after]))) ++after;
    }
    // A parameter list holds no '(' (GLSL has no default arguments): the inner '(' is tried next.
    if (code.find('(', open + 1) < close) continue;
    // name and return type before the parenthesis
    std::size_t e = open;
    while (e > 0 && std::isspace(static_cast<unsigned char>(code[e - 1]))) --e;
    std::size_t b = e;
    while (b > 0 && (std::isalnum(static_cast<unsigned char>(code[b - 1])) || code[b - 1] == '_')) --b;
    const std::string name = code.substr(b, e - b);
    std::size_t re = b;
    while (re > 0 && std::isspace(static_cast<unsigned char>(code[re - 1]))) --re;
    std::size_t rb = re;
    while (rb > 0 && (std::isalnum(static_cast<unsigned char>(code[rb - 1])) || code[rb - 1] == '_')) --rb;
    const std::string ret = code.substr(rb, re - rb);
    if (after >= code.size() || code[after] != '{' || !is_identifier(name) || !is_identifier(ret) ||
        is_keyword(name) || is_keyword(ret))
      continue;
    GlslFunction f;
    f.return_type = ret;
    f.name = name;
    f.line = line_at(b);
    std::string list = code.substr(open + 1, close - open - 1);
    std::stringstream ss(list);
    for (std::string item; std::getline(ss, item, ',');) {
      std::vector<std::string> w = words(item);
      if (w.empty()) continue;
      GlslParam p;
      std::vector<std::string> rest;
      for (const std::string& x : w) {
        if (x == "in" || x == "const" || x == "highp" || x == "mediump" || x == "lowp") continue;
        if (x == "out" || x == "inout") { p.writes = true; continue; }
        rest.push_back(x);
      }
      if (rest.size() == 1 && rest[0] == "void") continue;
      p.type = rest.empty() ? "?" : rest[0];
      p.name = rest.size() > 1 ? rest[1] : "";
      f.params.push_back(p);
    }
    out.push_back(std::move(f));
  }
  return out;
}

std::string signature_text(const GlslFunction& f) {
  std::vector<std::string> p;
  for (const GlslParam& x : f.params) p.push_back((x.writes ? "out " : "") + x.type + (x.name.empty() ? "" : " " + x.name));
  return f.return_type + " " + f.name + "(" + join(p) + ")";
}

struct Annotated {
  std::string type;  // primitive, operation, transform, material or ""
  int type_line = 0;
  std::string name;
  int name_line = 0;
  std::vector<std::string> pins;
  int pins_line = 0;
  std::vector<std::string> floats, vec3s;
  std::map<std::string, int> param_lines;
  struct Setting {
    std::vector<std::string> args;
    int line;
  };
  std::vector<Setting> defaults, ranges;
  std::optional<double> lipschitz;
  int lipschitz_line = 0;
  std::optional<DeclaredBounds> bounds;
  int bounds_line = 0;
  bool exact = false;
  std::string doc;
  std::optional<bool> scattered_ray_is_target;
  int scattered_ray_line = 0;
};

class Parser {
 public:
  Parser(const std::string& text, std::string file) : text_(text), file_(std::move(file)) {}

  ParsedCustomType run() {
    read_header();
    ParsedCustomType out;
    out.name = a_.name;
    if (a_.name.empty() && !has_error_at_name_) error(1, "missing `// name N`: the name of the node type or material this file defines");
    std::string kind = a_.type;
    const std::vector<GlslFunction> functions = find_functions(blank_comments(text_));
    auto find = [&](const std::string& n) -> const GlslFunction* {
      for (const GlslFunction& f : functions)
        if (f.name == n) return &f;
      return nullptr;
    };
    if (kind.empty() && !a_.name.empty()) {
      if (find(a_.name + "_scatter")) kind = "material";
      else if (!has_error_at_type_)
        error(1, "missing `// type primitive|operation|transform` (a material needs no type line, but a function " +
                     a_.name + "_scatter)");
    }
    // The code's own containment (directives, extensions, sizes): reported with the header's
    // errors, so one pass shows every problem.
    CustomCodeScan scan = scan_custom_code(text_, file_);
    for (Diagnostic& d : scan.errors) {
      d.node = a_.name;
      d.subject = kind == "material" ? "material" : "node";
      errors_.push_back(std::move(d));
    }
    macros_ = std::move(scan.macros);
    if (!errors_.empty() || a_.name.empty()) return finish(out);

    check_annotations_fit(kind);
    std::vector<ParamSpec> params = declared_params(kind == "material");
    if (kind == "material") {
      build_material(find, functions, params, out);
    } else {
      build_node(kind, find, functions, params, out);
    }
    return finish(out);
  }

 private:
  ParsedCustomType& finish(ParsedCustomType& out) {
    if (!errors_.empty()) {
      out.node.reset();
      out.material.reset();
      out.errors = errors_;
    }
    return out;
  }

  void error(int line, const std::string& message) {
    Diagnostic d = make_error(message, file_, line, a_.name);
    d.subject = a_.type == "material" || (a_.type.empty() && is_material_hint_) ? "material" : "node";
    if (a_.name.empty()) d.node.clear();
    errors_.push_back(std::move(d));
  }

  void read_header() {
    std::istringstream in(text_);
    int line = 0;
    for (std::string l; std::getline(in, l);) {
      ++line;
      std::size_t s = l.find_first_not_of(" \t\r");
      if (s == std::string::npos) continue;
      if (l.compare(s, 2, "//") != 0) break;  // the first line of code ends the header
      std::string body = l.substr(s + 2);
      if (!body.empty() && (body[0] == '/' || body[0] == '!')) continue;  // `///` or `//!` prose
      std::vector<std::string> w = words(body);
      if (w.empty() || !is_annotation_word(w[0])) continue;
      const std::string key = w[0];
      const std::vector<std::string> args(w.begin() + 1, w.end());
      if (std::find(annotation_keys().begin(), annotation_keys().end(), key) == annotation_keys().end()) {
        const std::string guess = misspelt_key(key);
        if (guess.empty()) continue;  // prose
        error(line, "unknown annotation '" + key + "'" + (guess != "?" ? "; did you mean '" + guess + "'?" : "") +
                        " (annotations: " + join(annotation_keys()) +
                        "; start a prose comment in the header with /// to avoid the question)");
        continue;
      }
      annotation(key, args, line, body);
    }
  }

  void annotation(const std::string& key, const std::vector<std::string>& args, int line, const std::string& body) {
    auto once = [&](int& seen) {
      if (seen) {
        error(line, "a second `// " + key + "` (the first is on line " + std::to_string(seen) + ")");
        return false;
      }
      seen = line;
      return true;
    };
    auto numbers = [&](std::size_t first, std::vector<double>& out) {
      for (std::size_t i = first; i < args.size(); ++i) {
        double d;
        if (!parse_number(args[i], d)) {
          error(line, "`// " + key + "`: '" + args[i] + "' is not a number");
          return false;
        }
        out.push_back(d);
      }
      return true;
    };
    if (key == "type") {
      if (!once(a_.type_line)) return;
      static const std::vector<std::string> kinds = {"primitive", "operation", "transform", "material"};
      if (args.size() != 1 || std::find(kinds.begin(), kinds.end(), args[0]) == kinds.end()) {
        has_error_at_type_ = true;
        error(line, "`// type` must be one of primitive, operation, transform (or material), got '" + join(args, " ") + "'");
        return;
      }
      a_.type = args[0];
    } else if (key == "name") {
      if (!once(a_.name_line)) return;
      if (args.size() != 1 || !is_identifier(args[0])) {
        has_error_at_name_ = true;
        error(line, "`// name` must be followed by one GLSL identifier (letters, digits, _), got '" + join(args, " ") + "'");
        return;
      }
      if (std::string why = custom_name_reservation(args[0]); !why.empty()) {
        has_error_at_name_ = true;
        error(line, "`// name " + args[0] + "`: " + why + "; rename the type and its function");
        return;
      }
      a_.name = args[0];
    } else if (key == "input_pins") {
      if (!once(a_.pins_line)) return;
      if (args.empty()) error(line, "`// input_pins` needs at least one pin name");
      for (const std::string& p : args)
        if (std::string why = custom_name_reservation(p); !why.empty())
          error(line, "input pin '" + p + "': " + why + "; rename it");
      a_.pins = args;
    } else if (key == "float_params" || key == "vec3_params") {
      for (const std::string& p : args) {
        if (!is_identifier(p)) {
          error(line, "parameter label '" + p + "' is not a GLSL identifier");
          continue;
        }
        if (a_.param_lines.count(p)) {
          error(line, "parameter '" + p + "' is declared twice (first on line " + std::to_string(a_.param_lines[p]) + ")");
          continue;
        }
        if (p == "type" || p == "input" || p == "inputs" || p == "color") {
          error(line, "parameter label '" + p + "' is a reserved key of a scene's node or material; rename it");
          continue;
        }
        if (std::string why = custom_name_reservation(p); !why.empty()) {
          error(line, "parameter label '" + p + "': " + why + "; rename it");
          continue;
        }
        a_.param_lines[p] = line;
        (key == "float_params" ? a_.floats : a_.vec3s).push_back(p);
      }
    } else if (key == "default") {
      a_.defaults.push_back({args, line});
    } else if (key == "range") {
      a_.ranges.push_back({args, line});
    } else if (key == "lipschitz") {
      if (!once(a_.lipschitz_line)) return;
      std::vector<double> v;
      if (!numbers(0, v)) return;
      if (v.size() != 1 || !(v[0] > 0)) {
        error(line, "`// lipschitz L` needs one positive number, the bound on how fast the function changes");
        return;
      }
      a_.lipschitz = v[0];
    } else if (key == "bounding_sphere" || key == "bounding_box") {
      if (!once(a_.bounds_line)) return;
      std::vector<double> v;
      if (!numbers(0, v)) return;
      DeclaredBounds b;
      if (key == "bounding_sphere") {
        if (!(v.size() == 1 || v.size() == 4) || !(v[0] > 0)) {
          error(line, "`// bounding_sphere R [cx cy cz]` needs a positive radius and optionally a centre");
          return;
        }
        b.is_sphere = true;
        b.radius = v[0];
        if (v.size() == 4) b.center = glm::dvec3(v[1], v[2], v[3]);
      } else {
        if (v.size() != 6 || v[0] > v[3] || v[1] > v[4] || v[2] > v[5]) {
          error(line, "`// bounding_box x0 y0 z0 x1 y1 z1` needs 6 numbers, the minimum corner then the maximum");
          return;
        }
        b.min = glm::dvec3(v[0], v[1], v[2]);
        b.max = glm::dvec3(v[3], v[4], v[5]);
      }
      a_.bounds = b;
    } else if (key == "exact") {
      if (!args.empty()) error(line, "`// exact` takes no values");
      a_.exact = true;
    } else if (key == "doc") {
      const std::size_t at = body.find("doc");
      a_.doc += (a_.doc.empty() ? "" : " ") + body.substr(body.find_first_not_of(" \t", at + 3) == std::string::npos ? body.size() : body.find_first_not_of(" \t", at + 3));
    } else if (key == "scattered_ray") {
      if (!once(a_.scattered_ray_line)) return;
      is_material_hint_ = true;
      if (args.size() != 1 || (args[0] != "target" && args[0] != "direction")) {
        error(line, "`// scattered_ray` must be `target` (a point the ray aims at) or `direction`");
        return;
      }
      a_.scattered_ray_is_target = args[0] == "target";
    }
  }

  void check_annotations_fit(const std::string& kind) {
    if (kind != "operation" && a_.pins_line && !(kind == "transform" && a_.pins.size() == 1))
      error(a_.pins_line, "`// input_pins` belongs to operations; a " + kind + " has " +
                              (kind == "transform" ? "exactly one input" : "no inputs"));
    if (kind == "operation" && !a_.pins_line)
      error(a_.type_line ? a_.type_line : 1, "an operation needs `// input_pins a b ...`, one name per input");
    if (kind == "material" && a_.lipschitz) error(a_.lipschitz_line, "`// lipschitz` applies to node types, not materials");
    if (kind != "primitive" && a_.bounds)
      error(a_.bounds_line, "a bounding sphere or box applies to primitives only; this is a " + kind);
    if (kind != "primitive" && kind != "operation" && a_.exact)
      error(1, "`// exact` applies to primitives and operations");
    if (kind != "material" && a_.scattered_ray_is_target)
      error(a_.scattered_ray_line, "`// scattered_ray` applies to ProcSDF-style materials only");
  }

  // vec3 parameters first, then floats: the order ProcSDF passed them in, and the functions'.
  std::vector<ParamSpec> declared_params(bool material) {
    std::vector<ParamSpec> params;
    if (material) params.push_back(ParamSpec{"color", ParamKind::Vec3, glm::dvec3(0.8), 0.0, 1.0, "linear RGB in [0, 1]"});
    for (const std::string& v : a_.vec3s) params.push_back(ParamSpec{v, ParamKind::Vec3, glm::dvec3(0), -1e30, 1e30, ""});
    for (const std::string& f : a_.floats) params.push_back(ParamSpec{f, ParamKind::Float, glm::dvec3(0), -1e30, 1e30, ""});
    auto find = [&](const std::string& n) -> ParamSpec* {
      for (ParamSpec& p : params)
        if (p.name == n && !(material && n == "color" && false)) return &p;
      return nullptr;
    };
    for (const Annotated::Setting& r : a_.ranges) {
      ParamSpec* p = r.args.empty() ? nullptr : find(r.args[0]);
      double lo, hi;
      if (!p) {
        error(r.line, "`// range` names " + (r.args.empty() ? std::string("no parameter") : "'" + r.args[0] + "', which is no declared parameter") +
                          "; declared: " + join(names(params)));
      } else if (r.args.size() != 3 || !parse_number(r.args[1], lo) || !parse_number(r.args[2], hi) || lo > hi) {
        error(r.line, "`// range " + r.args[0] + " MIN MAX` needs two numbers, MIN <= MAX");
      } else {
        p->min = lo, p->max = hi;
        p->doc = "in [" + number_text(lo) + ", " + number_text(hi) + "]";
      }
    }
    for (const Annotated::Setting& d : a_.defaults) {
      ParamSpec* p = d.args.empty() ? nullptr : find(d.args[0]);
      if (!p) {
        error(d.line, "`// default` names " + (d.args.empty() ? std::string("no parameter") : "'" + d.args[0] + "', which is no declared parameter") +
                          "; declared: " + join(names(params)));
        continue;
      }
      const std::size_t n = p->kind == ParamKind::Vec3 ? 3 : 1;
      glm::dvec3 v(0.0);
      bool ok = d.args.size() == n + 1;
      for (std::size_t i = 0; ok && i < n; ++i) ok = parse_number(d.args[i + 1], v[int(i)]);
      if (!ok) {
        error(d.line, "`// default " + p->name + "` needs " + (n == 3 ? "three numbers (a vec3)" : "one number"));
        continue;
      }
      if (std::string problem = param_value_problem(*p, v); !problem.empty()) {
        error(d.line, "`// default`: " + problem);
        continue;
      }
      p->default_value = v;
    }
    // A parameter without a default starts inside its range. A float uses x only; y and z stay 0,
    // as the loader stores a float it reads, so a default and the same value written compare equal.
    for (ParamSpec& p : params)
      for (int c = 0; c < (p.kind == ParamKind::Vec3 ? 3 : 1); ++c)
        p.default_value[c] = std::clamp(p.default_value[c], p.min, p.max);
    return params;
  }

  static std::vector<std::string> names(const std::vector<ParamSpec>& ps) {
    std::vector<std::string> out;
    for (const ParamSpec& p : ps) out.push_back(p.name);
    return out;
  }

  // Matches `f`'s parameters from `first` on against the declared parameters (a vec3 may be
  // taken as one vec3 or as three floats). Returns false when they do not fit.
  static bool match_params(const GlslFunction& f, std::size_t first, std::vector<ParamSpec>& params, std::size_t skip_params) {
    std::size_t at = first;
    for (std::size_t i = skip_params; i < params.size(); ++i) {
      ParamSpec& p = params[i];
      auto type = [&](std::size_t k) { return k < f.params.size() && !f.params[k].writes ? f.params[k].type : std::string(); };
      if (p.kind == ParamKind::Vec3) {
        if (type(at) == "vec3") {
          at += 1;
        } else if (type(at) == "float" && type(at + 1) == "float" && type(at + 2) == "float") {
          p.glsl_as_three_floats = true;
          at += 3;
        } else {
          return false;
        }
      } else {
        if (type(at) != "float") return false;
        at += 1;
      }
    }
    return at == f.params.size();
  }

  static std::string expected_signature(const std::string& ret, const std::string& name, const std::string& leading,
                                        const std::vector<ParamSpec>& params, std::size_t skip) {
    std::string s = ret + " " + name + "(" + leading;
    for (std::size_t i = skip; i < params.size(); ++i)
      s += (s.back() == '(' ? "" : ", ") + std::string(params[i].kind == ParamKind::Vec3 ? "vec3 " : "float ") + params[i].name;
    return s + ")";
  }

  static bool leading_types(const GlslFunction& f, const std::vector<std::string>& types) {
    if (f.params.size() < types.size()) return false;
    for (std::size_t i = 0; i < types.size(); ++i)
      if (f.params[i].type != types[i] || f.params[i].writes) return false;
    return true;
  }

  template <class Find>
  const GlslFunction* require_function(Find& find, const std::vector<GlslFunction>& functions, const std::string& name,
                                       const std::string& expected) {
    if (const GlslFunction* f = find(name)) return f;
    std::vector<std::string> found;
    for (const GlslFunction& f : functions) found.push_back(f.name);
    error(a_.name_line ? a_.name_line : 1,
          "`// name " + a_.name + "` matches no function of this file; expected `" + expected + "`" +
              (found.empty() ? std::string(" (the file defines no function)") : "; functions here: " + join(found)));
    return nullptr;
  }

  void check_signature(const GlslFunction& f, const std::string& ret, const std::vector<std::string>& leading_types_list,
                       const std::string& leading_text, std::vector<ParamSpec>& params, std::size_t skip) {
    const std::string expected = expected_signature(ret, f.name, leading_text, params, skip);
    for (const GlslParam& p : f.params)
      if (std::string why = custom_name_reservation(p.name); !p.name.empty() && !why.empty())
        error(f.line, "function " + f.name + ": parameter '" + p.name + "': " + why + "; rename it");
    if (f.return_type != ret || !leading_types(f, leading_types_list) ||
        !match_params(f, leading_types_list.size(), params, skip)) {
      error(f.line, "function " + f.name + " is `" + signature_text(f) + "`, which does not match its annotations; expected `" +
                        expected + "` (vec3 parameters, each as a vec3 or three floats, then float parameters, in declared order)");
    }
  }

  template <class Find>
  void build_node(const std::string& kind, Find& find, const std::vector<GlslFunction>& functions,
                  std::vector<ParamSpec>& params, ParsedCustomType& out) {
    NodeType t;
    t.name = a_.name;
    std::string ret = "float", leading = "vec3 position";
    std::vector<std::string> lead = {"vec3"};
    if (kind == "primitive") {
      t.category = NodeCategory::Primitive;
    } else if (kind == "operation") {
      t.category = NodeCategory::Operation;
      t.min_inputs = t.max_inputs = int(a_.pins.size());
      lead.assign(a_.pins.size(), "float");
      leading.clear();
      for (const std::string& p : a_.pins) leading += (leading.empty() ? "" : ", ") + ("float " + p);
    } else {
      t.category = NodeCategory::Transform;
      t.min_inputs = t.max_inputs = 1;
      ret = "vec3";
    }
    const GlslFunction* f = require_function(find, functions, a_.name, expected_signature(ret, a_.name, leading, params, 0));
    if (!f) return;
    check_signature(*f, ret, lead, leading, params, 0);
    if (!errors_.empty()) return;
    t.params = params;
    t.glsl_function = a_.name;
    t.custom = CustomGlsl{file_, text_, a_.name_line, macros_};
    t.lipschitz = a_.lipschitz.value_or(1.0);
    t.bounds = a_.bounds;
    t.exact_distance = a_.exact;
    t.doc = a_.doc.empty() ? "Custom " + kind + " from " + file_ + "." : a_.doc;
    out.node = std::move(t);
  }

  template <class Find>
  void build_material(Find& find, const std::vector<GlslFunction>& functions, std::vector<ParamSpec>& params,
                      ParsedCustomType& out) {
    MaterialType m;
    m.name = a_.name;
    const std::string scatter = a_.name + "_scatter";
    const GlslFunction* f = find(scatter);
    const std::string procsdf_leading = "vec3 position, vec3 normal, vec3 r_in, bool is_front_face, vec3 color";
    const std::string native_leading = "vec3 position, vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color";
    if (!f) {
      require_function(find, functions, scatter, expected_signature("scatter_info", scatter, procsdf_leading, params, 1));
      return;
    }
    if (f->return_type == "ScatterResult") {
      m.interface = MaterialInterface::Native;
      check_signature(*f, "ScatterResult", {"vec3", "vec3", "vec3", "bool", "vec4", "vec3"}, native_leading, params, 1);
      const std::string evaluate = a_.name + "_evaluate";
      const std::string eval_leading = "vec3 position, vec3 normal, vec3 wo, vec3 wi, bool inside, vec3 color";
      if (const GlslFunction* e = find(evaluate)) {
        std::vector<ParamSpec> copy = params;
        check_signature(*e, "MaterialEval", {"vec3", "vec3", "vec3", "vec3", "bool", "vec3"}, eval_leading, copy, 1);
      } else {
        error(f->line, "a material with our interface (" + scatter + " returns ScatterResult) also needs `" +
                           expected_signature("MaterialEval", evaluate, eval_leading, params, 1) + "`");
      }
    } else {
      m.interface = MaterialInterface::ProcSdf;
      check_signature(*f, "scatter_info", {"vec3", "vec3", "vec3", "bool", "vec3"}, procsdf_leading, params, 1);
    }
    if (!errors_.empty()) return;
    m.params = params;
    m.glsl_function = scatter;
    m.custom = CustomGlsl{file_, text_, a_.name_line, macros_};
    m.scattered_ray_is_target = a_.scattered_ray_is_target.value_or(true);
    m.doc = a_.doc.empty() ? "Custom material from " + file_ + "." : a_.doc;
    out.material = std::move(m);
  }

  const std::string& text_;
  std::string file_;
  Annotated a_;
  Diagnostics errors_;
  std::vector<std::string> macros_;
  bool has_error_at_name_ = false;
  bool has_error_at_type_ = false;
  bool is_material_hint_ = false;
};

}  // namespace

ParsedCustomType parse_custom_glsl(const std::string& text, const std::string& file) {
  return Parser(text, file).run();
}

CustomTypes make_type_registry(const std::vector<CustomSource>& sources) {
  CustomTypes out;
  out.registry = make_builtin_registry();
  for (const CustomSource& s : sources) {
    ParsedCustomType parsed = parse_custom_glsl(s.text, s.file);
    if (!parsed.errors.empty()) {
      out.errors.insert(out.errors.end(), parsed.errors.begin(), parsed.errors.end());
      if (!parsed.name.empty()) out.broken_types[parsed.name] = s.file;
      continue;
    }
    Status added = parsed.node ? out.registry->add_node_type(std::move(*parsed.node))
                               : out.registry->add_material_type(std::move(*parsed.material));
    if (!added) {
      out.errors.insert(out.errors.end(), added.errors().begin(), added.errors().end());
      out.broken_types.emplace(parsed.name, s.file);
    }
  }
  return out;
}

}  // namespace procsdf
