#include "microfacet.glsl"
// dielectric: glass-like. Exact Fresnel equations for unpolarised light, Snell's law, total
// internal reflection. The integrator says whether the ray travels inside (decided by the sign of
// the field along the ray), which sets the ratio of indices. Reflection or transmission is chosen
// with probability equal to the Fresnel reflectance, so the weight is 1 for reflection and, for
// transmission, color (a tint applied at each crossing) times (n_i / n_t)^2, the change of
// radiance across the boundary (it cancels on a closed path in and out). Roughness > 0 uses the
// GGX visible normals of microfacet.glsl (Walter et al. 2007), with weight G2 / G1. A dielectric
// vertex counts as specular for light sampling: its light is gathered by the sampled paths.

// Fresnel reflectance at cos_i for eta = n_t / n_i; 1 under total internal reflection.
float fresnel_dielectric(float cos_i, float eta) {
    float sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0) {
        return 1.0;
    }
    float cos_t = sqrt(1.0 - sin2_t);
    float rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    float rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    return 0.5 * (rs * rs + rp * rp);
}

ScatterResult dielectric_scatter(vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color, float ior, float roughness) {
    ScatterResult r;
    r.emission = vec3(0.0);
    r.pdf = 0.0;
    r.specular = true;
    r.scattered = true;
    float eta = inside ? 1.0 / ior : ior;  // n_t / n_i
    float alpha = roughness * roughness;
    Frame f = make_frame(normal);
    vec3 lo = to_local(f, wo);
    lo.z = max(lo.z, 1e-6);
    vec3 m = alpha < MIN_ALPHA ? vec3(0.0, 0.0, 1.0) : sample_ggx_visible_normal(lo, alpha, u.xy);
    float cos_om = max(dot(lo, m), 0.0);
    float reflectance = fresnel_dielectric(cos_om, eta);
    vec3 li;
    bool reflected = u.z < reflectance;
    if (reflected) {
        li = reflect(-lo, m);
        r.weight = vec3(1.0);
    } else {
        li = refract(-lo, m, 1.0 / eta);
        r.weight = color / (eta * eta);
    }
    // A microfacet can send the ray to the wrong side of the macro surface: that energy is lost.
    if ((reflected && li.z <= 0.0) || (!reflected && li.z >= 0.0) || li == vec3(0.0)) {
        r.direction = normal;
        r.weight = vec3(0.0);
        r.scattered = false;
        return r;
    }
    if (alpha >= MIN_ALPHA) {
        vec3 lin = vec3(li.xy, abs(li.z));
        r.weight *= ggx_g2(lo, lin, alpha) / ggx_g1(lo, alpha);
    }
    r.direction = normalize(to_world(f, li));
    return r;
}

MaterialEval dielectric_evaluate(vec3 normal, vec3 wo, vec3 wi, bool inside, vec3 color, float ior, float roughness) {
    return MaterialEval(vec3(0.0), 0.0);
}
