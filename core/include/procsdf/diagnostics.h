// Diagnostics and Result: how every layer of procsdf reports failure. The library never prints or
// exits; it returns a Result holding either a value or a list of located diagnostics, and the
// command line (or an embedding program) decides how to show them.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace procsdf {

enum class Severity { Error, Warning };

// One message with its place: file and line (0 when unknown) and, where it applies, the node or
// material it concerns. format() gives "scene.json:14: node 'ring': unknown type 'tours'; ...".
struct Diagnostic {
  Severity severity = Severity::Error;
  std::string file;
  int line = 0;
  std::string node;  // node or material name, empty when the message is about the scene as a whole
  std::string message;
  std::string subject = "node";  // what `node` names: "node" or "material"

  std::string format() const;
};

using Diagnostics = std::vector<Diagnostic>;

// Joins diagnostics one per line, as the command line prints them.
std::string format_diagnostics(const Diagnostics& diagnostics);

// A value or the diagnostics that explain why there is none.
template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Diagnostics errors) : errors_(std::move(errors)) {}
  Result(Diagnostic error) : errors_{std::move(error)} {}

  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() { return *value_; }
  const T& operator*() const { return *value_; }
  const Diagnostics& errors() const { return errors_; }
  std::string error_text() const { return format_diagnostics(errors_); }

 private:
  std::optional<T> value_;
  Diagnostics errors_;
};

// Result for operations with nothing to return.
struct Ok {};
using Status = Result<Ok>;

inline Diagnostic make_error(std::string message, std::string file = {}, int line = 0,
                             std::string node = {}) {
  return Diagnostic{Severity::Error, std::move(file), line, std::move(node), std::move(message)};
}

}  // namespace procsdf
