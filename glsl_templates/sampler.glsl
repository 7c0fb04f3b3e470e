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

// The first four Sobol dimensions at `index` (Joe and Kuo's direction numbers). The direction
// numbers come from their recurrences in registers rather than a table: a constant array indexed
// at run time is copied per invocation on lavapipe, which made rendering two orders of magnitude
// slower (docs/PERFORMANCE.md).
//   dim 0: van der Corput (bit reversal)
//   dim 1: x + 1,         v_i = v_{i-1} ^ (v_{i-1} >> 1)
//   dim 2: x^2 + x + 1,   v_i = v_{i-1} ^ v_{i-2} ^ (v_{i-2} >> 2)
//   dim 3: x^3 + x + 1,   v_i = v_{i-2} ^ v_{i-3} ^ (v_{i-3} >> 3)
uvec4 sobol4(uint index) {
    uvec4 x = uvec4(bitfieldReverse(index), 0u, 0u, 0u);
    uint a = 0x80000000u;
    uint b0 = 0x80000000u, b1 = 0xc0000000u;
    uint c0 = 0x80000000u, c1 = 0xc0000000u, c2 = 0x20000000u;
    for (; index != 0u; index >>= 1u) {
        if ((index & 1u) != 0u) {
            x.y ^= a;
            x.z ^= b0;
            x.w ^= c0;
        }
        a ^= a >> 1u;
        uint b2 = b1 ^ b0 ^ (b0 >> 2u);
        b0 = b1;
        b1 = b2;
        uint c3 = c1 ^ c0 ^ (c0 >> 3u);
        c0 = c1;
        c1 = c2;
        c2 = c3;
    }
    return x;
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
vec4 sample_group(PixelSampler s, uint group) {
    uint group_seed = hash_combine(s.pixel_seed, group);
    uvec4 x = sobol4(nested_uniform_scramble(s.sample_index, group_seed));
    vec4 u;
    for (uint d = 0u; d < 4u; ++d) {
        u[d] = u32_to_unit_float(nested_uniform_scramble(x[d], hash_combine(group_seed, d + 1u)));
    }
    return u;
}

#endif  // PROCSDF_SAMPLER_GLSL
