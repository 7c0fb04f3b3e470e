#ifndef PROCSDF_BOUNDS_GLSL
#define PROCSDF_BOUNDS_GLSL
#include "common.glsl"
// Where a ray runs inside the bounds of every object (core/src/bounds.cpp): the tracer marches
// only there. The bounds are a sphere (centre, radius) and an axis-aligned box (centre,
// half-size), each holding every object's surface.

// The part of a ray inside a sphere (t_enter > t_exit when it misses), from t = 0 on.
void ray_sphere_interval(vec3 origin, vec3 direction, vec4 sphere, out float t_enter, out float t_exit) {
    vec3 oc = origin - sphere.xyz;
    float b = dot(oc, direction);
    float c = dot(oc, oc) - sphere.w * sphere.w;
    float discriminant = b * b - c;
    if (discriminant < 0.0) {
        t_enter = INFINITY;
        t_exit = -INFINITY;
        return;
    }
    float root = sqrt(discriminant);
    t_enter = max(0.0, -b - root);
    t_exit = -b + root;
}

// The part of a ray inside both a sphere and a box (t_enter > t_exit when it misses them), from
// t = 0 on. A direction's zero component is taken as a tiny one, so that a ray along a face
// gives no 0 * infinity.
void ray_bounds_interval(vec3 origin, vec3 direction, vec4 sphere, vec4 box_center, vec4 box_half,
                         out float t_enter, out float t_exit) {
    ray_sphere_interval(origin, direction, sphere, t_enter, t_exit);
    vec3 safe = mix(direction, vec3(1e-20), lessThan(abs(direction), vec3(1e-20)));
    vec3 inverse = 1.0 / safe;
    vec3 t0 = (box_center.xyz - box_half.xyz - origin) * inverse;
    vec3 t1 = (box_center.xyz + box_half.xyz - origin) * inverse;
    vec3 near = min(t0, t1);
    vec3 far = max(t0, t1);
    t_enter = max(t_enter, max(near.x, max(near.y, near.z)));
    t_exit = min(t_exit, min(far.x, min(far.y, far.z)));
}

#endif  // PROCSDF_BOUNDS_GLSL
