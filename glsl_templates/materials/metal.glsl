#include "microfacet.glsl"
// metal: a conductor with Schlick's Fresnel (F0 = color). At roughness 0 it is a perfect mirror
// with weight F. Above, a GGX microfacet BRDF (alpha = roughness^2) sampled by visible normals,
// whose weight F G2 / G1 is never above 1: it never creates energy (single scattering, so very
// rough metal loses a little energy it would regain by multiple scattering between microfacets).
vec3 schlick_fresnel(vec3 f0, float cos_theta) {
    float m = clamp(1.0 - cos_theta, 0.0, 1.0);
    float m2 = m * m;
    return f0 + (1.0 - f0) * (m2 * m2 * m);
}

ScatterResult metal_scatter(vec3 normal, vec3 wo, bool inside, vec4 u, vec3 color, float roughness) {
    ScatterResult r;
    r.emission = vec3(0.0);
    float alpha = roughness * roughness;
    float cos_o = dot(wo, normal);
    if (alpha < MIN_ALPHA) {
        r.direction = reflect(-wo, normal);
        r.weight = schlick_fresnel(color, abs(cos_o));
        r.pdf = 0.0;
        r.scattered = true;
        r.specular = true;
        return r;
    }
    Frame f = make_frame(normal);
    vec3 lo = to_local(f, wo);
    lo.z = max(lo.z, 1e-6);
    vec3 m = sample_ggx_visible_normal(lo, alpha, u.xy);
    vec3 li = reflect(-lo, m);
    r.specular = false;
    if (li.z <= 0.0) {
        r.direction = normal;
        r.weight = vec3(0.0);
        r.pdf = 0.0;
        r.scattered = false;
        return r;
    }
    r.direction = to_world(f, li);
    r.weight = schlick_fresnel(color, dot(lo, m)) * (ggx_g2(lo, li, alpha) / ggx_g1(lo, alpha));
    r.pdf = ggx_visible_normal_pdf(lo, m, alpha) / (4.0 * dot(lo, m));
    r.scattered = true;
    return r;
}

MaterialEval metal_evaluate(vec3 normal, vec3 wo, vec3 wi, bool inside, vec3 color, float roughness) {
    float alpha = roughness * roughness;
    Frame f = make_frame(normal);
    vec3 lo = to_local(f, wo);
    vec3 li = to_local(f, wi);
    if (alpha < MIN_ALPHA || lo.z <= 0.0 || li.z <= 0.0) {
        return MaterialEval(vec3(0.0), 0.0);
    }
    vec3 m = normalize(lo + li);
    float d = ggx_d(m, alpha);
    vec3 fr = schlick_fresnel(color, dot(lo, m));
    // f cos = D G2 F / (4 cos_o); pdf = D_wo(m) / (4 wo.m)
    vec3 f_cos = fr * (d * ggx_g2(lo, li, alpha) / (4.0 * lo.z));
    float pdf = ggx_visible_normal_pdf(lo, m, alpha) / (4.0 * dot(lo, m));
    return MaterialEval(f_cos, pdf);
}
