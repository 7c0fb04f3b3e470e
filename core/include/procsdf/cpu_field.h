// The scene's distance field evaluated on the CPU in double precision, node by node from the
// table's CPU functions. It is the reference the GPU is checked against, and the basis of bounds.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "procsdf/scene.h"

namespace procsdf {

struct FieldSample {
  double distance;
  int object;  // index into Scene::objects of the closest object
};

class CpuField {
 public:
  // The scene must be valid (as load_scene_* and validate_scene guarantee). A custom node has a
  // CPU function only when a program supplied one (TypeRegistry::set_cpu_*); where one is missing
  // the field evaluates to NaN there, and missing_cpu_functions() says which nodes lack one.
  explicit CpuField(const Scene& scene);

  // Ok, or one error per node whose type has no CPU function ("custom node 'bulb' (Mandelbulb)
  // has no CPU evaluator ...").
  static Status missing_cpu_functions(const Scene& scene);

  FieldSample evaluate(const glm::dvec3& p) const;
  // Distance of one node's sub-graph (any node, object or not) at p.
  double evaluate_node(int node_index, const glm::dvec3& p) const;

 private:
  struct Entry {
    const NodeType* type;
    std::vector<int> inputs;
    const ParamValues* params;
    Similarity to_local;  // built-in transforms: the inverse of the node's motion
    double distance_scale = 1;  // and its scale; custom nodes: 1 / their Lipschitz bound
    bool continues_fold = false;  // a fold link whose first input is one too (a chain of them)
  };
  // An operation's value at p, its first input's value `first` where given (a fold's link).
  double operation_value(const Entry& e, const double* first, const glm::dvec3& p) const;

  std::shared_ptr<const TypeRegistry> types_;  // keeps the rows `type` points at alive
  std::vector<Entry> entries_;
  std::vector<int> objects_;
};

}  // namespace procsdf
