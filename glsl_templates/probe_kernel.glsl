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
}
