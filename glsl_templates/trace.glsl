#ifndef PROCSDF_TRACE_GLSL
#define PROCSDF_TRACE_GLSL
#include "common.glsl"
// The sphere tracer and the surface normal.

struct TraceResult {
    bool hit;
    bool steps_exhausted;
    float t;         // distance along the ray to the hit (or where the march stopped)
    float epsilon;   // the hit threshold at t
    int object;
    int steps;
};

// Marches origin + t * direction through the field. `side` is +1 for a ray outside all objects
// and -1 for a ray travelling inside one, so the tracer always steps on a positive distance.
// The hit threshold grows with t by the pixel's footprint (cone width per unit distance).
TraceResult sphere_trace(vec3 origin, vec3 direction, float side, float footprint, TraceSettings s) {
    TraceResult r;
    r.hit = false;
    r.steps_exhausted = true;
    r.object = -1;
    r.steps = 0;
    float t = 0.0;
    for (int i = 0; i < s.max_steps; ++i) {
        SceneHit h = scene_map(origin + t * direction);
        float d = side * h.distance;
        float eps = max(s.min_hit_distance, t * footprint);
        r.steps = i + 1;
        if (d < eps) {
            // Within the threshold but moving away from the surface: a grazing ray that passed
            // its closest point between two steps. The true ray misses there; taking it as a hit
            // would shade the far side of a silhouette, where a reflection points into the
            // object (and a mirror then traps the path inside). Step on past it.
            if (d > 0.0 && side * scene_map(origin + (t + 0.5 * eps) * direction).distance > d) {
                t += max(d, 0.5 * eps);
                continue;
            }
            r.hit = true;
            r.steps_exhausted = false;
            r.object = h.object;
            r.epsilon = eps;
            break;
        }
        t += d;
        if (t > s.max_distance) {
            r.steps_exhausted = false;
            break;
        }
    }
    r.t = t;
    r.epsilon = max(s.min_hit_distance, t * footprint);
    return r;
}

// The field's gradient from four evaluations on a tetrahedron of radius h. A zero gradient (the
// centre of a sphere, a crease) gives `fallback` instead of a NaN.
vec3 scene_normal(vec3 p, float h, vec3 fallback) {
    const vec2 k = vec2(1.0, -1.0);
    vec3 n = k.xyy * scene_map(p + k.xyy * h).distance + k.yyx * scene_map(p + k.yyx * h).distance +
             k.yxy * scene_map(p + k.yxy * h).distance + k.xxx * scene_map(p + k.xxx * h).distance;
    float len = length(n);
    return len > 0.0 && !isnan(len) && !isinf(len) ? n / len : fallback;
}

#endif  // PROCSDF_TRACE_GLSL
