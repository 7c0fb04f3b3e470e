#include "interface.glsl"
#include "common.glsl"
// The probe kernel: evaluates the scene's distance field at each point of the probe buffer
// (xyz in, distance out in w). Used to hold the GPU to the CPU evaluator, and for bounds.

void main() {
    scene_load_params();
    uint i = gl_WorkGroupID.x * 64u + gl_LocalInvocationIndex;
    if (i >= push.probe_count) {
        return;
    }
    probe_points[i].w = scene_map(probe_points[i].xyz).distance;
    // lavapipe's loop limit (kernels/render_kernel.glsl): a loop of push.view + 2 iterations
    // (view is 0 here; the compiler cannot know it) runs them all unless the field's loops used
    // the invocation's 65,535 up, and then its distance is wrong. The host counts such probes.
    uint laps = 0u;
    for (uint j = 0u; j <= push.view + 1u; ++j) {
        laps += 1u;
    }
    if (laps != push.view + 2u) {
        atomicAdd(stats.counters[COUNTER_LOOP_LIMITED], 1u);
    }
}
