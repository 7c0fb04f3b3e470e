#ifndef PROCSDF_INTEGRATOR_GLSL
#define PROCSDF_INTEGRATOR_GLSL
#include "common.glsl"
#include "lights.glsl"
#include "sampler.glsl"
#include "sampling.glsl"
#include "sky.glsl"
#include "trace.glsl"
// The path tracer. From the camera, each vertex samples its material; at non-specular vertices
// it also samples one emissive sphere directly (next-event estimation), and the two strategies
// are combined by multiple importance sampling with the power heuristic. Russian roulette from
// the fourth bounce on ends paths with probability 1 - q and divides survivors by q, so the
// estimate stays unbiased. Random numbers: group 0 the pixel and lens, then per bounce k group
// 1 + 2k for the material and group 2 + 2k for the light and the roulette.

const int ROULETTE_FROM_BOUNCE = 3;

const uint VIEW_BEAUTY = 0u;
const uint VIEW_NORMALS = 1u;
const uint VIEW_DEPTH = 2u;
const uint VIEW_STEPS = 3u;
const uint VIEW_ALBEDO = 4u;

struct PathStats {
    uint rays;
    uint steps;
    uint steps_exhausted;
    uint bounces_exhausted;
    uint evaluations;  // of the whole field: marching, normals (4 each), inside checks
};

// The debug views: what the first hit of the camera ray looks like.
vec3 debug_view(uint view, TraceResult tr, vec3 normal, TraceSettings s) {
    if (view == VIEW_STEPS) {
        float x = float(tr.steps) / float(s.max_steps);
        return vec3(x, x * x, tr.steps_exhausted ? 1.0 : 0.0);
    }
    if (!tr.hit) {
        return vec3(0.0);
    }
    if (view == VIEW_NORMALS) {
        return 0.5 * normal + 0.5;
    }
    if (view == VIEW_DEPTH) {
        return vec3(1.0 - clamp(tr.t / s.max_distance, 0.0, 1.0));
    }
    return material_albedo(tr.object);
}

// One path from the camera: an iteration per segment. A vertex that samples a light traces the
// shadow ray towards it in the same iteration, from a second call of the tracer (without a
// normal). It used to be an iteration of its own, from the one call: on lavapipe every iteration
// runs the loop's whole body, masked, so each shadow ray cost all of the shading code again
// (docs/PERFORMANCE.md, "An `if` never jumps").
vec3 trace_path(vec3 origin, vec3 direction, PixelSampler ps, float footprint, World world,
                TraceSettings s, uint view, inout PathStats stats) {
    vec3 radiance = vec3(0.0);
    vec3 throughput = vec3(1.0);
    // The previous vertex, for weighting light that a sampled direction finds by MIS.
    bool previous_specular = true;
    float previous_pdf = 0.0;
    vec3 previous_position = origin;
    int light_count = scene_light_count();
    int bounce = 0;
    for (;;) {
        TraceResult tr = sphere_trace(origin, direction, footprint, s.max_distance, s, true);
        stats.rays += 1u;
        stats.steps += uint(tr.steps);
        stats.evaluations += uint(tr.evaluations);
        bool inside = tr.side < 0.0;
        // A ray out of steps counts whether or not the tracer took it as a hit (see sphere_trace).
        if (tr.steps_exhausted) {
            stats.steps_exhausted += 1u;
            if (view == VIEW_BEAUTY && s.debug_steps_color.w > 0.0) {
                return s.debug_steps_color.rgb;
            }
        }
        if (!tr.hit) {
            if (view != VIEW_BEAUTY) {
                return debug_view(view, tr, vec3(0.0), s);
            }
            if (!tr.steps_exhausted && s.debug_distance_color.w > 0.0) {
                return s.debug_distance_color.rgb;
            }
            if (!inside) {
                radiance += throughput * sky_radiance(world, direction);
            }
            break;
        }
        vec3 p = origin + tr.t * direction;
        // The field's gradient points out of the object; face it towards the ray's side.
        vec3 n = tr.side * normal_from_gradient(tr.gradient, -tr.side * direction);
        stats.evaluations += 4u;
        if (view != VIEW_BEAUTY) {
            return debug_view(view, tr, tr.side * n, s);
        }
        vec3 wo = -direction;
        ScatterResult sc = scatter_material(tr.object, p, n, wo, inside,
                                            sample_group(ps, 1u + 2u * uint(bounce)));
        if (sc.emission != vec3(0.0)) {
            float weight = 1.0;
            int light = light_of_object(tr.object);
            if (s.next_event_estimation && light >= 0 && !previous_specular) {
                float light_pdf = sphere_light_pdf(previous_position, scene_light(light)) / float(light_count);
                weight = power_heuristic(previous_pdf, light_pdf);
            }
            radiance += throughput * sc.emission * weight;
        }
        if (!sc.scattered) {
            break;
        }
        if (bounce >= s.max_bounces) {
            stats.bounces_exhausted += 1u;
            if (s.debug_bounces_color.w > 0.0) {
                return s.debug_bounces_color.rgb;
            }
            break;
        }
        vec4 u_light = sample_group(ps, 2u + 2u * uint(bounce));
        vec3 leave = p + n * (2.0 * tr.epsilon);
        if (s.next_event_estimation && !sc.specular && light_count > 0) {
            int pick = min(int(u_light.z * float(light_count)), light_count - 1);
            SphereLight l = scene_light(pick);
            float light_pdf, dist;
            vec3 wi = sample_sphere_light(leave, l, u_light.xy, light_pdf, dist);
            if (light_pdf > 0.0 && dot(wi, n) > 0.0) {
                MaterialEval e = evaluate_material(tr.object, p, n, wo, wi, inside);
                if (e.f_cos != vec3(0.0)) {
                    light_pdf /= float(light_count);
                    vec3 shadow_radiance = throughput * e.f_cos * l.radiance *
                                           (power_heuristic(light_pdf, e.pdf) / light_pdf);
                    TraceResult shadow = sphere_trace(leave, wi, footprint, dist + l.radius, s, false);
                    stats.rays += 1u;
                    stats.steps += uint(shadow.steps);
                    stats.evaluations += uint(shadow.evaluations);
                    if (shadow.hit && shadow.object == l.object) {
                        radiance += shadow_radiance;
                    }
                }
            }
        }
        throughput *= sc.weight;
        if (throughput != vec3(0.0) && s.russian_roulette && bounce >= ROULETTE_FROM_BOUNCE) {
            float q = min(0.95, max(throughput.r, max(throughput.g, throughput.b)));
            if (u_light.w >= q) {
                throughput = vec3(0.0);
            } else {
                throughput /= q;
            }
        }
        bool crosses = dot(sc.direction, n) < 0.0;
        previous_specular = sc.specular;
        previous_pdf = sc.pdf;
        // Leave the surface on the side the new ray travels into, far enough that the next
        // march starts beyond its own hit threshold. Which side that is, the next trace reads
        // from the sign of the field where it starts.
        origin = crosses ? p - n * (2.0 * tr.epsilon) : leave;
        direction = sc.direction;
        previous_position = origin;
        ++bounce;
        if (throughput == vec3(0.0)) {
            break;  // the path ends here
        }
    }
    return radiance;
}

// How the footprint threshold shrinks as a pixel's samples accumulate: it halves with every
// sample, sample k's being 2^-k of the first's, down to the fixed threshold (s.min_hit_distance)
// within about twenty samples. The threshold's bias (silhouettes widened by up to a tenth of a
// pixel, a fractal's finer detail left out) is then the mean of the samples' biases, which falls
// as 1/n where the noise falls as 1/sqrt(n): below the noise at every count, where a threshold of
// a fixed part of the footprint leaves a floor under it. The first samples, a preview's, keep the
// footprint's speed. A slower decay, 1/sqrt(1 + k), took the floor away on smooth scenes but not
// on the Mandelbulb, whose detail keeps appearing as the threshold shrinks (docs/RENDERING.md,
// "Sphere tracing").
float footprint_decay(uint sample_index) {
    return exp2(-float(min(sample_index, 64u)));
}

// A camera ray through a uniform position in pixel `pixel` (box filter), from a thin lens when
// the camera has an aperture, with the sampler of its sample and the footprint of a pixel at
// unit distance.
struct CameraRay {
    vec3 origin;
    vec3 direction;
    float footprint;
    PixelSampler ps;
};

CameraRay camera_ray(ivec2 pixel, ivec2 image_size, uint sample_index, Camera cam, uint seed) {
    CameraRay r;
    r.ps = make_pixel_sampler(pixel, sample_index, seed);
    vec4 u = sample_group(r.ps, 0u);
    float x = 2.0 * (float(pixel.x) + u.x) / float(image_size.x) - 1.0;
    float y = 1.0 - 2.0 * (float(pixel.y) + u.y) / float(image_size.y);
    float aspect = float(image_size.x) / float(image_size.y);
    r.direction = normalize(cam.forward + x * cam.tan_half_fov * aspect * cam.right +
                            y * cam.tan_half_fov * cam.up);
    r.origin = cam.position;
    if (cam.aperture > 0.0) {
        vec3 focus = r.origin + r.direction * (cam.focus_distance / dot(r.direction, cam.forward));
        vec2 lens = 0.5 * cam.aperture * sample_concentric_disc(u.zw);
        r.origin += lens.x * cam.right + lens.y * cam.up;
        r.direction = normalize(focus - r.origin);
    }
    r.footprint = HIT_FRACTION_OF_PIXEL * 2.0 * cam.tan_half_fov / float(image_size.y);
    return r;
}

// One sample of pixel `pixel`: a path from its camera ray.
vec3 render_sample(ivec2 pixel, ivec2 image_size, uint sample_index, uint view, Camera cam,
                   World world, TraceSettings s, inout PathStats stats) {
    CameraRay r = camera_ray(pixel, image_size, sample_index, cam, s.seed);
    s.footprint_scale *= footprint_decay(sample_index);
    return trace_path(r.origin, r.direction, r.ps, r.footprint, world, s, view, stats);
}

// One sample of pixel `pixel` in the sky pass, where its camera ray meets nothing (else false):
// the value render_sample gives it, the sky's (see trace_path), from none of the path tracer's
// code. Only for the beauty view without the debug colours, which are not the sky's.
bool sky_sample(ivec2 pixel, ivec2 image_size, uint sample_index, Camera cam, World world, TraceSettings s,
                out vec3 value) {
    value = vec3(0.0);
    CameraRay r = camera_ray(pixel, image_size, sample_index, cam, s.seed);
    s.footprint_scale *= footprint_decay(sample_index);
    if (!ray_meets_nothing(r.origin, r.direction, r.footprint, s.max_distance, s)) {
        return false;
    }
    vec3 radiance = vec3(0.0);
    vec3 throughput = vec3(1.0);
    radiance += throughput * sky_radiance(world, r.direction);
    value = radiance;
    return true;
}

#endif  // PROCSDF_INTEGRATOR_GLSL
