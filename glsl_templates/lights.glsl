#ifndef PROCSDF_LIGHTS_GLSL
#define PROCSDF_LIGHTS_GLSL
#include "common.glsl"
#include "sampling.glsl"
// Direct sampling of emissive spheres: a uniform direction in the cone the sphere subtends from
// the shading point (pbrt's "sphere light" strategy), pdf = 1 / (2 pi (1 - cos theta_max)).

// 1 - cos(theta_max) without the cancellation of 1 - sqrt(1 - s) for small, distant spheres.
float sphere_cone_one_minus_cos(float sin2) {
    return sin2 / (1.0 + sqrt(max(0.0, 1.0 - sin2)));
}

// Solid-angle density with which the light strategy samples a direction that hits light l from
// p (0 when p is inside it). It is asked only for directions that did hit the light, so it does
// not test the cone: the tracer's hit threshold makes the sphere a hair wider than the analytic
// cone, and a rim hit weighted as if the light strategy could not reach it (weight 1 instead of
// nearly 0) is a firefly.
float sphere_light_pdf(vec3 p, SphereLight l) {
    vec3 to_c = l.center - p;
    float sin2 = l.radius * l.radius / dot(to_c, to_c);
    if (sin2 >= 1.0) {
        return 0.0;
    }
    return 1.0 / (2.0 * PI * sphere_cone_one_minus_cos(sin2));
}

// A direction towards the sphere; `pdf` is 0 when p is inside it. `dist` is the distance to its
// surface along the direction.
vec3 sample_sphere_light(vec3 p, SphereLight l, vec2 u, out float pdf, out float dist) {
    vec3 to_c = l.center - p;
    float d2 = dot(to_c, to_c);
    float sin2 = l.radius * l.radius / d2;
    pdf = 0.0;
    dist = 0.0;
    if (sin2 >= 1.0) {
        return vec3(0.0, 1.0, 0.0);
    }
    float one_minus_cos_max = sphere_cone_one_minus_cos(sin2);
    float one_minus_cos = u.x * one_minus_cos_max;
    float cos_theta = 1.0 - one_minus_cos;
    float sin_theta = sqrt(max(0.0, one_minus_cos * (2.0 - one_minus_cos)));
    float phi = 2.0 * PI * u.y;
    vec3 w = to_c * inversesqrt(d2);
    vec3 t, b;
    orthonormal_basis(w, t, b);
    vec3 dir = normalize(cos_theta * w + sin_theta * (cos(phi) * t + sin(phi) * b));
    // Nearest intersection with the sphere along dir.
    float proj = dot(to_c, dir);
    float h2 = max(0.0, l.radius * l.radius - (d2 - proj * proj));
    dist = proj - sqrt(h2);
    pdf = 1.0 / (2.0 * PI * one_minus_cos_max);
    return dir;
}

float power_heuristic(float a, float b) {
    float a2 = a * a;
    float b2 = b * b;
    return a2 + b2 > 0.0 ? a2 / (a2 + b2) : 0.0;
}

#endif  // PROCSDF_LIGHTS_GLSL
