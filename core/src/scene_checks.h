// The checks that the loader, validate_scene and set_parameter share, so all three give the same
// message for the same mistake. Private to core.
#pragma once

#include <cstddef>
#include <string>

#include "procsdf/scene.h"

namespace procsdf {

// Where validate_scene's findings point. The loader knows the line of each input, of each object's
// material and of each entry of "objects"; a scene built in code only has each node's own line.
class SceneLines {
 public:
  virtual ~SceneLines() = default;
  virtual int inputs(const Node& n) const { return n.line; }                   // "input"/"inputs"
  virtual int input(const Node& n, std::size_t) const { return n.line; }       // one input's name
  virtual int param(const Node& n, std::size_t) const { return n.line; }       // one parameter
  virtual int material(const Material& m, std::size_t) const { return m.line; }  // one parameter
  virtual int objects() const { return 0; }                                   // the "objects" key
  virtual int object(std::size_t) const { return 0; }                          // an "objects" entry
};

Diagnostics validate_scene(const Scene& scene, const SceneLines& lines);

// A number as a user would write it: integers without an exponent, others in the fewest digits
// that read back as the same double (so a value just outside a range never prints as its bound).
std::string number_text(double v);

// Why `value` is not allowed for `spec` ("parameter 'radius' is -1; expected a value in [0,
// 1000000]"), or "" when it is. Name parameters are not checked here.
std::string param_value_problem(const ParamSpec& spec, const glm::dvec3& value);

// "exactly 2 inputs", "2 or more inputs", "no inputs".
std::string input_count_text(const NodeType& type);

}  // namespace procsdf
