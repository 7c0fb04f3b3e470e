#ifndef PROCSDF_TRACE_GLSL
#define PROCSDF_TRACE_GLSL
#include "common.glsl"
// The sphere tracer and the surface normal. lavapipe (like every Vulkan driver through NIR)
// inlines every call, so each place that calls the field is one more copy of the whole scene's
// code for LLVM to compile: the tracer calls it from one place in its loop, which also takes the
// normal's evaluations, and the integrator calls the tracer from one place.

struct TraceResult {
    bool hit;
    bool steps_exhausted;
    float side;      // +1: the ray started outside every object; -1: inside one (the field's sign)
    float t;         // distance along the ray to the hit (or where the march stopped)
    float epsilon;   // the hit threshold at t
    int object;
    int steps;
    int evaluations;  // of the field by the march (the normal's four are not counted)
    vec3 gradient;    // at a hit, with want_normal: the field's gradient (see sphere_trace)
};

// Marches origin + t * direction through the field, up to max_distance. Which side of the
// surface the ray travels on is the sign of the field where it starts; the tracer steps on the
// distance times that sign. The hit threshold grows with t by `footprint` (the pixel's cone
// width per unit distance), and is never below s.min_hit_distance.
//
// Steps are over-relaxed (Keinert et al. 2015, "Enhanced Sphere Tracing"): the ray moves
// s.relaxation times the distance. That is safe while the empty spheres around the last two
// points overlap; when they do not (the step may have passed through a surface), the march goes
// back to the plain step from the previous point and stays plain from there. A grazing ray along
// a plane, where plain steps shrink geometrically, takes about 1/relaxation as many steps.
//
// A step that lands within the threshold is confirmed by one more evaluation half a threshold
// further: if the distance has grown, the ray is moving away from the surface (a grazing ray that
// passed its closest point between two steps). The true ray misses there, and taking it as a hit
// would shade the far side of a silhouette, where a reflection points into the object and a
// mirror then traps the path inside; so the march goes on.
//
// A ray that runs out of steps is creeping along a surface (grazing rays do). If it was still
// closing in on it and the closest it came is within EXHAUSTED_HIT_PIXELS of the pixel's
// footprint, it counts as a hit at that point rather than a gap; a ray moving away (just above
// a horizon) stays a miss. steps_exhausted is set either way so the statistics report it.
//
// `footprint` is the hit threshold per unit distance: HIT_FRACTION_OF_PIXEL of the pixel's cone.
// The threshold widens silhouettes by about that fraction of a pixel. s.footprint_scale 0 keeps
// the threshold at s.min_hit_distance at every distance (the classic fixed threshold, for the
// bench); the out-of-steps rule still measures closeness against the pixel's cone.
const float HIT_FRACTION_OF_PIXEL = 0.1;
const float EXHAUSTED_HIT_PIXELS = 2.0;

// The threshold is never below what a float position resolves: HIT_RESOLUTION of the point's
// largest coordinate (bounded by the origin's largest plus t), 8 of the 2^-23 ulps a coordinate
// has. Below it the steps stop moving the point (a step under half an ulp of t is lost), the ray
// runs out of steps short of the surface and may count as a miss: light leaks through walls.
// A fixed threshold set relative to the camera's distance to its target (s.min_hit_distance)
// falls below it in a scene large for that distance: ProcSDF's TajMahal, 500 units across, has
// its camera aimed a unit ahead, a threshold of 1e-5, and a ulp of 6e-5 at the building.
const float HIT_RESOLUTION = 1.0 / 1048576.0;

// The hit threshold at distance t along a ray whose origin's largest coordinate is origin_scale.
float hit_threshold(float t, float origin_scale, float hit_footprint, TraceSettings s) {
    return max(max(s.min_hit_distance, t * hit_footprint), (origin_scale + t) * HIT_RESOLUTION);
}

// The corners (1,-1,-1), (-1,-1,1), (-1,1,-1), (1,1,1) of a tetrahedron, k = 0..3.
vec3 tetrahedron_corner(int k) {
    return vec3(((k + 1) & 2) != 0 ? -1.0 : 1.0, (k & 2) != 0 ? 1.0 : -1.0, (k & 1) != 0 ? 1.0 : -1.0);
}

// The march's result once it has stopped: whether and where it hit, from how it stopped
// (`passed_end`: beyond max_distance; else a hit, or out of steps when r.hit is false).
void finish_march(inout TraceResult r, inout float t, bool passed_end, float ray_end, float t_plane,
                  float plane_surface, int plane_object, bool approaching, float closest_ratio, float closest_t,
                  float closest_d, int closest_object, float hit_footprint, float origin_scale, TraceSettings s) {
    if (r.hit || passed_end) {
        r.steps_exhausted = false;
    }
    if (!r.hit && passed_end && t_plane <= ray_end) {
        // Nothing marched is nearer than the plane.
        r.hit = true;
        r.object = plane_object;
        t = min(plane_surface, ray_end);
    }
    r.epsilon = hit_threshold(t, origin_scale, hit_footprint, s);
    if (r.steps_exhausted && approaching &&
        closest_ratio <= EXHAUSTED_HIT_PIXELS / HIT_FRACTION_OF_PIXEL) {
        r.hit = true;
        r.object = closest_object;
        t = closest_t;
        // Offsets from this point must clear the distance still left to the surface.
        r.epsilon = max(hit_threshold(t, origin_scale, hit_footprint, s), closest_d);
    }
    r.t = t;
}

// Where a ray may meet the scene, from its bounds and its planes alone: sphere_trace marches
// only within [t_enter, min(t_exit, t_plane)], and a plane counts as hit where the ray comes
// within the threshold of it (t_plane), which decides its silhouette, the hit being where the
// ray crosses it (plane_surface). A ray that starts inside a plane's half-space marches the
// planes too (march_planes), along its whole length; so does one that starts inside an object
// (found at the first step), whose way out is the union's and may lie beyond a plane.
struct RayWindow {
    float t_enter;
    float t_exit;
    float t_plane;
    float plane_surface;
    int plane_object;
    bool march_planes;
};

RayWindow ray_window(vec3 origin, vec3 direction, float hit_footprint, TraceSettings s) {
    RayWindow w;
    scene_ray_interval(origin, direction, w.t_enter, w.t_exit);
    w.march_planes = !scene_plane_crossing(origin, direction, hit_footprint, s.min_hit_distance, w.t_plane,
                                           w.plane_surface, w.plane_object);
    if (w.march_planes) {
        w.t_enter = 0.0;
        w.t_exit = INFINITY;
        w.t_plane = INFINITY;
    }
    return w;
}

// Whether sphere_trace(origin, direction, footprint, max_distance, s, ...) returns a miss
// without evaluating the field: the ray meets neither the bounds nor a plane. Its result is
// then no hit, not out of steps, on the outside (side 1), after no step. The sky pass's test;
// the same expressions as sphere_trace's, so the two cannot disagree.
bool ray_meets_nothing(vec3 origin, vec3 direction, float footprint, float max_distance, TraceSettings s) {
    RayWindow w = ray_window(origin, direction, footprint * s.footprint_scale, s);
    bool marching = w.t_enter <= min(max_distance, min(w.t_exit, w.t_plane));
    return !marching && !(w.t_plane <= max_distance);
}

// With `want_normal`, a hit's normal is measured by the same loop once the march has stopped:
// the gradient of scene_normal_object's field (the hit object's alone with culling, else the
// whole scene's) from four evaluations on a tetrahedron of radius r.epsilon, in r.gradient.
// lavapipe inlines every call, so each place that calls the field is one more copy of the
// scene's code for LLVM to compile; this loop is the only one. A separate normal, a switch over
// the objects, took about half of a scene's first dispatch (docs/PERFORMANCE.md).
TraceResult sphere_trace(vec3 origin, vec3 direction, float footprint, float max_distance, TraceSettings s,
                         bool want_normal) {
    TraceResult r;
    r.hit = false;
    r.steps_exhausted = true;
    r.side = 1.0;
    r.object = -1;
    r.steps = 0;
    r.evaluations = 0;
    r.gradient = vec3(0.0);
    float hit_footprint = footprint * s.footprint_scale;
    float origin_scale = max(abs(origin.x), max(abs(origin.y), abs(origin.z)));
    // March only where the scene's bounds say a hit is possible, and only up to the first plane
    // the ray crosses (see RayWindow).
    float ray_end = max_distance;
    RayWindow w = ray_window(origin, direction, hit_footprint, s);
    float t_enter = w.t_enter, t_exit = w.t_exit, t_plane = w.t_plane, plane_surface = w.plane_surface;
    int plane_object = w.plane_object;
    bool march_planes = w.march_planes;
    max_distance = min(ray_end, min(t_exit, t_plane));
    float t = t_enter;
    // Nothing to march: the ray meets the plane first, or nothing.
    bool marching = t_enter <= max_distance;
    bool stopped = !marching;  // the march has stopped and finish_march has not run yet
    bool passed_end = !marching;
    if (!marching) {
        t = max_distance;
    }
    // The objects the ray can meet (with a hierarchy, see scene_ray_window) are listed up to
    // window_end; the march gathers them where it starts and again wherever it reaches the end
    // of the list, and no step passes that end. Bounds are grown by what may still count as a
    // hit: the threshold and, for a ray out of steps, EXHAUSTED_HIT_PIXELS of the pixel's cone.
    float window_end = -INFINITY;
    float margin_slope = max(max(hit_footprint, HIT_RESOLUTION), footprint * (EXHAUSTED_HIT_PIXELS / HIT_FRACTION_OF_PIXEL));
    float margin_min = max(s.min_hit_distance * (EXHAUSTED_HIT_PIXELS / HIT_FRACTION_OF_PIXEL),
                           origin_scale * HIT_RESOLUTION);
    float omega = max(1.0, s.relaxation);
    bool relaxed = false;     // the last step was over-relaxed and is not yet known to be safe
    float previous_d = INFINITY;  // the distance at the point the last step started from
    bool approaching = false;     // the distance fell over the last step
    float step = 0.0;         // the last step's length
    bool confirming = false;
    float candidate_t = 0.0;
    float candidate_d = 0.0;
    int candidate_object = -1;
    // The point closest to a surface relative to the pixel's cone, for a ray out of steps.
    float closest_ratio = INFINITY, closest_t = 0.0, closest_d = 0.0;
    int closest_object = -1;
    // The normal's evaluations, after the march: the corner next, the hit point, whose field.
    int corner = 0;
    vec3 at = vec3(0.0);
    int normal_object = -1;
    // At most max_steps evaluations of the march, then four of the normal.
    for (int i = 0; i < s.max_steps + 5; ++i) {
        if (marching && i >= s.max_steps) {
            marching = false;  // out of steps
            stopped = true;
        }
        if (stopped) {
            stopped = false;
            finish_march(r, t, passed_end, ray_end, t_plane, plane_surface, plane_object, approaching, closest_ratio,
                         closest_t, closest_d, closest_object, hit_footprint, origin_scale, s);
            if (!r.hit || !want_normal) {
                break;
            }
            at = origin + r.t * direction;
            normal_object = scene_normal_object(r.object);
        }
        if (marching && t >= window_end) {
            window_end = scene_ray_window(origin, direction, t, max_distance, margin_min, margin_slope);
        }
        vec3 e = tetrahedron_corner(corner);
        SceneHit h = scene_field(marching ? origin + t * direction : at + e * r.epsilon, march_planes || !marching,
                                 marching ? -1 : normal_object);
        if (!marching) {
            r.gradient += e * h.distance;
            corner += 1;
            if (corner == 4) {
                break;
            }
            continue;
        }
        r.steps = i + 1;
        r.evaluations += 1;
        if (i == 0) {
            r.side = h.distance < 0.0 ? -1.0 : 1.0;
            if (r.side < 0.0 && !march_planes) {
                // Inside an object and outside every plane: this distance is the whole
                // field's, and from here on the planes are marched as well.
                march_planes = true;
                t_plane = INFINITY;
                max_distance = ray_end;
            }
        }
        float d = r.side * h.distance;
        if (relaxed) {
            relaxed = false;
            if (previous_d + d < step) {
                t += previous_d - step;
                step = previous_d;
                omega = 1.0;
                continue;
            }
        }
        if (confirming) {
            confirming = false;
            if (d <= candidate_d) {
                r.hit = true;
                r.object = candidate_object;
                t = candidate_t;
                marching = false;
                stopped = true;
                continue;
            }
        }
        float eps = hit_threshold(t, origin_scale, hit_footprint, s);
        if (d < eps) {
            if (d <= 0.0) {
                r.hit = true;
                r.object = h.object;
                marching = false;
                stopped = true;
                continue;
            }
            confirming = true;
            candidate_t = t;
            candidate_d = d;
            candidate_object = h.object;
            t += 0.5 * eps;
            continue;
        }
        float cone = max(s.min_hit_distance, t * footprint);
        if (d < closest_ratio * cone) {
            closest_ratio = d / cone;
            closest_t = t;
            closest_d = d;
            closest_object = h.object;
        }
        approaching = d < previous_d;
        previous_d = d;
        step = omega * d;
        relaxed = omega > 1.0;
        if (t + step > min(max_distance, window_end)) {
            // Past the end only on a step known to be safe: the plain one.
            step = d;
            relaxed = false;
        }
        t += step;
        if (t > window_end && window_end < max_distance) {
            t = window_end;  // what lies beyond is not listed yet
        }
        if (t > max_distance) {
            marching = false;
            stopped = true;
            passed_end = true;
        }
    }
    return r;
}

// A unit normal from a gradient; a zero one (the centre of a sphere, a crease) gives `fallback`
// instead of a NaN.
vec3 normal_from_gradient(vec3 g, vec3 fallback) {
    float len = length(g);
    return len > 0.0 && !isnan(len) && !isinf(len) ? g / len : fallback;
}

#endif  // PROCSDF_TRACE_GLSL
