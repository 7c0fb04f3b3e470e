#include "interface.glsl"
#include "sampler.glsl"
#include "sampling.glsl"
#include "sky.glsl"
// The minimal kernel: the bench's floor (docs/PERFORMANCE.md, "The floor"). The scene's own
// field (scene_map), traced the plainest way a path tracer can: a hash for random numbers, a
// camera ray through a uniform point of the pixel, sphere tracing from the ray's origin with
// the step the field gives and the scene's fixed hit threshold, a normal from four evaluations, and
// up to MINIMAL_BOUNCES diffuse bounces of albedo 0.5 to the sky. No bounds, no culling, no
// relaxation, no materials, no lights, no adaptive sampling, no NaN rules: what a hand-written
// tracer of the same field costs, for procsdf's paths per second to be held against.
// It accumulates like the render kernel (rgb sum, a count) so the renderer can run it.

const int MINIMAL_BOUNCES = 4;

float minimal_random(inout uint state) {
    state = hash_u32(state);
    return u32_to_unit_float(state);
}

// Sphere tracing from t = 0: whether the ray met the surface before the scene's max_distance,
// and where. A ray out of steps is taken as a hit where it stopped (a grazing ray, close to the
// surface all along): as the sky, it would light what a surface hides. `steps` counts the steps.
bool minimal_march(vec3 origin, vec3 direction, TraceSettings s, out float t, inout uint steps) {
    t = 0.0;
    for (int i = 0; i < s.max_steps; ++i) {
        float d = scene_map(origin + t * direction).distance;
        steps += 1u;
        if (d < s.min_hit_distance) {
            return true;
        }
        t += d;
        if (t > s.max_distance) {
            return false;
        }
    }
    return true;
}

vec3 minimal_normal(vec3 p, float h) {
    const vec2 k = vec2(1.0, -1.0);
    return normalize(k.xyy * scene_map(p + k.xyy * h).distance + k.yyx * scene_map(p + k.yyx * h).distance +
                     k.yxy * scene_map(p + k.yxy * h).distance + k.xxx * scene_map(p + k.xxx * h).distance);
}

void main() {
    scene_load_params();
    ivec2 pixel;
    if (!invocation_pixel(false, pixel)) {  // always dispatched over its rectangle
        return;
    }
    Camera cam = scene_camera();
    World world = scene_world();
    TraceSettings s = scene_settings();
    ivec2 stored = pixel - push.accumulation_origin;
    vec4 accumulated = imageLoad(accumulation, stored);
    float aspect = float(push.image_size.x) / float(push.image_size.y);
    uint rays = 0u;
    uint steps = 0u;
    for (uint i = 0u; i < push.sample_count; ++i) {
        uint state = hash_combine(hash_combine(hash_combine(hash_u32(s.seed), uint(pixel.x)), uint(pixel.y)),
                                  push.sample_base + i);
        float x = 2.0 * (float(pixel.x) + minimal_random(state)) / float(push.image_size.x) - 1.0;
        float y = 1.0 - 2.0 * (float(pixel.y) + minimal_random(state)) / float(push.image_size.y);
        vec3 direction = normalize(cam.forward + x * cam.tan_half_fov * aspect * cam.right +
                                   y * cam.tan_half_fov * cam.up);
        vec3 origin = cam.position;
        vec3 radiance = vec3(0.0);
        vec3 throughput = vec3(1.0);
        for (int bounce = 0; bounce <= MINIMAL_BOUNCES; ++bounce) {
            float t;
            rays += 1u;
            if (!minimal_march(origin, direction, s, t, steps)) {
                radiance += throughput * sky_radiance(world, direction);
                break;
            }
            vec3 p = origin + t * direction;
            vec3 n = minimal_normal(p, s.min_hit_distance);
            throughput *= 0.5;
            origin = p + n * (4.0 * s.min_hit_distance);
            vec2 u = vec2(minimal_random(state), minimal_random(state));
            direction = sample_cosine_hemisphere(n, u);
        }
        accumulated += vec4(radiance, 1.0);
    }
    imageStore(accumulation, stored, accumulated);
    uint subgroup_rays = subgroupAdd(rays);
    uint subgroup_steps = subgroupAdd(steps);
    if (subgroupElect()) {
        atomicAdd(stats.counters[COUNTER_RAYS], subgroup_rays);
        atomicAdd(stats.counters[COUNTER_STEPS], subgroup_steps);
    }
}
