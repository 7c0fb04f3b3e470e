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

// One analytic plane of scene_plane_crossing: the half-space dot(p, plane.xyz) <= plane.w
// (a unit normal, frame-relative), object `object`'s. Keeps the nearest plane where a ray comes
// within the tracer's hit threshold max(min_distance, footprint * t) of it (t_near: so a plane
// met this way has a marched one's silhouette) and where it crosses it (t_surface); only a ray
// moving towards the plane meets it, as the tracer's confirming step has it. `outside` stays
// true while the ray starts outside every plane's half-space.
void meet_plane(vec4 plane, int object, vec3 origin, vec3 direction, float footprint, float min_distance,
                inout float t_near, inout float t_surface, inout int nearest, inout bool outside) {
    float f = dot(origin, plane.xyz) - plane.w;
    float slope = dot(direction, plane.xyz);
    outside = outside && f > 0.0;
    float near = max(0.0, min((f - min_distance) / -slope, f / (footprint - slope)));
    if (slope < 0.0 && near < t_near) {
        t_near = near;
        t_surface = f / -slope;
        nearest = object;
    }
}

#endif  // PROCSDF_BOUNDS_GLSL
