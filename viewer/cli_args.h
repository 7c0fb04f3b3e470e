// A small argument reader for the procsdf subcommands: flags with values, positional arguments,
// and an error that names the flag when a value is missing or malformed.
#pragma once

#include <charconv>
#include <optional>
#include <string>
#include <vector>

namespace procsdf::cli {

class Args {
 public:
  Args(int argc, char** argv, int first) {
    for (int i = first; i < argc; ++i) items_.emplace_back(argv[i]);
  }

  // Removes "--name VALUE" (or "-s VALUE" for a short alias) and returns VALUE. A flag given twice
  // is an error that names it (which value was meant is anyone's guess).
  std::optional<std::string> take(const std::string& name, const std::string& alias = {}) {
    std::optional<std::string> value = take_next(name, alias);
    if (value && count(name, alias) > 0) error_ = name + " is given more than once; give it once";
    return value;
  }

  // take() for a flag that may be repeated (--animate, --param): the first of those left.
  std::optional<std::string> take_next(const std::string& name, const std::string& alias = {}) {
    for (std::size_t i = 0; i < items_.size(); ++i) {
      if (items_[i] == name || (!alias.empty() && items_[i] == alias)) {
        if (i + 1 >= items_.size()) {
          error_ = name + " needs a value";
          items_.erase(items_.begin() + long(i));
          return std::nullopt;
        }
        std::string v = items_[i + 1];
        items_.erase(items_.begin() + long(i), items_.begin() + long(i) + 2);
        return v;
      }
    }
    return std::nullopt;
  }

  // Removes a flag without a value and says whether it was there.
  bool flag(const std::string& name) {
    bool found = false;
    for (std::size_t i = 0; i < items_.size(); ++i)
      if (items_[i] == name) {
        if (found) error_ = name + " is given more than once; give it once";
        items_.erase(items_.begin() + long(i));
        found = true;
        --i;
      }
    return found;
  }

  // Whether --help or -h is among the arguments.
  bool wants_help() const {
    for (const std::string& a : items_)
      if (a == "--help" || a == "-h") return true;
    return false;
  }

  template <class Int>
  std::optional<Int> take_int(const std::string& name, Int min, Int max) {
    auto v = take(name);
    if (!v) return std::nullopt;
    Int out{};
    auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
    if (!error_.empty()) return std::nullopt;
    if (ec != std::errc() || ptr != v->data() + v->size() || out < min || out > max) {
      error_ = name + " expects an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
               "], got '" + *v + "'";
      return std::nullopt;
    }
    return out;
  }

  std::size_t count(const std::string& name, const std::string& alias) const {
    std::size_t n = 0;
    for (const std::string& a : items_) n += a == name || (!alias.empty() && a == alias);
    return n;
  }

  // What is left once every known flag has been taken: positionals, or unknown flags.
  const std::vector<std::string>& rest() const { return items_; }
  const std::string& error() const { return error_; }

 private:
  std::vector<std::string> items_;
  std::string error_;
};

}  // namespace procsdf::cli
