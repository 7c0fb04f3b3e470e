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
//
// Adaptive sampling (docs/RENDERING.md): binding 3 holds one vec4 per accumulation pixel, whose
// x is the sum of the squared luminance of its samples. A pixel stops taking samples once the
// standard error of its mean luminance is under the threshold relative to that mean, tested at
// min_samples and each doubling of it. The test reads only the pixel's own samples so far, so
// which samples a pixel takes does not depend on how passes were split either.

// The luminance of linear Rec. 709 RGB.
float luminance(vec3 c) {
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

// Whether a pixel with these sums (rgb, count) and moments (x: squared-luminance sum, y: 1 when
// the test passed at the last checkpoint) has converged: the test passes at two checkpoints in
// a row. Updates moments.y at a checkpoint.
bool pixel_converged(vec4 sum, inout vec2 moments, AdaptiveSettings a) {
    float n = sum.a;
    if (a.threshold <= 0.0 || n < a.min_samples) {
        return false;
    }
    // Tested at min_samples * 2^k only: testing after every sample would stop a pixel at its
    // first lucky streak, and so would one passing test.
    float doublings = log2(n / a.min_samples);
    if (abs(doublings - round(doublings)) > 1e-4) {
        return false;
    }
    float mean = luminance(sum.rgb) / n;
    float variance = max(0.0, (moments.x / n - mean * mean) * n / (n - 1.0));
    // Relative to the mean, with the same 0.1 floor as the bench's relative MSE: dark pixels
    // need not reach a relative error that no one can see.
    bool passed = variance / n <= a.threshold * a.threshold * (mean * mean + 0.01);
    bool converged = passed && moments.y > 0.5;
    moments.y = passed ? 1.0 : 0.0;
    return converged;
}

// The debug views' code (normals, depth, steps, albedo) is compiled only into the pipeline made
// with this specialization constant on, which the renderer creates when a debug view first
// renders. The beauty pipeline has none of it: push.view is ignored there.
layout(constant_id = 0) const bool DEBUG_VIEWS = false;

// The sky pass (docs/PERFORMANCE.md, "The sky pass"): the pipeline made with this constant on
// runs over the dispatch's rectangle before the path tracer and takes the samples of every
// pixel whose camera rays all meet nothing, by the scene's bounds and planes alone (the sky,
// from sky_sample); it lists the other pixels, and the path tracer's indirect dispatch takes
// only those (push.list_slot). On lavapipe, which runs both sides of every branch, a pixel of
// sky in the path tracer costs all of its code. A pixel either takes all of a dispatch's
// samples here, in the same order and with the same values as the path tracer would, or none:
// its bits do not depend on which pass took them.
layout(constant_id = 1) const bool SKY_PASS = false;

void main() {
    scene_load_params();
    uint view = DEBUG_VIEWS ? push.view : 0u;
    ivec2 pixel;
    if (!invocation_pixel(!SKY_PASS && push.list_slot != NO_LIST, pixel)) {
        return;
    }
    Camera cam = scene_camera();
    World world = scene_world();
    TraceSettings settings = scene_settings();
    PathStats path_stats = PathStats(0u, 0u, 0u, 0u, 0u);
    uint dropped = 0u;
    AdaptiveSettings adaptive = scene_adaptive();
    ivec2 stored = pixel - push.accumulation_origin;
    uint moment_index = uint(stored.y * imageSize(accumulation).x + stored.x);
    vec4 accumulated = imageLoad(accumulation, stored);
    vec2 moments = probe_points[moment_index].xy;
    uint skipped = 0u;
    // The sky pass takes the beauty view without debug colours only.
    bool finished = !SKY_PASS || (push.view == 0u && settings.debug_distance_color.w <= 0.0);
    for (uint i = 0u; finished && i < push.sample_count; ++i) {
        if (view == 0u && pixel_converged(accumulated, moments, adaptive)) {
            skipped = push.sample_count - i;
            break;
        }
        vec3 value;
        if (SKY_PASS) {
            finished = sky_sample(pixel, push.image_size, push.sample_base + i, cam, world, settings, value);
            path_stats.rays += 1u;
        } else {
            value = render_sample(pixel, push.image_size, push.sample_base + i, view, cam, world,
                                  settings, path_stats);
        }
        if (any(isnan(value)) || any(isinf(value))) {
            dropped += 1u;
            continue;
        }
        accumulated += vec4(value, 1.0);
        float l = luminance(value);
        moments.x += l * l;
    }
    if (SKY_PASS) {
        // The renderer counts the pixels taken here from the lists' lengths.
        list_append(!finished, pixel - push.tile_origin);
        if (!finished) {
            return;  // the path tracer takes all of this dispatch's samples of the pixel
        }
    }
    imageStore(accumulation, stored, accumulated);
    probe_points[moment_index].xy = moments;
    add_to_counter(COUNTER_NAN_DROPPED, dropped);
    add_to_counter(COUNTER_ADAPTIVE_SKIPPED, skipped);
    // lavapipe (gallivm) counts the iterations of all an invocation's loops together, every
    // function being inlined into this one, and once they reach 65,535 ends each loop after its
    // next iteration: marches stop short, samples go missing, and nothing says so. A loop of
    // sample_count + 1 iterations, which the compiler cannot count in advance, runs them all
    // unless that limit has been reached.
    uint laps = 0u;
    for (uint j = 0u; j <= push.sample_count; ++j) {
        laps += 1u;
    }
    add_to_counter(COUNTER_LOOP_LIMITED, laps != push.sample_count + 1u ? 1u : 0u);
    add_to_counter(COUNTER_RAYS, path_stats.rays);
    if (!SKY_PASS) {  // the sky pass's rays take no step and no evaluation
        add_to_counter(COUNTER_STEPS_EXHAUSTED, path_stats.steps_exhausted);
        add_to_counter(COUNTER_BOUNCES_EXHAUSTED, path_stats.bounces_exhausted);
        add_to_counter(COUNTER_STEPS, path_stats.steps);
        add_to_counter(COUNTER_EVALUATIONS, path_stats.evaluations);
    }
}
