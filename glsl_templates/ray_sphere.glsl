#ifndef PROCSDF_RAY_SPHERE_GLSL
#define PROCSDF_RAY_SPHERE_GLSL
#include "common.glsl"
// Where a ray runs inside the sphere holding every object: the tracer marches only there.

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

#endif  // PROCSDF_RAY_SPHERE_GLSL
