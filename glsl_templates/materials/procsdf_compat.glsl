#ifndef PROCSDF_MATERIALS_PROCSDF_COMPAT_GLSL
#define PROCSDF_MATERIALS_PROCSDF_COMPAT_GLSL
#include "common.glsl"
#include "sampler.glsl"
// ProcSDF's material helpers, so that custom materials written for ProcSDF compile unchanged:
// the scatter_info struct, random_in_unit_sphere, random_in_hemisphere, random_val and random().
// ProcSDF drew its random numbers from a hash of the hit position (so neighbouring samples were
// correlated); here every helper draws from our sampler instead: the first four numbers of a
// scatter are the sampler's own (stratified) u, later ones come from a hash chain seeded by u.
// The arguments ProcSDF's helpers took as "seeds" are accepted and ignored. GLSL's built-in
// reflect() is ProcSDF's reflect().

struct scatter_info {
    vec3 scattered_ray;  // where the ray goes: a point it aims at, or a direction (see the row)
    bool is_scattered;   // false: the path ends (black)
    vec3 attenuation;    // the throughput factor of this bounce
};

vec2 random_val;  // ProcSDF's per-sample random pair; set from the sampler before each scatter
vec4 procsdf_random_u;
uint procsdf_random_count;
uint procsdf_random_state;

void procsdf_begin_scatter(vec4 u) {
    procsdf_random_u = u;
    procsdf_random_count = 0u;
    procsdf_random_state = hash_combine(hash_u32(floatBitsToUint(u.x)), floatBitsToUint(u.w));
    random_val = u.zw;
}

float procsdf_next_random() {
    if (procsdf_random_count < 4u) {
        return procsdf_random_u[procsdf_random_count++];
    }
    procsdf_random_state = hash_u32(procsdf_random_state + 0x9e3779b9u);
    return u32_to_unit_float(procsdf_random_state);
}

float random(float seed) { return procsdf_next_random(); }
float random(vec2 seed) { return procsdf_next_random(); }
float random(vec3 seed) { return procsdf_next_random(); }
float random(vec4 seed) { return procsdf_next_random(); }

// A uniform point in the unit ball (ProcSDF's filled a cube).
vec3 random_in_unit_sphere(vec2 seed) {
    float z = 1.0 - 2.0 * procsdf_next_random();
    float phi = 2.0 * PI * procsdf_next_random();
    float r = pow(procsdf_next_random(), 1.0 / 3.0);
    float s = sqrt(max(0.0, 1.0 - z * z));
    return r * vec3(s * cos(phi), s * sin(phi), z);
}

// A uniform point in the half of the unit ball on the normal's side.
vec3 random_in_hemisphere(vec3 normal, vec3 seed) {
    vec3 v = random_in_unit_sphere(seed.xy);
    return dot(v, normal) > 0.0 ? v : -v;
}

// scatter_info -> ScatterResult. The direction ProcSDF meant: scattered_ray minus the position
// when it is a target point, else scattered_ray itself. The bounce is a sampled direction with a
// weight and no density, so it counts as specular (no light sampling at this vertex).
ScatterResult procsdf_scatter_result(scatter_info info, vec3 position, vec3 normal, bool is_target) {
    ScatterResult r;
    r.emission = vec3(0.0);
    vec3 d = is_target ? info.scattered_ray - position : info.scattered_ray;
    float len = length(d);
    r.scattered = info.is_scattered && len > 0.0 && !isnan(len) && !isinf(len) &&
                  !any(isnan(info.attenuation)) && !any(isinf(info.attenuation));
    r.direction = r.scattered ? d / len : normal;
    r.weight = r.scattered ? max(info.attenuation, vec3(0.0)) : vec3(0.0);
    r.pdf = 0.0;
    r.specular = true;
    return r;
}

#endif  // PROCSDF_MATERIALS_PROCSDF_COMPAT_GLSL
