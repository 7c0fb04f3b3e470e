#ifndef PROCSDF_INTEGRATOR_GLSL
#define PROCSDF_INTEGRATOR_GLSL
#include "common.glsl"
#include "sampler.glsl"
#include "sampling.glsl"
#include "sky.glsl"
#include "trace.glsl"
// The path tracer: camera rays, then material sampling bounce by bounce up to max_bounces.

// The hit threshold is this fraction of a pixel's footprint at the hit's distance.
const float HIT_FRACTION_OF_PIXEL = 0.25;

struct PathStats {
    uint rays;
    uint steps;
    uint steps_exhausted;
    uint bounces_exhausted;
};

vec3 trace_path(vec3 origin, vec3 direction, PixelSampler ps, float footprint, World world,
                TraceSettings s, inout PathStats stats) {
    vec3 radiance = vec3(0.0);
    vec3 throughput = vec3(1.0);
    bool inside = false;
    for (int bounce = 0;; ++bounce) {
        float side = inside ? -1.0 : 1.0;
        TraceResult tr = sphere_trace(origin, direction, side, footprint, s);
        stats.rays += 1u;
        stats.steps += uint(tr.steps);
        if (!tr.hit) {
            if (tr.steps_exhausted) {
                stats.steps_exhausted += 1u;
            }
            if (!inside) {
                radiance += throughput * sky_radiance(world, direction);
            }
            break;
        }
        vec3 p = origin + tr.t * direction;
        // The field's gradient points out of the object; face it towards the ray's side.
        vec3 n = side * scene_normal(p, tr.epsilon, -side * direction);
        ScatterResult sc = scatter_material(tr.object, n, -direction, inside,
                                            sample_group(ps, uint(bounce) + 1u));
        radiance += throughput * sc.emission;
        if (!sc.scattered) {
            break;
        }
        if (bounce >= s.max_bounces) {
            stats.bounces_exhausted += 1u;
            break;
        }
        throughput *= sc.weight;
        if (throughput == vec3(0.0)) {
            break;
        }
        bool crosses = dot(sc.direction, n) < 0.0;
        if (crosses) {
            inside = !inside;
        }
        // Leave the surface on the side the new ray travels into, far enough that the next
        // march starts beyond its own hit threshold.
        origin = p + (crosses ? -n : n) * (2.0 * tr.epsilon);
        direction = sc.direction;
    }
    return radiance;
}

// One sample of pixel `pixel`: a camera ray through a uniform position in the pixel (box filter),
// with a thin lens when the camera has an aperture.
vec3 render_sample(ivec2 pixel, ivec2 image_size, uint sample_index, Camera cam, World world,
                   TraceSettings s, inout PathStats stats) {
    PixelSampler ps = make_pixel_sampler(pixel, sample_index, s.seed);
    vec4 u = sample_group(ps, 0u);
    float x = 2.0 * (float(pixel.x) + u.x) / float(image_size.x) - 1.0;
    float y = 1.0 - 2.0 * (float(pixel.y) + u.y) / float(image_size.y);
    float aspect = float(image_size.x) / float(image_size.y);
    vec3 direction = normalize(cam.forward + x * cam.tan_half_fov * aspect * cam.right +
                               y * cam.tan_half_fov * cam.up);
    vec3 origin = cam.position;
    if (cam.aperture > 0.0) {
        vec3 focus = origin + direction * (cam.focus_distance / dot(direction, cam.forward));
        vec2 lens = 0.5 * cam.aperture * sample_concentric_disc(u.zw);
        origin += lens.x * cam.right + lens.y * cam.up;
        direction = normalize(focus - origin);
    }
    float footprint = HIT_FRACTION_OF_PIXEL * 2.0 * cam.tan_half_fov / float(image_size.y);
    return trace_path(origin, direction, ps, footprint, world, s, stats);
}

#endif  // PROCSDF_INTEGRATOR_GLSL
