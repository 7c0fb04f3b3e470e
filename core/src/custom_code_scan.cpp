// The containment scan of a custom file's code (see custom_types.h, scan_custom_code). A custom
// file is pasted into the generated shader between the templates and the scene's own code, so
// everything it says must stay inside that region and inside what the renderer can run safely:
//  - its preprocessor directives: a #define outlives the file unless the generator #undefs it
//    after the file (so we collect the names), an #undef may only take back the file's own macros,
//    #line, #version, #include and #pragma change the whole shader or where errors are reported,
//    and conditionals must close inside the file;
//  - its #extension lines: an extension can give the shader pointers into host memory
//    (GL_EXT_buffer_reference) or other powers the renderer does not expect, so only a short list
//    is allowed (the SPIR-V check in vk_backend catches whatever gets past this);
//  - its size: glslang recurses along an expression and along nested brackets, and the driver
//    allocates a private array in full, so tokens per statement, nesting and literal array sizes
//    are bounded (procsdf/limits.h) before glslang sees the code;
//  - its names: the function, its parameters and its macros may not take the names the templates
//    and the generator use.
// The scan knows GLSL's lexical rules that matter here: backslash-newline joins lines (before
// anything else, as glslang does), comments are no code and no directives, a directive is a line
// whose first token is '#'.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <map>
#include <optional>
#include <set>

#include "procsdf/custom_types.h"
#include "procsdf/limits.h"

namespace procsdf {
namespace {

constexpr const char* kLimitsDoc = " (docs/ROBUSTNESS.md, \"Limits\")";

// The text after line continuations are removed, with each character's physical line.
struct Joined {
  std::string text;
  std::vector<int> line;  // line[i]: the file's line of text[i]; one more entry for the end
};

Joined join_continuations(const std::string& in) {
  Joined j;
  j.text.reserve(in.size());
  j.line.reserve(in.size() + 1);
  int line = 1;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] == '\\' && i + 1 < in.size() && in[i + 1] == '\n') {
      ++i, ++line;
      continue;
    }
    if (in[i] == '\\' && i + 2 < in.size() && in[i + 1] == '\r' && in[i + 2] == '\n') {
      i += 2, ++line;
      continue;
    }
    j.text.push_back(in[i]);
    j.line.push_back(line);
    if (in[i] == '\n') ++line;
  }
  j.line.push_back(line);
  return j;
}

bool ident_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// An integer literal as GLSL writes it (decimal, 0x hex, 0 octal, an optional u), or nothing.
std::optional<std::uint64_t> integer_literal(const std::string& t) {
  std::string s = t;
  if (!s.empty() && (s.back() == 'u' || s.back() == 'U')) s.pop_back();
  if (s.empty()) return std::nullopt;
  int base = 10;
  std::size_t at = 0;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) base = 16, at = 2;
  else if (s.size() > 1 && s[0] == '0') base = 8, at = 1;
  std::uint64_t v = 0;
  for (; at < s.size(); ++at) {
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(s[at])));
    int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : 99;
    if (d >= base) return std::nullopt;
    v = v > (std::uint64_t(1) << 56) ? std::uint64_t(1) << 60 : v * base + d;  // saturates
  }
  return v;
}

// Scalars of a built-in GLSL type named by `word` (vec4: 4, mat3: 9), or 1.
std::uint64_t scalars_of(const std::string& word) {
  // vecN, and ivecN, uvecN, bvecN, dvecN
  if (word.size() == 5 && word.compare(1, 3, "vec") == 0 && std::isdigit(static_cast<unsigned char>(word[4])))
    return std::uint64_t(word[4] - '0');
  if (word.size() == 4 && word.compare(0, 3, "vec") == 0 && std::isdigit(static_cast<unsigned char>(word[3])))
    return std::uint64_t(word[3] - '0');
  if (word.size() >= 4 && (word.compare(0, 3, "mat") == 0 || word.compare(0, 4, "dmat") == 0)) {
    const std::string dims = word.substr(word[0] == 'd' ? 4 : 3);
    if (dims.size() == 1 && std::isdigit(static_cast<unsigned char>(dims[0]))) return std::uint64_t((dims[0] - '0') * (dims[0] - '0'));
    if (dims.size() == 3 && dims[1] == 'x') return std::uint64_t((dims[0] - '0') * (dims[2] - '0'));
  }
  return 1;
}

struct Token {
  std::string text;
  int line;
};

class Scanner {
 public:
  Scanner(const std::string& text, const std::string& file) : j_(join_continuations(text)), file_(file) {}

  CustomCodeScan run(const std::string& text) {
    // The generator writes the file line by line with code after it: a backslash ending the last
    // line would join that code to the file's.
    std::size_t end = text.size();
    if (end > 0 && text[end - 1] == '\n') --end;
    if (end > 0 && text[end - 1] == '\r') --end;
    if (end > 0 && text[end - 1] == '\\')
      error(j_.line.back(), "the file's last line ends in a backslash, which would join the code after the file to it");
    lex();
    for (const Open& o : open_conditionals_)
      error(o.line, "#" + o.directive + " is never closed by an #endif in this file; a custom file's "
                    "conditionals must open and close inside it");
    // The outermost only: a file of 8 MiB of '(' would otherwise make millions of messages.
    if (!brackets_.empty())
      error(brackets_.front().line, "'" + brackets_.front().directive + "' is never closed in this file" +
                                        (brackets_.size() > 1 ? " (nor are " + std::to_string(brackets_.size() - 1) +
                                                                    " brackets opened after it)" : std::string()));
    return std::move(out_);
  }

 private:
  struct Open {
    std::string directive;
    int line;
    std::uint64_t multiplier = 1;  // a bracket's: how many times each token inside it is pasted
  };

  static std::uint64_t times(std::uint64_t a, std::uint64_t b) {
    constexpr std::uint64_t kCap = std::uint64_t(1) << 40;  // far past any limit, far from overflow
    return a == 0 || b <= kCap / a ? std::min(a * b, kCap) : kCap;
  }

  void error(int line, const std::string& message) { out_.errors.push_back(make_error(message, file_, line)); }

  int line_at(std::size_t i) const { return j_.line[std::min(i, j_.line.size() - 1)]; }

  // Walks the joined text: comments are skipped, a '#' first on its line starts a directive, the
  // rest is split into tokens for the size checks.
  void lex() {
    const std::string& s = j_.text;
    bool line_start = true;
    std::size_t i = 0;
    while (i < s.size()) {
      const char c = s[i];
      if (c == '\n') {
        line_start = true;
        ++i;
        continue;
      }
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
        continue;
      }
      if (s.compare(i, 2, "//") == 0) {
        while (i < s.size() && s[i] != '\n') ++i;
        continue;
      }
      if (s.compare(i, 2, "/*") == 0) {
        if (!skip_block_comment(i)) return;
        continue;
      }
      if (c == '#' && line_start) {
        i = directive(i + 1);
        continue;
      }
      line_start = false;
      i = code_token(i);
    }
  }

  // Skips the comment opening at i; false when it never closes (then the rest of the shader
  // would be commented out after the file, which is an error of the file's own).
  bool skip_block_comment(std::size_t& i) {
    const std::size_t end = j_.text.find("*/", i + 2);
    if (end == std::string::npos) {
      error(line_at(i), "this /* comment is never closed in the file");
      i = j_.text.size();
      return false;
    }
    i = end + 2;
    return true;
  }

  // The tokens of one directive's line (comments removed), from just after the '#'.
  std::size_t directive(std::size_t i) {
    const std::string& s = j_.text;
    const int line = line_at(i);
    std::vector<std::string> tokens;
    while (i < s.size() && s[i] != '\n') {
      if (s.compare(i, 2, "//") == 0) {
        while (i < s.size() && s[i] != '\n') ++i;
        break;
      }
      if (s.compare(i, 2, "/*") == 0) {
        if (!skip_block_comment(i)) break;
        tokens.push_back(" ");  // a comment separates tokens, as a space would
        continue;
      }
      if (std::isspace(static_cast<unsigned char>(s[i]))) {
        if (!tokens.empty() && tokens.back() != " ") tokens.push_back(" ");
        ++i;
        continue;
      }
      std::size_t b = i;
      if (ident_char(s[i]) || s[i] == '.') {
        while (i < s.size() && (ident_char(s[i]) || s[i] == '.')) ++i;
      } else {
        ++i;
      }
      tokens.push_back(s.substr(b, i - b));
    }
    // Spaces were kept only to tell `#define F(x)` (a function-like macro) from `#define F (x)`.
    std::vector<std::string> words;
    bool function_like = false;
    for (std::size_t k = 0; k < tokens.size(); ++k) {
      if (tokens[k] == " ") continue;
      if (words.size() == 2 && tokens[k] == "(" && tokens[k - 1] != " ") function_like = true;
      words.push_back(tokens[k]);
    }
    handle_directive(words, function_like, line);
    return i;
  }

  void handle_directive(const std::vector<std::string>& w, bool function_like, int line) {
    if (w.empty()) return;  // the null directive
    const std::string& d = w[0];
    if (d == "define") {
      if (w.size() < 2 || !ident_start(w[1][0])) return;  // glslang reports it
      const std::string& name = w[1];
      if (std::string why = custom_name_reservation(name); !why.empty()) {
        error(line, "#define " + name + ": " + why);
        return;
      }
      // What the macro stands for, counted as its tokens with earlier macros expanded: the size
      // checks count code after expansion (a macro of a macro of a long sum is one long sum).
      std::uint64_t weight = 0;
      std::set<std::string> params;
      std::size_t body = 2;
      if (function_like) {
        for (body = 3; body < w.size() && w[body] != ")"; ++body)
          if (w[body] != ",") params.insert(w[body]);
        ++body;
      }
      for (std::size_t k = body; k < w.size(); ++k) weight += params.count(w[k]) ? 1 : token_weight(w[k]);
      defined_[name] = std::max<std::uint64_t>(weight, 1);
      // A function-like macro pastes each argument once per use of its parameter, so nested
      // calls multiply (F(x) = x+x: F(F(F(a))) is 8 a's). Its multiplier is the most uses of one
      // parameter times the multipliers of the function-like macros its body calls: an upper
      // bound, which the statement's count then applies to everything inside a call's brackets.
      multiplier_.erase(name);
      if (function_like) {
        std::uint64_t uses = 1, inner = 1;
        for (const std::string& p : params)
          uses = std::max<std::uint64_t>(uses, std::uint64_t(std::count(w.begin() + long(body), w.end(), p)));
        for (std::size_t k = body; k < w.size(); ++k)
          if (auto it = multiplier_.find(w[k]); it != multiplier_.end()) inner = times(inner, it->second);
        multiplier_[name] = times(uses, inner);
      }
      if (std::find(out_.macros.begin(), out_.macros.end(), name) == out_.macros.end()) out_.macros.push_back(name);
    } else if (d == "undef") {
      if (w.size() < 2) return;
      if (!defined_.count(w[1])) {
        error(line, "#undef " + w[1] + ": this file did not #define " + w[1] +
                        "; a custom file may take back only its own macros");
        return;
      }
      defined_.erase(w[1]);
      multiplier_.erase(w[1]);
    } else if (d == "if" || d == "ifdef" || d == "ifndef") {
      open_conditionals_.push_back({d, line});
    } else if (d == "elif" || d == "else") {
      if (open_conditionals_.empty()) error(line, "#" + d + " without an #if, #ifdef or #ifndef before it in this file");
    } else if (d == "endif") {
      if (open_conditionals_.empty()) error(line, "#endif without an #if, #ifdef or #ifndef before it in this file");
      else open_conditionals_.pop_back();
    } else if (d == "extension") {
      const std::string name = w.size() > 1 ? w[1] : "";
      const std::vector<std::string>& allowed = allowed_custom_extensions();
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        error(line, "#extension " + name + " is not allowed in custom code; custom files may enable only " + list +
                        " (docs/CUSTOM_NODES.md, \"What custom code may use\")");
      }
    } else if (d == "line" || d == "version" || d == "include" || d == "pragma") {
      static const std::map<std::string, std::string> why = {
          {"line", "it would move glslang's errors to other files and lines"},
          {"version", "the generated shader's #version is the only one"},
          {"include", "a custom file is one file; it reads nothing else"},
          {"pragma", "a pragma changes how the whole shader compiles"}};
      error(line, "#" + d + " is not allowed in custom code: " + why.at(d));
    }
  }

  // How many tokens `t` stands for once macros are expanded.
  std::uint64_t token_weight(const std::string& t) const {
    auto it = defined_.find(t);
    return it == defined_.end() ? 1 : it->second;
  }

  std::size_t code_token(std::size_t i) {
    const std::string& s = j_.text;
    const int line = line_at(i);
    std::size_t b = i;
    const char c = s[i];
    if (ident_char(c) || (c == '.' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
      // identifiers and numbers (with exponents and suffixes) in one sweep
      while (i < s.size() && (ident_char(s[i]) || s[i] == '.' ||
                              ((s[i] == '+' || s[i] == '-') && (s[i - 1] == 'e' || s[i - 1] == 'E') &&
                               std::isdigit(static_cast<unsigned char>(s[b]))))) ++i;
    } else {
      ++i;
    }
    const std::string t = s.substr(b, i - b);
    if (!statement_line_) statement_line_ = line;
    const std::uint64_t pasted = brackets_.empty() ? 1 : brackets_.back().multiplier;
    statement_tokens_ += times(token_weight(t), pasted);
    if (statement_tokens_ > limits::kMaxCustomStatementTokens && !statement_reported_) {
      statement_reported_ = true;
      error(statement_line_ ? statement_line_ : line,
            "this statement is more than " + std::to_string(limits::kMaxCustomStatementTokens) +
                " tokens long (macros expanded); split it into statements of at most that many" + kLimitsDoc);
    }
    if (t == ";" || t == "{" || t == "}") {
      statement_tokens_ = 0;
      statement_line_ = 0;
      statement_reported_ = false;
    }
    if (t == "(" || t == "[" || t == "{") {
      // The brackets of a function-like macro's call: what is inside is pasted once per use.
      const auto call = multiplier_.find(previous_);
      brackets_.push_back({t, line, t == "(" && call != multiplier_.end() ? times(pasted, call->second) : pasted});
      if (brackets_.size() > limits::kMaxCustomNesting && !nesting_reported_) {
        nesting_reported_ = true;
        error(line, "brackets nest more than " + std::to_string(limits::kMaxCustomNesting) + " deep here" + kLimitsDoc);
      }
    } else if (t == ")" || t == "]" || t == "}") {
      if (!brackets_.empty()) brackets_.pop_back();
      else if (!unbalanced_reported_) {
        unbalanced_reported_ = true;
        error(line, "'" + t + "' closes nothing this file opened");
      }
    }
    array_size(t, line);
    if (ident_start(t[0])) words_[0] = words_[1], words_[1] = t;
    previous_ = t;
    return i;
  }

  // `[N]` with a literal N: an array's size, multiplied over `[N][M]` and by the scalars of the
  // type word before it (`vec4 a[N]`, `vec4[N](...)`). Sizes that are expressions are left to the
  // SPIR-V check, which sees every array's real size.
  void array_size(const std::string& t, int line) {
    if (t == "[") {
      if (previous_ != "]") {
        const std::uint64_t a = scalars_of(words_[0]), b = scalars_of(words_[1]);
        array_product_ = std::max(a, b);
      }
      size_literal_.reset();
      after_open_ = true;
      return;
    }
    if (after_open_) {
      after_open_ = false;
      size_literal_ = integer_literal(t);
      if (size_literal_) return;
    }
    if (t == "]" && size_literal_ && previous_ != "[") {
      array_product_ = std::min<std::uint64_t>(array_product_ * std::max<std::uint64_t>(*size_literal_, 1),
                                               std::uint64_t(1) << 62);
      size_literal_.reset();
      if (array_product_ > limits::kMaxCustomArrayScalars && !array_reported_line_.count(line)) {
        array_reported_line_.insert(line);
        error(line, "an array of more than " + std::to_string(limits::kMaxCustomArrayScalars) +
                        " scalars; custom code's arrays may hold at most that many" + kLimitsDoc);
      }
      return;
    }
    size_literal_.reset();
  }

  Joined j_;
  const std::string& file_;
  CustomCodeScan out_;
  std::map<std::string, std::uint64_t> defined_;  // macros now defined, with their weights
  std::map<std::string, std::uint64_t> multiplier_;  // function-like macros: uses of an argument
  std::vector<Open> open_conditionals_, brackets_;
  std::uint64_t statement_tokens_ = 0;
  int statement_line_ = 0;
  bool statement_reported_ = false, nesting_reported_ = false, unbalanced_reported_ = false;
  std::string words_[2], previous_;  // the last two identifiers, the last token
  std::uint64_t array_product_ = 1;
  std::optional<std::uint64_t> size_literal_;
  bool after_open_ = false;
  std::set<int> array_reported_line_;
};

}  // namespace

const std::vector<std::string>& allowed_custom_extensions() {
  // GL_EXT_control_flow_attributes only adds [[unroll]] and [[dont_unroll]] hints: no capability,
  // no new kind of memory. Anything else a custom node could want is in GLSL 4.60 itself.
  static const std::vector<std::string> allowed = {"GL_EXT_control_flow_attributes"};
  return allowed;
}

std::string custom_name_reservation(const std::string& name) {
  // GLSL's keywords and reserved words (4.60, section 3.6) that an identifier could collide with.
  static const std::set<std::string> keywords = {
      "const", "uniform", "buffer", "shared", "attribute", "varying", "coherent", "volatile", "restrict",
      "readonly", "writeonly", "atomic_uint", "layout", "centroid", "flat", "smooth", "noperspective", "patch",
      "sample", "invariant", "precise", "break", "continue", "do", "for", "while", "switch", "case", "default",
      "if", "else", "subroutine", "in", "out", "inout", "int", "void", "bool", "true", "false", "float", "double",
      "discard", "return", "vec2", "vec3", "vec4", "ivec2", "ivec3", "ivec4", "bvec2", "bvec3", "bvec4", "uint",
      "uvec2", "uvec3", "uvec4", "dvec2", "dvec3", "dvec4", "mat2", "mat3", "mat4", "mat2x2", "mat2x3", "mat2x4",
      "mat3x2", "mat3x3", "mat3x4", "mat4x2", "mat4x3", "mat4x4", "dmat2", "dmat3", "dmat4", "lowp", "mediump",
      "highp", "precision", "struct", "common", "partition", "active", "asm", "class", "union", "enum", "typedef",
      "template", "this", "resource", "goto", "inline", "noinline", "public", "static", "extern", "external",
      "interface", "long", "short", "half", "fixed", "unsigned", "superp", "input", "output", "filter", "sizeof",
      "cast", "namespace", "using", "main",
      // the preprocessor's own names
      "defined", "__LINE__", "__FILE__", "__VERSION__", "GL_core_profile", "GL_es_profile", "GL_compatibility_profile",
      "VULKAN", "GL_SPIRV"};
  if (keywords.count(name)) return "'" + name + "' is a GLSL keyword or reserved name";
  // What the templates and the generator name their own functions, variables, constants and
  // include guards with (glsl_templates/, core/src/generator*.cpp): a custom name there would
  // redefine or rewrite the renderer's code.
  static const std::vector<std::string> prefixes = {
      "gl_", "GL_", "sdf_", "scene_", "generic_", "GENERIC_", "bvh_", "PROCSDF_", "procsdf_", "COUNTER_", "g_", "__"};
  for (const std::string& p : prefixes)
    if (name.compare(0, p.size(), p) == 0)
      return "names starting with '" + p + "' are reserved for GLSL or for the renderer's own code";
  return {};
}

CustomCodeScan scan_custom_code(const std::string& text, const std::string& file) {
  return Scanner(text, file).run(text);
}

}  // namespace procsdf
