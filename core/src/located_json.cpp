// See located_json.h.
#include "located_json.h"

#include <algorithm>
#include <iterator>
#include <vector>

#include "procsdf/limits.h"

namespace procsdf {
namespace {

// An iterator over the text that publishes how far the parser has read, so SAX events can be
// placed. nlohmann's lexer reads one character past a number; we skip back over whitespace when
// computing the line, so "radius": 1 followed by a newline still reports the number's own line.
class TrackingIterator {
 public:
  using iterator_category = std::forward_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  TrackingIterator() = default;
  TrackingIterator(const char* p, const char* base, std::size_t* read) : p_(p), base_(base), read_(read) {}
  reference operator*() const {
    *read_ = std::max<std::size_t>(*read_, std::size_t(p_ - base_) + 1);
    return *p_;
  }
  TrackingIterator& operator++() {
    ++p_;
    return *this;
  }
  TrackingIterator operator++(int) {
    TrackingIterator t = *this;
    ++p_;
    return t;
  }
  bool operator==(const TrackingIterator& o) const { return p_ == o.p_; }
  bool operator!=(const TrackingIterator& o) const { return p_ != o.p_; }

 private:
  const char* p_ = nullptr;
  const char* base_ = nullptr;
  std::size_t* read_ = nullptr;
};

class LocatingSax {
 public:
  static constexpr std::size_t kMaxDepth = 256;

  LocatingSax(const std::string& text, const std::string& file, std::size_t* read, LocatedJson& out)
      : text_(text), file_(file), read_(read), out_(out) {
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') newlines_.push_back(i);
  }

  bool null() { return value(nullptr); }
  bool boolean(bool v) { return value(v); }
  bool number_integer(Json::number_integer_t v) { return value(v); }
  bool number_unsigned(Json::number_unsigned_t v) { return value(v); }
  bool number_float(Json::number_float_t v, const std::string&) { return value(v); }
  bool string(Json::string_t& v) { return value(v); }
  bool binary(Json::binary_t&) { return value(nullptr); }

  bool start_object(std::size_t) { return open(Json::object()); }
  bool end_object() { return close(); }
  bool start_array(std::size_t) { return open(Json::array()); }
  bool end_array() { return close(); }

  bool key(Json::string_t& k) {
    Frame& f = stack_.back();
    f.key = k;
    f.key_pending = true;
    f.key_line = current_line();
    if (k.size() > limits::kMaxKeyBytes) {
      // Every value below a key repeats it in its pointer: a huge key would cost that many times.
      fail(make_error("a key of " + std::to_string(k.size()) + " bytes; expected at most " +
                          std::to_string(limits::kMaxKeyBytes) + " (docs/ROBUSTNESS.md, \"Limits\")",
                      file_, f.key_line),
           /*with_pending_key=*/false);
      return false;
    }
    // Each key placed so far has its pointer in `lines`: a logarithmic look-up, where the ordered
    // object's own would scan every key (quadratic over the 100,000 nodes a scene may have).
    if (out_.lines.count(f.pointer + "/" + json_pointer_token(k))) {
      const int first = out_.line_of(f.pointer + "/" + json_pointer_token(k));
      failure_.duplicate_key = k;
      failure_.first_line = first;
      fail(make_error("duplicate key '" + k + "' (each key may appear once in an object; the first is on line " +
                          std::to_string(first) + ")",
                      file_, f.key_line),
           /*with_pending_key=*/false);
      return false;
    }
    return true;
  }

  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::json::exception& ex) {
    // nlohmann's text is "[json.exception.parse_error.101] parse error at line L, column C: what";
    // the position is in our prefix already, so keep only "what".
    std::string what = ex.what();
    if (what.rfind("[json.exception.", 0) == 0) {
      const auto bracket = what.find("] ");
      if (bracket != std::string::npos) what = what.substr(bracket + 2);
    }
    if (what.rfind("parse error", 0) == 0) {
      const auto colon = what.find(": ");
      if (colon != std::string::npos) what = what.substr(colon + 2);
    }
    if (what.empty()) what = "invalid JSON near '" + last_token + "'";

    // The parser stops at the character that does not fit: the line of the last one it consumed
    // (blanks skipped, so the end of the input counts as the last line with something on it).
    const std::ptrdiff_t end = std::ptrdiff_t(std::min(position, text_.size()));
    const std::ptrdiff_t at = last_significant(end - 1);
    int line = at < 0 ? 1 : line_at(std::size_t(at));
    std::string message = "invalid JSON: " + what;
    if (ex.id == 406) {
      // nlohmann refuses numbers that overflow a double ("1e999") rather than make them infinite.
      message = "the number " + last_token + " is too large to be a finite number; expected a finite number";
    } else if (at >= 0 && (text_[at] == '}' || text_[at] == ']')) {
      // A closing bracket where a key or value belongs: the mistake is just before it.
      const std::ptrdiff_t before = last_significant(at - 1);
      if (before >= 0 && text_[before] == ',') {
        message += " (a trailing ',' before the '" + std::string(1, text_[at]) + "' on line " +
                   std::to_string(line) + "; JSON allows none)";
        line = line_at(std::size_t(before));
      } else if (before >= 0 && text_[before] == ':') {
        message += " (a value is missing after the ':')";
        line = line_at(std::size_t(before));
      }
    } else if (!last_token.empty() && end >= std::ptrdiff_t(last_token.size()) &&
               (what.find("expected '}'") != std::string::npos ||
                what.find("expected ']'") != std::string::npos) &&
               what.find("end of input") == std::string::npos &&
               text_.compare(std::size_t(end) - last_token.size(), last_token.size(), last_token) == 0) {
      // A value where a separator belongs: most often a ',' left out at the end of a line.
      const std::ptrdiff_t before = last_significant(end - std::ptrdiff_t(last_token.size()) - 1);
      if (before >= 0)
        message += " (is a ',' missing at the end of line " + std::to_string(line_at(std::size_t(before))) + "?)";
    }
    fail(make_error(message, file_, line), /*with_pending_key=*/true);
    return false;
  }

  const Diagnostic* error() const { return error_.message.empty() ? nullptr : &error_; }
  const JsonFailure& failure() const { return failure_; }

 private:
  struct Frame {
    Json* node;
    std::string pointer;
    std::string token;  // this container's key or index in its parent, unescaped
    std::string key;
    int key_line = 0;
    bool key_pending = false;  // a key was read and its value has not started yet
  };

  // Records the error and where the parser stood: the open containers and, when asked, the key
  // whose value was being read.
  void fail(Diagnostic d, bool with_pending_key) {
    error_ = std::move(d);
    failure_.path.clear();
    for (std::size_t i = 1; i < stack_.size(); ++i) failure_.path.push_back(stack_[i].token);
    if (with_pending_key && !stack_.empty() && stack_.back().key_pending)
      failure_.path.push_back(stack_.back().key);
  }

  // 1-based line of the character at `offset`; a newline belongs to the line it ends.
  int line_at(std::size_t offset) const {
    return int(std::lower_bound(newlines_.begin(), newlines_.end(), offset) - newlines_.begin()) + 1;
  }
  std::ptrdiff_t last_significant(std::ptrdiff_t i) const {
    while (i >= 0 && (text_[std::size_t(i)] == ' ' || text_[std::size_t(i)] == '\n' ||
                      text_[std::size_t(i)] == '\r' || text_[std::size_t(i)] == '\t'))
      --i;
    return i;
  }
  // Line of the token just read. The lexer reads one character past a number (and may have read a
  // separator or closing bracket there), so those are skipped back over too.
  int current_line() const {
    std::size_t i = *read_ == 0 ? 0 : *read_ - 1;
    while (i > 0 && (text_[i] == ' ' || text_[i] == '\n' || text_[i] == '\r' || text_[i] == '\t' ||
                     text_[i] == ',' || text_[i] == ']' || text_[i] == '}'))
      --i;
    return line_at(i);
  }

  // Places a new value in the current container; returns it, its pointer and its token.
  struct Placed {
    Json* node;
    std::string pointer;
    std::string token;
  };
  Placed place(Json v) {
    const int value_line = current_line();
    ++values_;
    if (stack_.empty()) {
      out_.root = std::move(v);
      out_.lines[""] = value_line;
      out_.value_lines[""] = value_line;
      return {&out_.root, "", ""};
    }
    Frame& f = stack_.back();
    if (f.node->is_object()) {
      const std::string ptr = f.pointer + "/" + json_pointer_token(f.key);
      // The key is new (key() checked), so it is appended without the ordered object's scan.
      auto& members = static_cast<Json::object_t::Container&>(f.node->get_ref<Json::object_t&>());
      members.emplace_back(f.key, std::move(v));
      Json& slot = members.back().second;
      out_.lines[ptr] = f.key_line;
      out_.value_lines[ptr] = value_line;
      f.key_pending = false;
      return {&slot, ptr, f.key};
    }
    const std::string index = std::to_string(f.node->size());
    const std::string ptr = f.pointer + "/" + index;
    f.node->push_back(std::move(v));
    out_.lines[ptr] = value_line;
    out_.value_lines[ptr] = value_line;
    return {&f.node->back(), ptr, index};
  }

  // Past the limit the document is refused: each value costs two map entries here.
  bool too_many_values() {
    if (values_ < limits::kMaxJsonValues) return false;
    fail(make_error("the file holds more than " + std::to_string(limits::kMaxJsonValues) +
                        " JSON values; expected at most that (docs/ROBUSTNESS.md, \"Limits\")",
                    file_, current_line()),
         /*with_pending_key=*/true);
    return true;
  }

  template <class V>
  bool value(V&& v) {
    if (too_many_values()) return false;
    place(Json(std::forward<V>(v)));
    return true;
  }
  bool open(Json container) {
    if (too_many_values()) return false;
    // Every open container keeps its pointer, so depth costs memory quadratically; no scene comes
    // near this, and a file that does is damaged or hostile.
    if (stack_.size() >= kMaxDepth) {
      fail(make_error("invalid JSON: arrays and objects nested deeper than " + std::to_string(kMaxDepth) +
                          " levels",
                      file_, current_line()),
           /*with_pending_key=*/true);
      return false;
    }
    Placed p = place(std::move(container));
    stack_.push_back(Frame{p.node, std::move(p.pointer), std::move(p.token), {}, 0, false});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  const std::string& text_;
  const std::string& file_;
  std::size_t* read_;
  LocatedJson& out_;
  std::vector<std::size_t> newlines_;
  std::vector<Frame> stack_;
  std::size_t values_ = 0;
  Diagnostic error_;
  JsonFailure failure_;
};

}  // namespace

std::string json_pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

Result<LocatedJson> parse_located_json(const std::string& text, const std::string& file_name,
                                       JsonFailure* failure) {
  LocatedJson out;
  std::size_t read = 0;
  LocatingSax sax(text, file_name, &read, out);
  const char* base = text.data();
  TrackingIterator first(base, base, &read), last(base + text.size(), base, &read);
  // Frames hold pointers to open containers; a container only gains siblings after it is closed,
  // so no open frame's pointer is invalidated by a parent's reallocation.
  const bool ok = Json::sax_parse(first, last, &sax);
  if (!ok || sax.error()) {
    if (failure) *failure = sax.failure();
    if (sax.error()) return *sax.error();
    return make_error("invalid JSON", file_name, 1);
  }
  return out;
}

}  // namespace procsdf
