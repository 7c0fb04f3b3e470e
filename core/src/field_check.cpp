// See field_check.h. The samples: a jittered n^3 grid over the region, and at each grid point the
// six points at +-h along the axes, so every point has a central-difference gradient; neighbouring
// grid points give difference quotients at the grid's scale as well.
#include "procsdf/field_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "procsdf/generator.h"
#include "procsdf/scene.h"
#include "scene_checks.h"

namespace procsdf {
namespace {

std::string vec_text(const glm::dvec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", v.x, v.y, v.z);
  return buf;
}

std::string num(double v, int digits = 4) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

constexpr double kLipschitzTolerance = 1.05;  // sampling and float noise stay well inside 5%
constexpr double kExactTolerance = 0.05;      // |grad| within 5% of 1 at 95% of near-surface points

// FieldCheckReport::overstep and where it is largest, from the samples: one per cell of the n^3
// grid (centres in i, j, k order), d their traced values. The nearest sample inside is searched
// in growing shells of cells around each sample outside: a sample r cells away in some axis lies
// at least (r - 0.5) cells away (the jitter keeps each within the middle half of its cell), so
// the search ends once a shell is farther than the nearest found or than the value (a ratio
// below 1 either way), or goes through every inside sample once the shells hold more cells.
struct Overstep {
  double ratio = 0;
  std::optional<glm::dvec3> at;
};

Overstep find_overstep(const std::vector<glm::dvec3>& centres, const std::vector<float>& d, int n, const glm::dvec3& cell) {
  std::vector<std::size_t> inside;
  std::vector<char> is_inside(centres.size(), 0);
  for (std::size_t c = 0; c < centres.size(); ++c)
    if (d[7 * c] < 0) {
      inside.push_back(c);
      is_inside[c] = 1;
    }
  Overstep out;
  if (inside.empty()) return out;
  const double step = std::min({cell.x, cell.y, cell.z});
  const auto index = [n](int i, int j, int k) { return (std::size_t(i) * std::size_t(n) + std::size_t(j)) * std::size_t(n) + std::size_t(k); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const std::size_t c = index(i, j, k);
        const double value = d[7 * c];
        if (!(value > 0) || !std::isfinite(value)) continue;
        double nearest = INFINITY;
        for (int r = 1; r < n && (r - 0.5) * step < std::min(nearest, value); ++r) {
          const double shell_cells = std::pow(2.0 * r + 1, 3);
          if (shell_cells > double(inside.size())) {
            for (std::size_t q : inside) nearest = std::min(nearest, glm::length(centres[q] - centres[c]));
            break;
          }
          for (int a = std::max(0, i - r); a <= std::min(n - 1, i + r); ++a)
            for (int b = std::max(0, j - r); b <= std::min(n - 1, j + r); ++b)
              for (int e = std::max(0, k - r); e <= std::min(n - 1, k + r); ++e) {
                if (std::max({std::abs(a - i), std::abs(b - j), std::abs(e - k)}) != r) continue;  // inner shells done
                const std::size_t q = index(a, b, e);
                if (is_inside[q]) nearest = std::min(nearest, glm::length(centres[q] - centres[c]));
              }
        }
        if (std::isfinite(nearest) && value / nearest > out.ratio) out = {value / nearest, centres[c]};
      }
  return out;
}

}  // namespace

std::string FieldCheckReport::text() const {
  std::string t;
  t += "custom primitive '" + type_name + "' over " + vec_text(region_min) + " .. " + vec_text(region_max) + ", " +
       std::to_string(probes) + " probes\n";
  // The scene's closest-object test never picks a NaN, so a NaN of the function reaches the probe
  // as +infinity; both count as non-finite.
  t += "  NaN values: " + std::to_string(nan_count) + (first_nan_at ? " (first at " + vec_text(*first_nan_at) + ")" : "") + "\n";
  t += "  infinite values (or NaN, which the closest-object test turns into +inf): " + std::to_string(inf_count) +
       (first_inf_at ? " (first at " + vec_text(*first_inf_at) + ")" : "") + "\n";
  t += "  overstep: the traced value is at most " + num(overstep, 3) +
       " times the distance to the nearest sampled point inside (above 1 the tracer steps through the surface)\n";
  t += "  Lipschitz constant: about " + num(lipschitz_estimate) +
       (lipschitz_declared ? ", declared " + num(*lipschitz_declared) : std::string(", none declared (the tracer assumes 1)")) + "\n";
  t += "  gradient norm near the surface (" + std::to_string(near_surface) + " samples, as traced): " + num(gradient_min) +
       " .. " + num(gradient_max) + ", 95% within " + num(gradient_p95_deviation) + " of 1\n";
  if (loop_limited) t += "  probes cut short by the device's loop limit: " + std::to_string(loop_limited) + "\n";
  t += "  distance: " + classification + (declared_exact ? " (declared exact)" : "") + "\n";
  if (has_inside)
    t += "  interior within " + vec_text(inside_min) + " .. " + vec_text(inside_max) +
         (inside_touches_region ? " (reaches the sampled region's edge: widen --region)" : "") + "\n";
  else
    t += "  no point inside the surface was sampled\n";
  for (const std::string& f : faults) t += "FAULT: " + f + "\n";
  t += faults.empty() ? "ok: every declared property holds\n" : std::to_string(faults.size()) + " fault(s)\n";
  return t;
}

Result<FieldCheckReport> check_custom_primitive(const CustomSource& source, const FieldCheckOptions& options,
                                                const ProbeFunction& probe) {
  CustomTypes custom = make_type_registry({source});
  if (!custom.errors.empty()) return custom.errors;
  const NodeType* type = nullptr;
  for (const NodeType& t : custom.registry->node_types())
    if (t.custom) type = &t;
  if (!type || type->category != NodeCategory::Primitive)
    return make_error(std::string("procsdf check evaluates custom primitives; this file defines ") +
                          (type ? "a " + std::string(category_name(type->category)) : std::string("a material")),
                      source.file);

  // A one-object scene of the primitive with its defaults (or the given values).
  Scene scene;
  scene.source_file = source.file;
  scene.types = custom.registry;
  Material m;
  m.name = "m";
  m.type = "diffuse";
  m.params = {ParamValue{glm::dvec3(0.5), {}}};
  scene.materials.push_back(m);
  Node field;
  field.name = "field";
  field.type = type->name;
  for (const ParamSpec& p : type->params) field.params.push_back(ParamValue{p.default_value, {}});
  for (const auto& [name, value] : options.params) {
    const int i = type->param_index(name);
    if (i < 0) return make_error("'" + type->name + "' has no parameter '" + name + "'", source.file, type->custom->name_line);
    field.params[std::size_t(i)].v = type->params[std::size_t(i)].kind == ParamKind::Vec3 ? value : glm::dvec3(value.x, 0, 0);
  }
  Node object;
  object.name = "object";
  object.type = "object";
  object.inputs = {"field"};
  object.params = {ParamValue{glm::dvec3(0), "m"}};
  scene.nodes = {field, object};
  scene.objects = {"object"};
  Result<CompiledScene> kernel = compile_scene(scene, GeneratorOptions{KernelKind::Probe});
  if (!kernel) return kernel.errors();

  FieldCheckReport r;
  r.type_name = type->name;
  r.declared_exact = type->exact_distance;
  r.declared_bounds = type->bounds;
  if (type->lipschitz != 1.0) r.lipschitz_declared = type->lipschitz;  // `// lipschitz 1` says what the tracer assumes anyway
  r.region_min = glm::dvec3(-2.0);
  r.region_max = glm::dvec3(2.0);
  if (type->bounds) {
    const DeclaredBounds& b = *type->bounds;
    const glm::dvec3 lo = b.is_sphere ? b.center - b.radius : b.min, hi = b.is_sphere ? b.center + b.radius : b.max;
    const glm::dvec3 c = 0.5 * (lo + hi), half = 0.625 * (hi - lo);
    r.region_min = c - half;
    r.region_max = c + half;
  }
  if (options.region_min) r.region_min = *options.region_min;
  if (options.region_max) r.region_max = *options.region_max;

  const int n = std::max(options.points_per_axis, 4);
  const glm::dvec3 cell = (r.region_max - r.region_min) / double(n);
  const double h = 1e-3 * std::max({cell.x, cell.y, cell.z}) * n / 4.0;
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> jitter(0.25, 0.75);
  std::vector<glm::dvec3> centres;
  std::vector<std::array<float, 3>> points;
  centres.reserve(std::size_t(n) * n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const glm::dvec3 p = r.region_min + cell * glm::dvec3(i + jitter(rng), j + jitter(rng), k + jitter(rng));
        centres.push_back(p);
        const glm::dvec3 offsets[7] = {{0, 0, 0}, {h, 0, 0}, {-h, 0, 0}, {0, h, 0}, {0, -h, 0}, {0, 0, h}, {0, 0, -h}};
        for (const glm::dvec3& o : offsets) points.push_back({float(p.x + o.x), float(p.y + o.y), float(p.z + o.z)});
      }
  Result<ProbeResult> probed = probe(*kernel, points);
  if (!probed) return probed.errors();
  const std::vector<float>& d = probed->distances;
  r.probes = d.size();
  r.loop_limited = probed->loop_limited;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const glm::dvec3 at(points[i][0], points[i][1], points[i][2]);
    if (std::isnan(d[i]) && r.nan_count++ == 0) r.first_nan_at = at;
    if (std::isinf(d[i]) && r.inf_count++ == 0) r.first_inf_at = at;
  }

  // Lipschitz: the largest gradient norm and grid-neighbour difference quotient of the traced
  // field, times the declared L the generator divided by.
  double traced_l = 0;
  std::vector<double> deviations;
  r.gradient_min = 1e30;
  r.gradient_max = 0;
  const double band = 2.0 * glm::length(cell);
  auto finite = [](double v) { return std::isfinite(v); };
  for (std::size_t c = 0; c < centres.size(); ++c) {
    const float* v = &d[7 * c];
    if (!std::all_of(v, v + 7, [&](float x) { return finite(x); })) continue;
    const glm::dvec3 g = glm::dvec3(v[1] - v[2], v[3] - v[4], v[5] - v[6]) / (2.0 * h);
    const double norm = glm::length(g);
    traced_l = std::max(traced_l, norm);
    if (std::abs(v[0]) < band) {
      deviations.push_back(std::abs(norm - 1.0));
      r.gradient_min = std::min(r.gradient_min, norm);
      r.gradient_max = std::max(r.gradient_max, norm);
    }
    if (v[0] < 0) {
      const glm::dvec3 lo = centres[c] - cell, hi = centres[c] + cell;
      r.inside_min = r.has_inside ? glm::min(r.inside_min, lo) : lo;
      r.inside_max = r.has_inside ? glm::max(r.inside_max, hi) : hi;
      r.has_inside = true;
    }
    // the +z grid neighbour, at the grid's scale
    if ((c + 1) % std::size_t(n) != 0 && finite(d[7 * (c + 1)]))
      traced_l = std::max(traced_l, std::abs(d[7 * (c + 1)] - v[0]) / glm::length(centres[c + 1] - centres[c]));
  }
  r.lipschitz_estimate = traced_l * type->lipschitz;
  const Overstep overstep = find_overstep(centres, d, n, cell);
  r.overstep = overstep.ratio;
  r.overstep_at = overstep.at;
  const bool oversteps = r.overstep > kLipschitzTolerance;
  r.near_surface = deviations.size();
  if (deviations.empty()) r.gradient_min = 0;
  if (deviations.size() < 20) {
    r.classification = "unknown (too few samples near the surface; adjust --region)";
  } else {
    std::sort(deviations.begin(), deviations.end());
    r.gradient_p95_deviation = deviations[deviations.size() * 95 / 100];
    // A probe cut short by the loop limit returned whatever its loop had reached: no verdict on
    // the field as written can rest on such values.
    if (r.loop_limited) r.classification = "unknown (the device's loop limit cut probes short)";
    else if (oversteps) r.classification = "neither (the traced field is larger than the distance to the surface: the tracer oversteps)";
    else if (traced_l <= kLipschitzTolerance && r.gradient_p95_deviation <= kExactTolerance) r.classification = "exact distance";
    else if (traced_l <= kLipschitzTolerance) r.classification = "bound (Lipschitz <= 1, gradient below 1 near the surface)";
    else r.classification = "bound (at most the distance to the surface at every sample, though not Lipschitz 1: it jumps)";
  }
  if (r.has_inside) {
    r.inside_touches_region = glm::any(glm::lessThan(r.inside_min, r.region_min + 0.5 * cell)) ||
                              glm::any(glm::greaterThan(r.inside_max, r.region_max - 0.5 * cell));
  }

  if (r.loop_limited)
    r.faults.push_back("the device's loop limit cut " + std::to_string(r.loop_limited) + " of " + std::to_string(r.probes) +
                       " probes short: the field loops too long (or for ever) at those points, and its values there "
                       "are wrong (docs/RENDERING.md, \"lavapipe's loop limit\")");
  if (r.nan_count) r.faults.push_back(std::to_string(r.nan_count) + " NaN values (first at " + vec_text(*r.first_nan_at) + ")");
  if (r.inf_count)
    r.faults.push_back(std::to_string(r.inf_count) + " NaN or infinite values (first at " + vec_text(*r.first_inf_at) + ")");
  const double declared = type->lipschitz;
  if (oversteps) {
    // The declaration to suggest: the Lipschitz constant for a field that is steep throughout
    // (the samples see only part of its overstep), what removes the samples' overstep for one
    // whose Lipschitz constant comes from jumps.
    const double at_samples = declared * r.overstep;
    const double needed = r.lipschitz_estimate <= 2 * at_samples ? std::max(r.lipschitz_estimate, at_samples) : at_samples;
    r.faults.push_back("the field oversteps: at " + vec_text(*r.overstep_at) + " its traced value is " + num(r.overstep, 3) +
                       " times the distance to a sampled point inside the surface, so a step from there passes "
                       "through it (Lipschitz constant about " + num(r.lipschitz_estimate) + ", " +
                       (r.lipschitz_declared ? "declared " + num(declared) : std::string("1 assumed without // lipschitz")) +
                       "); declare `// lipschitz " + num(std::ceil(needed * 10.0) / 10.0, 3) + "`");
  }
  if (r.declared_exact && r.classification != "exact distance")
    r.faults.push_back("declared `// exact`, but the field is " + r.classification);
  if (type->bounds && r.has_inside) {
    const DeclaredBounds& b = *type->bounds;
    const double tolerance = glm::length(cell);
    bool outside = false;
    for (std::size_t c = 0; c < centres.size() && !outside; ++c) {
      if (!(d[7 * c] < 0)) continue;
      const glm::dvec3 p = centres[c];
      outside = b.is_sphere ? glm::length(p - b.center) > b.radius + tolerance
                            : glm::any(glm::lessThan(p, b.min - tolerance)) || glm::any(glm::greaterThan(p, b.max + tolerance));
    }
    if (outside) r.faults.push_back("points inside the surface lie outside the declared bounding " + std::string(b.is_sphere ? "sphere" : "box"));
  }
  return r;
}

}  // namespace procsdf
