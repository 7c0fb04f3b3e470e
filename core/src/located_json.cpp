// See located_json.h.
#include "located_json.h"

#include <algorithm>
#include <iterator>
#include <vector>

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
    if (f.node->contains(k)) {
      error_ = make_error("duplicate key '" + k + "' (each key may appear once in an object)",
                          file_, current_line());
      return false;
    }
    f.key = k;
    f.key_line = current_line();
    return true;
  }

  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::json::exception& ex) {
    std::string what = ex.what();
    // nlohmann's message repeats the position as "at line L, column C"; ours is in the prefix.
    const auto colon = what.find(": ", what.find("parse error"));
    if (colon != std::string::npos) what = what.substr(colon + 2);
    if (what.empty()) what = "invalid JSON near '" + last_token + "'";
    error_ = make_error("invalid JSON: " + what, file_, line_at(position == 0 ? 0 : position - 1));
    return false;
  }

  const Diagnostic* error() const { return error_.message.empty() ? nullptr : &error_; }

 private:
  struct Frame {
    Json* node;
    std::string pointer;
    std::string key;
    int key_line = 0;
  };

  int line_at(std::size_t offset) const {
    return int(std::upper_bound(newlines_.begin(), newlines_.end(), offset) - newlines_.begin()) + 1;
  }
  // Line of the last non-blank character read so far.
  int current_line() const {
    std::size_t i = *read_ == 0 ? 0 : *read_ - 1;
    while (i > 0 && (text_[i] == ' ' || text_[i] == '\n' || text_[i] == '\r' || text_[i] == '\t' ||
                     text_[i] == ',' || text_[i] == ']' || text_[i] == '}'))
      --i;
    return line_at(i);
  }

  // Places a new value in the current container; returns it and its pointer.
  std::pair<Json*, std::string> place(Json v) {
    if (stack_.empty()) {
      out_.root = std::move(v);
      out_.lines[""] = current_line();
      return {&out_.root, ""};
    }
    Frame& f = stack_.back();
    if (f.node->is_object()) {
      const std::string ptr = f.pointer + "/" + json_pointer_token(f.key);
      Json& slot = (*f.node)[f.key];
      slot = std::move(v);
      out_.lines[ptr] = f.key_line;
      return {&slot, ptr};
    }
    const std::string ptr = f.pointer + "/" + std::to_string(f.node->size());
    f.node->push_back(std::move(v));
    out_.lines[ptr] = current_line();
    return {&f.node->back(), ptr};
  }

  template <class V>
  bool value(V&& v) {
    place(Json(std::forward<V>(v)));
    return true;
  }
  bool open(Json container) {
    auto [node, ptr] = place(std::move(container));
    stack_.push_back(Frame{node, ptr, {}, 0});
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
  Diagnostic error_;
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

Result<LocatedJson> parse_located_json(const std::string& text, const std::string& file_name) {
  LocatedJson out;
  std::size_t read = 0;
  LocatingSax sax(text, file_name, &read, out);
  const char* base = text.data();
  TrackingIterator first(base, base, &read), last(base + text.size(), base, &read);
  // Frames hold pointers to open containers; a container only gains siblings after it is closed,
  // so no open frame's pointer is invalidated by a parent's reallocation.
  const bool ok = Json::sax_parse(first, last, &sax);
  if (!ok || sax.error()) {
    if (sax.error()) return *sax.error();
    return make_error("invalid JSON", file_name);
  }
  return out;
}

}  // namespace procsdf
