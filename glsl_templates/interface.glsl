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

// Render kernels: the pixel lists of the sky pass (shader_interface.h kBindingLists): list s's
// header in words 4s to 4s + 3 (its indirect dispatch's workgroups x, y, z and its length), its
// entries from push.list_entries on, at the positions of the dispatch's own pixels.
layout(std430, set = 0, binding = 5) buffer Lists {
    uint lists[];
};

layout(push_constant) uniform Push {
    ivec2 tile_origin;
    ivec2 tile_size;
    ivec2 image_size;
    uint sample_base;
    uint sample_count;
    uint view;
    uint probe_count;
    ivec2 accumulation_origin;  // pixel of the full image at (0, 0) of the accumulation image
    uint list_slot;     // the dispatch's pixel list, or NO_LIST: its whole rectangle
    uint list_entries;  // the word of `lists` where the entries begin
} push;

const uint NO_LIST = 0xffffffffu;

const uint COUNTER_NAN_DROPPED = 0u;
const uint COUNTER_STEPS_EXHAUSTED = 1u;
const uint COUNTER_BOUNCES_EXHAUSTED = 2u;
const uint COUNTER_RAYS = 3u;
const uint COUNTER_STEPS = 4u;
const uint COUNTER_EVALUATIONS = 5u;
const uint COUNTER_ADAPTIVE_SKIPPED = 6u;
const uint COUNTER_LOOP_LIMITED = 7u;

// The word of `lists` that holds position k of the dispatch's list: the k-th pixel of its
// rectangle, row by row, as the accumulation image numbers it.
uint list_word(uint k) {
    uint width = uint(push.tile_size.x);
    ivec2 stored = push.tile_origin - push.accumulation_origin + ivec2(k % width, k / width);
    return push.list_entries + uint(stored.y * imageSize(accumulation).x + stored.x);
}

// The pixel of the full image a render kernel's invocation takes samples of, or false when it
// has none: the warm-up dispatch (sample_count 0, which touches nothing), or an invocation past
// the tile, the image or the dispatch's pixel list. Over a rectangle, invocation (x, y) takes
// its pixel (x, y); over the dispatch's list (`from_list`), invocation k of the one-dimensional
// grid takes entry k.
bool invocation_pixel(bool from_list, out ivec2 pixel) {
    ivec2 local = ivec2(gl_GlobalInvocationID.xy);
    if (from_list) {
        uint k = gl_WorkGroupID.x * (gl_WorkGroupSize.x * gl_WorkGroupSize.y) + gl_LocalInvocationIndex;
        if (push.sample_count == 0u || k >= lists[4u * push.list_slot + 3u]) {
            pixel = ivec2(0);
            return false;
        }
        uint entry = lists[list_word(k)];
        local = ivec2(entry % uint(push.tile_size.x), entry / uint(push.tile_size.x));
    }
    pixel = push.tile_origin + local;
    return push.sample_count != 0u && all(lessThan(local, push.tile_size)) && all(lessThan(pixel, push.image_size));
}

// Adds every invocation's `value` to a counter: summed over the subgroup first, as lavapipe runs
// an atomic lane by lane, each a locked add on the one cache line both threads write; no add at
// all of a sum of 0.
void add_to_counter(uint counter, uint value) {
    uint sum = subgroupAdd(value);
    if (subgroupElect() && sum != 0u) {
        atomicAdd(stats.counters[counter], sum);
    }
}

// Adds the pixels of the subgroup's invocations that `take` it (at `local` in the dispatch's
// rectangle) to the dispatch's list, and raises the list's workgroup count to cover them. One
// atomic a subgroup: lavapipe runs atomics lane by lane.
void list_append(bool take, ivec2 local) {
    uint count = subgroupAdd(take ? 1u : 0u);
    if (count == 0u) {
        return;
    }
    uint before = subgroupExclusiveAdd(take ? 1u : 0u);
    uint base = 0u;
    if (subgroupElect()) {
        base = atomicAdd(lists[4u * push.list_slot + 3u], count);
        uint group = gl_WorkGroupSize.x * gl_WorkGroupSize.y;
        atomicMax(lists[4u * push.list_slot], (base + count + group - 1u) / group);
    }
    base = subgroupMax(base);
    if (take) {
        lists[list_word(base + before)] = uint(local.y * push.tile_size.x + local.x);
    }
}

#endif  // PROCSDF_INTERFACE_GLSL
