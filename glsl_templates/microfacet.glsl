#ifndef PROCSDF_MICROFACET_GLSL
#define PROCSDF_MICROFACET_GLSL
#include "common.glsl"
#include "sampling.glsl"
// The GGX (Trowbridge-Reitz) microfacet distribution with height-correlated Smith masking, and
// Heitz's sampling of the visible normals (JCGT 2018). Vectors are in the local frame of the
// shading normal (z up). alpha = roughness^2.

// Below this alpha a surface is treated as perfectly smooth (a delta distribution).
const float MIN_ALPHA = 1e-3;

float ggx_d(vec3 m, float alpha) {
    float a2 = alpha * alpha;
    float c2 = m.z * m.z;
    float t = c2 * (a2 - 1.0) + 1.0;
    return a2 / (PI * t * t);
}

float ggx_lambda(vec3 w, float alpha) {
    float c2 = w.z * w.z;
    if (c2 <= 0.0) {
        return 1e30;
    }
    float tan2 = max(0.0, 1.0 - c2) / c2;
    return 0.5 * (sqrt(1.0 + alpha * alpha * tan2) - 1.0);
}

float ggx_g1(vec3 w, float alpha) {
    return 1.0 / (1.0 + ggx_lambda(w, alpha));
}

float ggx_g2(vec3 wo, vec3 wi, float alpha) {
    return 1.0 / (1.0 + ggx_lambda(wo, alpha) + ggx_lambda(wi, alpha));
}

// A microfacet normal seen from wo (wo.z > 0), with density D_wo(m) = G1(wo) max(0, wo.m) D(m) / wo.z.
vec3 sample_ggx_visible_normal(vec3 wo, float alpha, vec2 u) {
    vec3 vh = normalize(vec3(alpha * wo.x, alpha * wo.y, wo.z));
    float lensq = vh.x * vh.x + vh.y * vh.y;
    vec3 t1 = lensq > 0.0 ? vec3(-vh.y, vh.x, 0.0) * inversesqrt(lensq) : vec3(1.0, 0.0, 0.0);
    vec3 t2 = cross(vh, t1);
    float r = sqrt(u.x);
    float phi = 2.0 * PI * u.y;
    float p1 = r * cos(phi);
    float p2 = r * sin(phi);
    float s = 0.5 * (1.0 + vh.z);
    p2 = (1.0 - s) * sqrt(max(0.0, 1.0 - p1 * p1)) + s * p2;
    vec3 nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
    return normalize(vec3(alpha * nh.x, alpha * nh.y, max(1e-6, nh.z)));
}

float ggx_visible_normal_pdf(vec3 wo, vec3 m, float alpha) {
    return ggx_g1(wo, alpha) * max(0.0, dot(wo, m)) * ggx_d(m, alpha) / wo.z;
}

// World <-> local frame of a unit normal.
struct Frame {
    vec3 t;
    vec3 b;
    vec3 n;
};

Frame make_frame(vec3 n) {
    Frame f;
    f.n = n;
    orthonormal_basis(n, f.t, f.b);
    return f;
}

vec3 to_local(Frame f, vec3 v) {
    return vec3(dot(v, f.t), dot(v, f.b), dot(v, f.n));
}

vec3 to_world(Frame f, vec3 v) {
    return v.x * f.t + v.y * f.b + v.z * f.n;
}

#endif  // PROCSDF_MICROFACET_GLSL
