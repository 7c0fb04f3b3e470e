#ifndef PROCSDF_SAMPLER_GLSL
#define PROCSDF_SAMPLER_GLSL
// Random numbers: Owen-scrambled Sobol points (Burley 2020, "Practical Hash-based Owen
// Scrambling"), padded in groups of four dimensions. Each pixel and each group gets its own
// index shuffle and scramble from a hash of (pixel, seed, group), which decorrelates pixels and
// groups while each group stays a low-discrepancy 4-D sequence over the sample index.

// A 32-bit integer hash (the "lowbias32" finalizer): good avalanche for seeds.
uint hash_u32(uint x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

uint hash_combine(uint seed, uint v) {
    return hash_u32(seed ^ (v + 0x9e3779b9u + (seed << 6) + (seed >> 2)));
}

// The first four Sobol dimensions at `index` (Joe and Kuo's direction numbers). Dimension 0 is
// van der Corput's (bit reversal); dimensions 1 to 3 XOR together the direction numbers of the
// index's set bits, one line per bit, each a column of three direction numbers written out:
//   dim 1: x + 1,         v_i = v_{i-1} ^ (v_{i-1} >> 1)
//   dim 2: x^2 + x + 1,   v_i = v_{i-1} ^ v_{i-2} ^ (v_{i-2} >> 2)
//   dim 3: x^3 + x + 1,   v_i = v_{i-2} ^ v_{i-3} ^ (v_{i-3} >> 3)
// (tests/test_sampler.cpp checks the constants against these recurrences). A loop over the
// index's bits with the recurrences in it ran 32 iterations when the shuffled index had all 32
// bits in use; these lines are that loop with the recurrences done, and took 9-17% off a sample
// on lavapipe. The index's low 16 bits have lines; a pixel's first 65,536 samples need no more.
// A constant array indexed at run time would be copied per invocation there, which made
// rendering two orders of magnitude slower (docs/PERFORMANCE.md).
uvec4 sobol4(uint index) {
    uvec3 x = uvec3(0u);
    x ^= uvec3(0x80000000u, 0x80000000u, 0x80000000u) & uvec3(0u - ((index >> 0u) & 1u));
    x ^= uvec3(0xc0000000u, 0xc0000000u, 0xc0000000u) & uvec3(0u - ((index >> 1u) & 1u));
    x ^= uvec3(0xa0000000u, 0x60000000u, 0x20000000u) & uvec3(0u - ((index >> 2u) & 1u));
    x ^= uvec3(0xf0000000u, 0x90000000u, 0x50000000u) & uvec3(0u - ((index >> 3u) & 1u));
    x ^= uvec3(0x88000000u, 0xe8000000u, 0xf8000000u) & uvec3(0u - ((index >> 4u) & 1u));
    x ^= uvec3(0xcc000000u, 0x5c000000u, 0x74000000u) & uvec3(0u - ((index >> 5u) & 1u));
    x ^= uvec3(0xaa000000u, 0x8e000000u, 0xa2000000u) & uvec3(0u - ((index >> 6u) & 1u));
    x ^= uvec3(0xff000000u, 0xc5000000u, 0x93000000u) & uvec3(0u - ((index >> 7u) & 1u));
    x ^= uvec3(0x80800000u, 0x68800000u, 0xd8800000u) & uvec3(0u - ((index >> 8u) & 1u));
    x ^= uvec3(0xc0c00000u, 0x9cc00000u, 0x25400000u) & uvec3(0u - ((index >> 9u) & 1u));
    x ^= uvec3(0xa0a00000u, 0xee600000u, 0x59e00000u) & uvec3(0u - ((index >> 10u) & 1u));
    x ^= uvec3(0xf0f00000u, 0x55900000u, 0xe6d00000u) & uvec3(0u - ((index >> 11u) & 1u));
    x ^= uvec3(0x88880000u, 0x80680000u, 0x78080000u) & uvec3(0u - ((index >> 12u) & 1u));
    x ^= uvec3(0xcccc0000u, 0xc09c0000u, 0xb40c0000u) & uvec3(0u - ((index >> 13u) & 1u));
    x ^= uvec3(0xaaaa0000u, 0x60ee0000u, 0x82020000u) & uvec3(0u - ((index >> 14u) & 1u));
    x ^= uvec3(0xffff0000u, 0x90550000u, 0xc3050000u) & uvec3(0u - ((index >> 15u) & 1u));
    // Bits 16 to 31, which a pixel's index reaches only from its 65,536th sample on
    // (sample_group): their direction numbers from the recurrences, continued from the last three
    // lines. lavapipe runs the loop's body once, masked, when no lane has such a bit.
    uvec3 p3 = uvec3(0xcccc0000u, 0xc09c0000u, 0xb40c0000u);
    uvec3 p2 = uvec3(0xaaaa0000u, 0x60ee0000u, 0x82020000u);
    uvec3 p1 = uvec3(0xffff0000u, 0x90550000u, 0xc3050000u);
    for (uint k = 16u; k < 32u && (index >> k) != 0u; ++k) {
        uvec3 v = uvec3(p1.x ^ (p1.x >> 1u), p1.y ^ p2.y ^ (p2.y >> 2u), p2.z ^ p3.z ^ (p3.z >> 3u));
        x ^= v & uvec3(0u - ((index >> k) & 1u));
        p3 = p2;
        p2 = p1;
        p1 = v;
    }
    return uvec4(bitfieldReverse(index), x);
}

uint laine_karras_permutation(uint x, uint seed) {
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

uint nested_uniform_scramble(uint x, uint seed) {
    return bitfieldReverse(laine_karras_permutation(bitfieldReverse(x), seed));
}

// 24 bits, so the result is exactly representable and strictly below 1.
float u32_to_unit_float(uint x) {
    return float(x >> 8) * (1.0 / 16777216.0);
}

struct PixelSampler {
    uint pixel_seed;
    uint sample_index;
};

PixelSampler make_pixel_sampler(ivec2 pixel, uint sample_index, uint seed) {
    PixelSampler s;
    s.pixel_seed = hash_combine(hash_combine(hash_u32(seed), uint(pixel.x)), uint(pixel.y));
    s.sample_index = sample_index;
    return s;
}

// Four dimensions of the sample's point in group `group` (group 0: pixel position and lens;
// group 1 + k: the k-th bounce).
// The sample index shuffled (Burley's nested uniform scramble of the index) within its block of
// 65,536: the low 16 bits scrambled, the higher ones kept. A pixel's first 2^m samples are then
// an aligned block of 2^m of Sobol's first 65,536 points, in a shuffled order, as a scramble of
// all 32 bits would give them from anywhere in the sequence; and sobol4 needs its lines for
// the low 16 bits only.
uint shuffled_index(uint index, uint seed) {
    return (index & 0xffff0000u) | (nested_uniform_scramble(index << 16u, seed) >> 16u);
}

vec4 sample_group(PixelSampler s, uint group) {
    uint group_seed = hash_combine(s.pixel_seed, group);
    uvec4 x = sobol4(shuffled_index(s.sample_index, group_seed));
    vec4 u;
    for (uint d = 0u; d < 4u; ++d) {
        u[d] = u32_to_unit_float(nested_uniform_scramble(x[d], hash_combine(group_seed, d + 1u)));
    }
    return u;
}

#endif  // PROCSDF_SAMPLER_GLSL
