#include "interface.glsl"
#include "integrator.glsl"
// The render kernel: each invocation takes push.sample_count samples of one pixel of the tile
// and adds their sum (rgb) and count (a) to the accumulation image. A sample whose value is NaN
// or infinite is dropped and counted, never accumulated. sample_count 0 is the warm-up dispatch
// that makes lavapipe compile the pipeline; it touches nothing.
// Samples are added to the stored sum one at a time, in sample order, so the bits of a pixel do
// not depend on how samples were split into passes (passes are timed): a crop or tile rendered
// on another machine gives exactly the pixels of the full render. The accumulation image may hold
// only a crop of the image, whose top-left pixel is push.accumulation_origin.

void main() {
    ivec2 local = ivec2(gl_GlobalInvocationID.xy);
    if (push.sample_count == 0u || any(greaterThanEqual(local, push.tile_size))) {
        return;
    }
    ivec2 pixel = push.tile_origin + local;
    if (any(greaterThanEqual(pixel, push.image_size))) {
        return;
    }
    Camera cam = scene_camera();
    World world = scene_world();
    TraceSettings settings = scene_settings();
    PathStats path_stats = PathStats(0u, 0u, 0u, 0u, 0u);
    uint dropped = 0u;
    ivec2 stored = pixel - push.accumulation_origin;
    vec4 accumulated = imageLoad(accumulation, stored);
    for (uint i = 0u; i < push.sample_count; ++i) {
        vec3 value = render_sample(pixel, push.image_size, push.sample_base + i, push.view, cam, world,
                                   settings, path_stats);
        if (any(isnan(value)) || any(isinf(value))) {
            dropped += 1u;
            continue;
        }
        accumulated += vec4(value, 1.0);
    }
    imageStore(accumulation, stored, accumulated);
    if (dropped != 0u) {
        atomicAdd(stats.counters[COUNTER_NAN_DROPPED], dropped);
    }
    if (path_stats.steps_exhausted != 0u) {
        atomicAdd(stats.counters[COUNTER_STEPS_EXHAUSTED], path_stats.steps_exhausted);
    }
    if (path_stats.bounces_exhausted != 0u) {
        atomicAdd(stats.counters[COUNTER_BOUNCES_EXHAUSTED], path_stats.bounces_exhausted);
    }
    atomicAdd(stats.counters[COUNTER_RAYS], path_stats.rays);
    atomicAdd(stats.counters[COUNTER_STEPS], path_stats.steps);
    atomicAdd(stats.counters[COUNTER_EVALUATIONS], path_stats.evaluations);
}
