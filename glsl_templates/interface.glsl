#ifndef PROCSDF_INTERFACE_GLSL
#define PROCSDF_INTERFACE_GLSL
// The fixed shader interface of every procsdf kernel: bindings of set 0 and the push constants.
// Mirrors core/include/procsdf/shader_interface.h; the backend checks the two agree by reflection.
// The parameter block (binding 1) is not here: the generator emits it from its C++ ParamLayout.

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(set = 0, binding = 0, rgba32f) uniform image2D accumulation;  // rgb = sum, a = count

layout(std430, set = 0, binding = 2) buffer Stats {
    uint counters[8];  // indices: see shader_interface.h Counter
} stats;

layout(std430, set = 0, binding = 3) buffer Probe {
    // Probe kernels: xyz point in, w distance out. Render kernels: one vec4 per accumulation
    // pixel, x the sum of its samples' squared luminance (adaptive sampling).
    vec4 probe_points[];
};

// The parameter block (binding 1) as texels of four 32-bit words, which is how the code reads it:
// texel i is bytes 16i to 16i + 15 of the block, its words exact (floats by uintBitsToFloat).
// lavapipe fetches a texel for all lanes at once, where it reads a storage buffer lane by lane,
// each read checked against the buffer's size: a kernel that read the block directly compiled
// and ran slower (docs/PERFORMANCE.md). The block's declaration stays, for the layout's
// reflection check.
layout(set = 0, binding = 4) uniform usamplerBuffer param_texels;

layout(push_constant) uniform Push {
    ivec2 tile_origin;
    ivec2 tile_size;
    ivec2 image_size;
    uint sample_base;
    uint sample_count;
    uint view;
    uint probe_count;
    ivec2 accumulation_origin;  // pixel of the full image at (0, 0) of the accumulation image
} push;

const uint COUNTER_NAN_DROPPED = 0u;
const uint COUNTER_STEPS_EXHAUSTED = 1u;
const uint COUNTER_BOUNCES_EXHAUSTED = 2u;
const uint COUNTER_RAYS = 3u;
const uint COUNTER_STEPS = 4u;
const uint COUNTER_EVALUATIONS = 5u;
const uint COUNTER_ADAPTIVE_SKIPPED = 6u;
const uint COUNTER_LOOP_LIMITED = 7u;

// The pixel of the full image a render kernel's invocation takes samples of, or false when it
// has none: the warm-up dispatch (sample_count 0, which touches nothing), or an invocation past
// the tile or the image.
bool invocation_pixel(out ivec2 pixel) {
    ivec2 local = ivec2(gl_GlobalInvocationID.xy);
    pixel = push.tile_origin + local;
    return push.sample_count != 0u && all(lessThan(local, push.tile_size)) && all(lessThan(pixel, push.image_size));
}

#endif  // PROCSDF_INTERFACE_GLSL
