// `procsdf check`'s analysis of a custom primitive: sampled over a region (on the device, through a
// probe callback, so core stays device-free), it reports NaN and infinite values, whether the
// traced field oversteps (a value larger than the distance to the surface), an estimate of the
// Lipschitz constant, how far the gradient norm strays from 1 near the surface (exact distance,
// bound, or neither), and the bounds of the interior; and which declared properties
// (`// lipschitz`, `// exact`, a bounding sphere or box) do not hold.
//
// What the tracer needs is the unbounding-sphere property: at every point, the traced value (the
// function over its declared Lipschitz bound) is at most the distance to the surface, so a step
// of that length cannot pass through it. A Lipschitz constant of 1 implies it, but a distance
// estimate (a fractal's, whose iteration count jumps) can be a valid bound with a large
// Lipschitz constant at its jumps. So the fault is an overstep: a sampled point outside whose
// traced value is larger than its distance to a sampled point inside. The Lipschitz estimate is
// reported beside it.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "procsdf/compiled_scene.h"
#include "procsdf/custom_types.h"

namespace procsdf {

struct FieldCheckOptions {
  // The sampled box; unset: the declared bounds grown by 25%, else [-2, 2]^3.
  std::optional<glm::dvec3> region_min, region_max;
  int points_per_axis = 32;  // a jittered grid of this many points per axis, 7 probes each
  std::map<std::string, glm::dvec3> params;  // values instead of the declared defaults
  std::uint32_t seed = 1;
};

struct FieldCheckReport {
  std::string type_name;
  glm::dvec3 region_min{0.0}, region_max{0.0};
  std::size_t probes = 0;
  std::size_t nan_count = 0, inf_count = 0;
  std::size_t loop_limited = 0;  // probes the device's loop limit cut short: a fault, never "exact"
  std::optional<glm::dvec3> first_nan_at, first_inf_at;
  // The largest ratio, over the sampled points outside, of the traced value to the distance to the
  // nearest sampled point inside (the surface lies between them): above 1 the tracer can step
  // through the surface. 0 when nothing inside was sampled.
  double overstep = 0;
  std::optional<glm::dvec3> overstep_at;
  double lipschitz_estimate = 0;  // of the function as written (before the generator's 1 / L)
  std::optional<double> lipschitz_declared;
  std::size_t near_surface = 0;  // samples within two grid cells of the surface
  double gradient_min = 0, gradient_max = 0, gradient_p95_deviation = 0;  // of the traced field
  std::string classification;  // "exact distance", "bound", "neither", or why it is unknown
  bool declared_exact = false;
  bool has_inside = false;
  glm::dvec3 inside_min{0.0}, inside_max{0.0};  // grown by one grid cell
  bool inside_touches_region = false;           // the estimate may be cut off by the region
  std::optional<DeclaredBounds> declared_bounds;
  std::vector<std::string> faults;  // declared properties that do not hold, NaN, infinities

  bool ok() const { return faults.empty(); }
  std::string text() const;  // the report as `procsdf check` prints it
};

// What a probe gives back: a distance per point, and how many of the points the device's loop
// limit cut short (their distances are wrong: a loop ended early, docs/RENDERING.md).
struct ProbeResult {
  std::vector<float> distances;
  std::uint32_t loop_limited = 0;
};

// Evaluates a probe kernel at points (vk::probe_distances does this on a device).
using ProbeFunction =
    std::function<Result<ProbeResult>(const CompiledScene&, const std::vector<std::array<float, 3>>&)>;

// Parses `source` (which must define a primitive), samples it and analyses it.
Result<FieldCheckReport> check_custom_primitive(const CustomSource& source, const FieldCheckOptions& options,
                                                const ProbeFunction& probe);

}  // namespace procsdf
