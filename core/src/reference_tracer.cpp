// The CPU reference path tracer (reference_tracer.h). Every estimator here is chosen for being
// plainly correct rather than fast, and none follows the GLSL's:
// - diffuse: cosine-weighted directions, and each sphere light sampled by a uniform point on its
//   area; a diffuse vertex takes its sphere lights by that sampling alone (no MIS), so light a
//   sampled direction from it finds on a sphere light is not counted again;
// - metal (rough) and rough dielectric: microfacet normals drawn from D(m) cos(m) (Walter et al.
//   2007), the weight f cos / pdf computed from the BSDF and the pdf written out separately;
// - mirror and smooth dielectric: their deterministic directions, with reflection or
//   transmission chosen in proportion to the Fresnel reflectance;
// - no Russian roulette: a path runs until it ends or reaches max_bounces.
#include "procsdf/reference_tracer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include "procsdf/cpu_field.h"

namespace procsdf {
namespace {

constexpr double kPi = std::numbers::pi;
// Below this alpha (= roughness^2) a surface is perfectly smooth, as the renderer's model says.
constexpr double kMinAlpha = 1e-3;

using glm::dvec3;

// splitmix64: a stream of its own for each pixel, so the image does not depend on the threads.
struct Random {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

double max_channel(const dvec3& v) { return std::max(v.x, std::max(v.y, v.z)); }

// Any two unit vectors completing n to an orthonormal frame.
void frame_of(const dvec3& n, dvec3& t, dvec3& b) {
  const dvec3 a = std::abs(n.x) > 0.5 ? dvec3(0, 1, 0) : dvec3(1, 0, 0);
  t = glm::normalize(glm::cross(a, n));
  b = glm::cross(n, t);
}

dvec3 reflect_about(const dvec3& wo, const dvec3& m) { return 2.0 * glm::dot(wo, m) * m - wo; }

// Fresnel reflectance of unpolarised light from the definition (the mean of the s and p
// reflectances), for light arriving at cos_i on the side of index n1 towards index n2.
double fresnel_exact(double cos_i, double n1, double n2) {
  const double sin_t = n1 / n2 * std::sqrt(std::max(0.0, 1.0 - cos_i * cos_i));
  if (sin_t >= 1.0) return 1.0;  // total internal reflection
  const double cos_t = std::sqrt(1.0 - sin_t * sin_t);
  const double rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
  const double rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

// The transmitted direction by Snell's law: wo leaves the surface on m's side (index n1); the
// result goes into the other side (index n2). Zero under total internal reflection.
dvec3 refract_through(const dvec3& wo, const dvec3& m, double n1, double n2) {
  const double cos_i = glm::dot(wo, m);
  const double ratio = n1 / n2;
  const double sin2_t = ratio * ratio * (1.0 - cos_i * cos_i);
  if (sin2_t >= 1.0) return dvec3(0.0);
  return glm::normalize(-ratio * wo + (ratio * cos_i - std::sqrt(1.0 - sin2_t)) * m);
}

dvec3 schlick(const dvec3& f0, double cos_theta) {
  const double m = std::clamp(1.0 - cos_theta, 0.0, 1.0);
  return f0 + (dvec3(1.0) - f0) * std::pow(m, 5.0);
}

// GGX with height-correlated Smith masking, about the normal n (docs/RENDERING.md, "metal").
struct Ggx {
  double alpha;
  dvec3 n;
  double d(const dvec3& m) const {
    const double c = glm::dot(m, n);
    if (c <= 0) return 0;
    const double c2 = c * c, tan2 = (1 - c2) / c2, a2 = alpha * alpha;
    return a2 / (kPi * c2 * c2 * (a2 + tan2) * (a2 + tan2));
  }
  double lambda(const dvec3& w) const {
    const double c2 = glm::dot(w, n) * glm::dot(w, n);
    if (c2 <= 0) return 1e300;
    return 0.5 * (std::sqrt(1 + alpha * alpha * (1 - c2) / c2) - 1);
  }
  double g2(const dvec3& wo, const dvec3& wi) const { return 1 / (1 + lambda(wo) + lambda(wi)); }
  // m with density D(m) cos(m) over solid angle.
  dvec3 sample(Random& rng) const {
    const double u1 = rng.uniform(), u2 = rng.uniform();
    const double tan2 = alpha * alpha * u1 / (1 - u1);
    const double cos_m = 1 / std::sqrt(1 + tan2), sin_m = std::sqrt(std::max(0.0, 1 - cos_m * cos_m));
    dvec3 t, b;
    frame_of(n, t, b);
    const double phi = 2 * kPi * u2;
    return sin_m * (std::cos(phi) * t + std::sin(phi) * b) + cos_m * n;
  }
  double pdf_m(const dvec3& m) const { return d(m) * glm::dot(m, n); }
};

struct SphereLight {
  int object;  // index into Scene::objects
  dvec3 center;
  double radius;
  dvec3 radiance;
};

enum class Kind { Diffuse, Metal, Dielectric, Emissive };

struct MaterialParams {
  Kind kind;
  dvec3 color;
  double roughness = 0;
  double ior = 1;
  double strength = 0;
};

struct Hit {
  bool hit = false;
  bool out_of_steps = false;
  double t = 0;
  int object = -1;
  double side = 1;  // +1 outside every object where the ray started, -1 inside
};

class Tracer {
 public:
  Tracer(const Scene& scene, const ReferenceOptions& options) : scene_(scene), field_(scene) {
    scale_ = glm::length(scene.camera.target - scene.camera.position);
    if (!(scale_ > 0)) scale_ = 1;
    epsilon_ = options.hit_epsilon * scale_;
    leave_ = 100 * epsilon_;
    gradient_step_ = 10 * epsilon_;
    max_steps_ = options.max_steps;
  }

  Status prepare();
  int light_count() const { return int(lights_.size()); }

  struct Sample {
    dvec3 radiance{0.0};
    bool out_of_steps = false;
  };
  Sample pixel_sample(int px, int py, int width, int height, Random& rng) const;

 private:
  Hit trace(const dvec3& origin, const dvec3& direction, double t_max) const;
  dvec3 outward_normal(const dvec3& p) const;
  dvec3 sky(const dvec3& direction) const;
  dvec3 direct_light(const dvec3& p, const dvec3& n, const dvec3& albedo, Random& rng, bool& out_of_steps) const;

  const Scene& scene_;
  CpuField field_;
  std::vector<MaterialParams> object_materials_;  // by object
  std::vector<int> light_of_object_;              // by object: index into lights_, or -1
  std::vector<SphereLight> lights_;
  double scale_ = 1, epsilon_ = 0, leave_ = 0, gradient_step_ = 0;
  int max_steps_ = 0;
};

double param(const Material& m, const MaterialType& type, const char* name) {
  return m.params[std::size_t(type.param_index(name))].v.x;
}

Status Tracer::prepare() {
  Diagnostics errors;
  for (const Node& n : scene_.nodes)
    if (!find_node_type(n.type))
      errors.push_back(make_error("node '" + n.name + "' has custom type '" + n.type +
                                      "': the CPU reference renders built-in types only",
                                  scene_.source_file, n.line, n.name));
  for (const Material& m : scene_.materials)
    if (!find_material_type(m.type))
      errors.push_back(make_error("material '" + m.name + "' has custom type '" + m.type +
                                      "': the CPU reference renders built-in types only",
                                  scene_.source_file, m.line, m.name));
  if (!errors.empty()) return errors;

  for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
    const Node* object = scene_.find_node(scene_.objects[i]);
    const NodeType* object_type = find_node_type(object->type);
    const Material* m = scene_.find_material(object->params[std::size_t(object_type->param_index("material"))].text);
    const MaterialType* type = find_material_type(m->type);
    MaterialParams p;
    p.color = m->params[std::size_t(type->param_index("color"))].v;
    if (m->type == "diffuse") {
      p.kind = Kind::Diffuse;
    } else if (m->type == "metal") {
      p.kind = Kind::Metal;
      p.roughness = param(*m, *type, "roughness");
    } else if (m->type == "dielectric") {
      p.kind = Kind::Dielectric;
      p.roughness = param(*m, *type, "roughness");
      p.ior = param(*m, *type, "ior");
    } else if (m->type == "emissive") {
      p.kind = Kind::Emissive;
      p.strength = param(*m, *type, "strength");
    } else {
      return make_error("material '" + m->name + "': the CPU reference does not know type '" + m->type + "'",
                        scene_.source_file, m->line, m->name);
    }
    object_materials_.push_back(p);

    // A sphere light: emissive, a sphere under similarities alone. Its centre and radius follow
    // from the chain's motions, and the field must agree (-radius at the centre) or it is left
    // to the sampled directions.
    light_of_object_.push_back(-1);
    if (p.kind != Kind::Emissive) continue;
    std::vector<const Node*> chain;
    const Node* n = scene_.find_node(object->inputs[0]);
    while (n && find_node_type(n->type)->is_similarity()) {
      chain.push_back(n);
      n = scene_.find_node(n->inputs[0]);
    }
    if (!n || n->type != "sphere") continue;
    Similarity motion;
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) motion = motion.then(find_node_type((*it)->type)->cpu_transform((*it)->params));
    SphereLight light{int(i), motion.apply(dvec3(0.0)), motion.scale * n->params[std::size_t(find_node_type("sphere")->param_index("radius"))].v.x, p.color * p.strength};
    const double at_center = field_.evaluate_node(scene_.node_index(object->name), light.center);
    if (!(std::abs(at_center + light.radius) <= 1e-9 * (scale_ + light.radius))) continue;
    light_of_object_.back() = int(lights_.size());
    lights_.push_back(light);
  }
  return Ok{};
}

// Plain sphere tracing: steps of the distance, in the medium the ray starts in (the field's
// sign there), until the distance is under epsilon or the ray passes t_max.
Hit Tracer::trace(const dvec3& origin, const dvec3& direction, double t_max) const {
  Hit h;
  h.side = field_.evaluate(origin).distance < 0 ? -1.0 : 1.0;
  double t = 0;
  for (int step = 0; step < max_steps_; ++step) {
    const FieldSample f = field_.evaluate(origin + t * direction);
    const double d = h.side * f.distance;
    if (d < epsilon_) {
      h.hit = true;
      h.t = t;
      h.object = f.object;
      return h;
    }
    t += d;
    if (t > t_max) return h;
  }
  h.out_of_steps = true;
  return h;
}

// The field's gradient by central differences, normalised (pointing out of the objects).
dvec3 Tracer::outward_normal(const dvec3& p) const {
  const double e = gradient_step_;
  auto f = [&](const dvec3& q) { return field_.evaluate(q).distance; };
  const dvec3 g(f(p + dvec3(e, 0, 0)) - f(p - dvec3(e, 0, 0)), f(p + dvec3(0, e, 0)) - f(p - dvec3(0, e, 0)),
                f(p + dvec3(0, 0, e)) - f(p - dvec3(0, 0, e)));
  const double len = glm::length(g);
  return len > 0 && std::isfinite(len) ? g / len : dvec3(0.0);
}

// The sky: sky_bottom looking straight down to sky_top straight up, linear in the direction's
// height, times sky_strength (SCENE_FORMAT.md, "world").
dvec3 Tracer::sky(const dvec3& direction) const {
  const double t = std::clamp(0.5 * (direction.y + 1.0), 0.0, 1.0);
  const World& w = scene_.world;
  return w.sky_strength * ((1 - t) * w.sky_bottom + t * w.sky_top);
}

// Light from every sphere light reaching a diffuse point p (normal n towards the viewer), by a
// point drawn uniformly on each sphere's surface: L f cos cos' / dist^2 / pdf_area.
dvec3 Tracer::direct_light(const dvec3& p, const dvec3& n, const dvec3& albedo, Random& rng, bool& out_of_steps) const {
  dvec3 sum(0.0);
  const dvec3 from = p + leave_ * n;
  for (const SphereLight& l : lights_) {
    const double z = 1 - 2 * rng.uniform(), phi = 2 * kPi * rng.uniform();
    const double s = std::sqrt(std::max(0.0, 1 - z * z));
    const dvec3 normal_y(s * std::cos(phi), s * std::sin(phi), z);
    const dvec3 y = l.center + l.radius * normal_y;
    const dvec3 to = y - from;
    const double dist2 = glm::dot(to, to), dist = std::sqrt(dist2);
    const dvec3 wi = to / dist;
    const double cos_x = glm::dot(wi, n), cos_y = -glm::dot(wi, normal_y);
    if (cos_x <= 0 || cos_y <= 0) continue;  // below the surface, or the sphere's far side
    const Hit h = trace(from, wi, dist + l.radius);
    out_of_steps = out_of_steps || h.out_of_steps;
    if (!h.hit || h.object != l.object) continue;
    const double area = 4 * kPi * l.radius * l.radius;
    sum += l.radiance * (albedo / kPi) * (cos_x * cos_y / dist2 * area);
  }
  return sum;
}

Tracer::Sample Tracer::pixel_sample(int px, int py, int width, int height, Random& rng) const {
  Sample out;
  const Camera& cam = scene_.camera;
  const dvec3 forward = glm::normalize(cam.target - cam.position);
  const dvec3 right = glm::normalize(glm::cross(forward, cam.up));
  const dvec3 up = glm::cross(right, forward);
  const double tan_half = std::tan(glm::radians(cam.fov_y) / 2), aspect = double(width) / height;
  const double x = 2 * (px + rng.uniform()) / width - 1;
  const double y = 1 - 2 * (py + rng.uniform()) / height;
  dvec3 direction = glm::normalize(forward + x * tan_half * aspect * right + y * tan_half * up);
  dvec3 origin = cam.position;
  if (cam.aperture > 0) {
    const double focus_distance = cam.focus_distance > 0 ? cam.focus_distance : glm::length(cam.target - cam.position);
    const dvec3 focus = origin + direction * (focus_distance / glm::dot(direction, forward));
    const double r = 0.5 * cam.aperture * std::sqrt(rng.uniform()), phi = 2 * kPi * rng.uniform();
    origin += r * std::cos(phi) * right + r * std::sin(phi) * up;
    direction = glm::normalize(focus - origin);
  }

  dvec3 throughput(1.0);
  bool lights_sampled = false;  // the last vertex took the sphere lights by direct sampling
  for (int bounce = 0;; ++bounce) {
    const Hit h = trace(origin, direction, scene_.render.max_distance);
    if (h.out_of_steps) {
      out.out_of_steps = true;
      return out;
    }
    if (!h.hit) {
      if (h.side > 0) out.radiance += throughput * sky(direction);
      return out;
    }
    const dvec3 p = origin + h.t * direction;
    dvec3 n = h.side * outward_normal(p);  // towards the side the ray came from
    if (n == dvec3(0.0)) n = -direction;
    const dvec3 wo = -direction;
    const bool inside = h.side < 0;
    const MaterialParams& m = object_materials_[std::size_t(h.object)];
    if (m.kind == Kind::Emissive) {
      if (!inside && !(lights_sampled && light_of_object_[std::size_t(h.object)] >= 0))
        out.radiance += throughput * m.color * m.strength;
      return out;
    }
    if (bounce >= scene_.render.max_bounces) return out;

    const double cos_o = glm::dot(wo, n);
    dvec3 wi(0.0), weight(0.0);
    lights_sampled = false;
    if (m.kind == Kind::Diffuse) {
      bool cut = false;
      out.radiance += throughput * direct_light(p, n, m.color, rng, cut);
      if (cut) out.out_of_steps = true;
      lights_sampled = true;
      // Cosine-weighted: a uniform point of the unit disc lifted onto the hemisphere.
      const double r = std::sqrt(rng.uniform()), phi = 2 * kPi * rng.uniform();
      dvec3 t, b;
      frame_of(n, t, b);
      wi = r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(std::max(0.0, 1 - r * r)) * n;
      const double cos_i = glm::dot(wi, n), pdf = cos_i / kPi;
      weight = pdf > 0 ? (m.color / kPi) * cos_i / pdf : dvec3(0.0);
    } else if (m.kind == Kind::Metal) {
      const double alpha = m.roughness * m.roughness;
      if (alpha < kMinAlpha) {
        wi = reflect_about(wo, n);
        weight = schlick(m.color, std::abs(cos_o));
      } else if (cos_o > 0) {
        // f = F(wo.h) D(h) G2 / (4 cos_o cos_i); pdf(wi) = D(h) cos(h) / (4 wo.h).
        const Ggx g{alpha, n};
        const dvec3 h_m = g.sample(rng);
        wi = reflect_about(wo, h_m);
        const double cos_i = glm::dot(wi, n), o_h = glm::dot(wo, h_m);
        if (cos_i > 0 && o_h > 0) {
          const dvec3 f = schlick(m.color, o_h) * (g.d(h_m) * g.g2(wo, wi) / (4 * cos_o * cos_i));
          const double pdf = g.pdf_m(h_m) / (4 * o_h);
          weight = f * cos_i / pdf;
        }
      }
    } else {  // dielectric
      const double n1 = inside ? m.ior : 1.0, n2 = inside ? 1.0 : m.ior;  // this side, the other
      const double alpha = m.roughness * m.roughness;
      if (alpha < kMinAlpha) {
        const double reflectance = fresnel_exact(std::max(0.0, cos_o), n1, n2);
        if (rng.uniform() < reflectance) {
          wi = reflect_about(wo, n);
          weight = dvec3(1.0);  // F, over the probability F
        } else {
          wi = refract_through(wo, n, n1, n2);
          weight = m.color * (n1 * n1) / (n2 * n2);  // (1 - F) tint (n1/n2)^2, over 1 - F
        }
      } else if (cos_o > 0) {
        // Walter et al. 2007: f_r = F D G2 / (4 |cos_o cos_i|), f_t = (1 - F) D G2 |wi.h| |wo.h|
        // n2^2 / (|cos_o cos_i| (n1 wo.h + n2 wi.h)^2), the latter times the tint and (n1/n2)^2.
        const Ggx g{alpha, n};
        const dvec3 h_m = g.sample(rng);
        const double o_h = glm::dot(wo, h_m);
        if (o_h > 0) {
          const double reflectance = fresnel_exact(o_h, n1, n2);
          if (rng.uniform() < reflectance) {
            wi = reflect_about(wo, h_m);
            const double cos_i = glm::dot(wi, n);
            if (cos_i > 0) {
              const double f = reflectance * g.d(h_m) * g.g2(wo, wi) / (4 * cos_o * cos_i);
              const double pdf = reflectance * g.pdf_m(h_m) / (4 * o_h);
              weight = dvec3(f * cos_i / pdf);
            }
          } else {
            wi = refract_through(wo, h_m, n1, n2);
            const double cos_i = glm::dot(wi, n), i_h = glm::dot(wi, h_m);
            if (wi != dvec3(0.0) && cos_i < 0) {
              const double denom = (n1 * o_h + n2 * i_h) * (n1 * o_h + n2 * i_h);
              const double jacobian = n2 * n2 * std::abs(i_h) / denom;  // |dh / dwi|
              const double f = (1 - reflectance) * g.d(h_m) * g.g2(wo, wi) * std::abs(i_h) * o_h * n2 * n2 /
                               (cos_o * std::abs(cos_i) * denom);
              const double pdf = (1 - reflectance) * g.pdf_m(h_m) * jacobian;
              weight = m.color * (n1 * n1 / (n2 * n2)) * (f * std::abs(cos_i) / pdf);
            }
          }
        }
      }
    }
    if (!(max_channel(weight) > 0) || wi == dvec3(0.0)) return out;
    throughput *= weight;
    const bool crosses = glm::dot(wi, n) < 0;
    origin = p + (crosses ? -leave_ : leave_) * n;
    direction = glm::normalize(wi);
  }
}

}  // namespace

Result<ReferenceImage> render_reference(const Scene& scene, const ReferenceOptions& options) {
  if (options.width < 1 || options.height < 1 || options.samples < 1)
    return make_error("the CPU reference needs a size and a sample count of at least 1");
  const PixelRect rect = options.crop ? *options.crop : PixelRect{0, 0, options.width, options.height};
  if (Status s = check_crop(rect, options.width, options.height); !s.ok()) return s.errors();
  Tracer tracer(scene, options);
  if (Status s = tracer.prepare(); !s.ok()) return s.errors();

  ReferenceImage out;
  out.sphere_lights = tracer.light_count();
  for (ImageRGBA32F* image : {&out.image, &out.variance}) {
    image->width = rect.width();
    image->height = rect.height();
    image->pixels.assign(std::size_t(rect.width()) * rect.height() * 4, 0.0f);
  }
  std::atomic<int> next_row{0};
  std::atomic<std::uint64_t> samples{0}, dropped{0}, cut{0};
  auto work = [&] {
    for (int row = next_row++; row < rect.height(); row = next_row++) {
      for (int col = 0; col < rect.width(); ++col) {
        const int px = rect.x0 + col, py = rect.y0 + row;
        Random rng{options.seed * 0x2545f4914f6cdd1dull + std::uint64_t(py) * std::uint64_t(options.width) + px};
        rng.next();
        dvec3 sum(0.0), sum2(0.0);
        int n = 0;
        for (int s = 0; s < options.samples; ++s) {
          const Tracer::Sample sample = tracer.pixel_sample(px, py, options.width, options.height, rng);
          if (sample.out_of_steps) ++cut;
          const dvec3& v = sample.radiance;
          if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
            ++dropped;
            continue;
          }
          sum += v;
          sum2 += v * v;
          ++n;
        }
        samples += std::uint64_t(n);
        float* mean = out.image.at(col, row);
        float* var = out.variance.at(col, row);
        for (int c = 0; c < 3; ++c) {
          const double mu = n > 0 ? sum[c] / n : 0;
          mean[c] = float(mu);
          var[c] = n > 1 ? float(std::max(0.0, (sum2[c] - n * mu * mu) / (n - 1)) / n) : 0.0f;
        }
        mean[3] = 1;
        var[3] = 0;
      }
    }
  };
  const int threads =
      std::max(1, std::min(rect.height(), options.threads > 0 ? options.threads : int(std::thread::hardware_concurrency())));
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  out.samples = samples;
  out.dropped_samples = dropped;
  out.rays_out_of_steps = cut;
  return out;
}

}  // namespace procsdf
